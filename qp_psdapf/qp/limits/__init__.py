r"""The QP's hard limits, as mink :class:`~mink.Limit` objects.

Each limit gives linear inequalities :math:`G \Delta q \le h` on the joint
displacement :math:`\Delta q` of one control tick :math:`\Delta t`
(``compute_qp_inequalities``, the mink interface, so ``mink.solve_ik`` and any
qpsolvers back end can use them); the row blocks (:class:`RowBlock`) also write their
rows into preallocated buffers that the persistent solver (:mod:`qp_psdapf.qp.solver`)
stacks without reallocating and without knowing their types.

* :class:`HumanSeparationLimit`: a velocity damper on the distance between every
  robot collision geom and every part of every person (handed to it as a value, with
  velocities and uncertainties: the hand, the forearm, the head, the predicted hand,
  the hand's path), with the ISO/TS 15066 protective distance as the bound.
* :class:`EnvironmentClearanceLimit`: the table and the floor, a clearance away.
* :class:`ScaledVelocityLimit`: the URDF joint velocity limits, scaled by the
  P-SDAPF velocity law.
* :class:`EndEffectorMotionLimit`: the Cartesian speed and step bound on the
  ``gripper`` site.
"""

from __future__ import annotations

from .base import NO_BOUND, ROW_KINDS, RowBlock
from .end_effector_motion import EndEffectorMotionLimit, polytope_directions
from .environment_clearance import EnvironmentClearanceLimit
from .geoms import (
    arm_geoms,
    capsule_pose,
    collision_only_model,
    environment_geoms,
    geom_ids,
    human_geoms,
    robot_collision_geoms,
)
from .human_separation import HumanSeparationLimit, HumanSeparationRow
from .scaled_velocity import ScaledVelocityLimit

__all__ = [
    "NO_BOUND",
    "ROW_KINDS",
    "EndEffectorMotionLimit",
    "EnvironmentClearanceLimit",
    "HumanSeparationLimit",
    "HumanSeparationRow",
    "RowBlock",
    "ScaledVelocityLimit",
    "arm_geoms",
    "capsule_pose",
    "collision_only_model",
    "environment_geoms",
    "geom_ids",
    "human_geoms",
    "polytope_directions",
    "robot_collision_geoms",
]
