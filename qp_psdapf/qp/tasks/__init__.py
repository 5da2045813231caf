r"""The P-SDAPF forces as cost terms of the differential-IK QP (mink tasks).

The QP's unknown is the joint displacement :math:`\Delta q` of one tick
:math:`\Delta t`. The attraction is a mink residual task on the ``gripper``
site; each repulsive force is a separate *work* term, linear in
:math:`\Delta q`:

.. math::

    \min_{\Delta q}\ \tfrac12 w_a^2 \|J_p \Delta q + \alpha (x - x_g)\|^2
        - \sum_i \lambda_i w_a^2\, \sigma \Delta t\, F_i^\top J_p \Delta q
        + \text{posture} + \text{damping} + \text{smoothing}

With no constraint active and the posture and damping terms small, the site
then moves by

.. math::

    J_p \Delta q = \sigma \Delta t \Big(k_{att} (x_g - x) + \sum_i \lambda_i F_i\Big),
    \qquad \alpha = \sigma k_{att} \Delta t,

the P-SDAPF net force (:math:`\lambda_i = 1` by default) scaled by
:math:`\sigma = \min(1, V / |F|)` so the speed is at most the P-SDAPF speed
:math:`V`: the paper's planner step, as a cost. Forces are in velocity units
here ([m/s] with :math:`k_{att}` in [1/s]); the field functions come from
:mod:`qp_psdapf.fields`.
"""

from __future__ import annotations

from .cartesian_force import CartesianForceTask, DistanceRepulsionTask, VelocityRepulsionTask
from .goal_attraction import GoalAttractionTask
from .objective_term import ObjectiveParts, ObjectiveTerm
from .regularisation import DampingTask, PostureTask
from .smoothing import SmoothingTask

__all__ = [
    "CartesianForceTask",
    "DampingTask",
    "DistanceRepulsionTask",
    "GoalAttractionTask",
    "ObjectiveParts",
    "ObjectiveTerm",
    "PostureTask",
    "SmoothingTask",
    "VelocityRepulsionTask",
]
