"""The methods compared in the experiments, behind one interface.

Every method sees the same :class:`~qp_psdapf.qp.Observation` (what the robot
perceives) and returns joint position targets for TIAGo's position servos:

* ``qp_psdapf``, ``qp_no_prediction``, ``qp_no_psych``: the QP controller
  (:class:`~qp_psdapf.qp.PsdapfController`) and its ablations;
* ``apf``, ``sdapf``, ``psdapf``: the paper's task-space planners
  (:mod:`qp_psdapf.planners`), each tick's waypoint reached by plain
  differential IK (a mink position ``FrameTask`` on ``gripper``, DAQP);
* ``mink_ca``: stock mink differential IK with its ``CollisionAvoidanceLimit``
  between the same robot and human geoms: what a user would pick today. Its
  target slides towards the goal at the same nominal speed as the others.
  Its minimum distance is ``d_min`` (0.05 m), as a user would set it;
* ``mink_ca_margin``: the same, with the minimum distance raised to the QP's floor on
  measured distances, :math:`d_{min} + Z_d + Z_r` (0.075 m,
  :attr:`~qp_psdapf.qp.ProtectiveSeparation.floor`), so stock mink gets the same
  allowance for tracker noise and latency as ours.

Modules (under ``qp_psdapf.sim.methods``): ``base`` (the names,
:class:`Method`, :class:`MethodOutput`), ``qp`` (:class:`QpMethod`),
``diff_ik`` (:class:`DiffIk`, the planners' and mink's IK), ``planner``
(:class:`PlannerMethod`), ``mink_ca`` (:class:`MinkCaMethod`) and ``factory``
(:func:`make_method`).
"""

from __future__ import annotations

from .base import (
    FACE_METHODS,
    METHOD_NAMES,
    MINK_METHODS,
    PLANNER_METHODS,
    Method,
    MethodOutput,
)
from .diff_ik import DiffIk
from .factory import make_method
from .mink_ca import MinkCaMethod
from .planner import PlannerMethod
from .qp import QpMethod

__all__ = [
    "FACE_METHODS",
    "METHOD_NAMES",
    "MINK_METHODS",
    "PLANNER_METHODS",
    "DiffIk",
    "Method",
    "MethodOutput",
    "MinkCaMethod",
    "PlannerMethod",
    "QpMethod",
    "make_method",
]
