r"""Task-space planners of the paper: plain APF, SDAPF and P-SDAPF.

Each planner takes the end-effector position, the goal, the tracked hand (and,
for P-SDAPF, the face) and returns the next end-effector waypoint, one control
tick ``dt`` ahead. They are the baselines the QP controller is compared with:

- :class:`PlainApf`: Khatib's attraction plus classic repulsion, fixed step.
- :class:`Sdapf`: the paper's previous method, :math:`F_{att} + F_{rep} + F_{rev}`
  with the adaptive step of Eq. S.
- :class:`Psdapf`: the paper's method: SDAPF with the hand's predicted position
  and velocity, and speed and step adapted to expression and attention.

All three move the same way. The net force gives the direction :math:`\hat F`
(zero force, zero motion); the step size :math:`S` is the length of one planning step, traversed in
:math:`t_m`; the end effector advances along the direction by
:math:`\min(v, S / t_m)\,dt`, never past the goal, where :math:`v` is the
planner's speed setpoint. So a shorter step or a lower speed both slow the arm,
as in the paper's figures, and the planners work at any control rate
(``docs/interpretation.md`` explains each reading). A point end effector
follows a planner with ``x = step.waypoint``.

Example::

    planner = Psdapf()
    planner.reset(x_ee)
    for _ in range(2000):
        step = planner.plan(x_ee, goal, hand, face, dt=0.01)
        x_ee = step.waypoint  # a robot hands step.waypoint or step.velocity to its IK
        if step.reached:
            break

The modules: :mod:`~qp_psdapf.planners.config` (the three configurations),
:mod:`~qp_psdapf.planners.base` (:class:`TaskSpacePlanner`, :class:`PlannerStep`),
:mod:`~qp_psdapf.planners.points` (checked points, small vector sums),
:mod:`~qp_psdapf.planners.apf`, :mod:`~qp_psdapf.planners.sdapf` and
:mod:`~qp_psdapf.planners.psdapf` (one planner each).
"""

from __future__ import annotations

from .apf import PlainApf
from .base import PlannerStep, TaskSpacePlanner
from .config import PlainApfConfig, PsdapfConfig, SdapfConfig
from .points import FloatArray as FloatArray
from .psdapf import Psdapf
from .sdapf import Sdapf

__all__ = [
    "PlainApf",
    "PlainApfConfig",
    "PlannerStep",
    "Psdapf",
    "PsdapfConfig",
    "Sdapf",
    "SdapfConfig",
    "TaskSpacePlanner",
]
