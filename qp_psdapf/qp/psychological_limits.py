r"""What the face does to the arm: the P-SDAPF speed and step, and the bounds they give.

Each tick the face (an OpenFace frame, a ready :class:`~qp_psdapf.human.FaceState`,
or nothing: the last state ages) gives expression :math:`E_x` and attention
:math:`H, A_h`; the P-SDAPF rules (:class:`~qp_psdapf.speed_step.SpeedAndStep`)
advance the speed :math:`V` and step :math:`S`, and

.. math::

    b_{ee} = \min(V, S / t_m), \qquad s = \min(1, b_{ee} / V_{nom})

bound the gripper's speed [m/s] and scale the joint velocity limits. A face lost
for longer than ``max_face_age`` (or never seen) is the cautious case: the slowest
speed and the smallest step at once. These limits shape task motion only; when a
measured body needs it the solver lifts them (``PsdapfQP.limits_lifted``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..human import FaceState, HumanStateEstimator, OpenFaceFrame
from ..speed_step import SpeedAndStep
from .config import ControllerConfig


class MotionBounds(NamedTuple):
    """The bounds of one tick.

    Attributes:
        ee_bound: :math:`b_{ee}`, the gripper's speed bound [m/s].
        velocity_scale: :math:`s`, the joint velocity limits' scale [-].
        step_rate: :math:`S / t_m`, the step bound as a speed [m/s].
    """

    ee_bound: float
    velocity_scale: float
    step_rate: float


class PsychologicalLimits:
    """The face state and the P-SDAPF speed and step rules of one controller.

    Args:
        config: The controller's parameters (``psdapf``, ``max_face_age``, ``method``).
    """

    def __init__(self, config: ControllerConfig) -> None:
        self.config = config
        self.estimator = HumanStateEstimator()
        self.speed_step = SpeedAndStep(config.psdapf)
        self.reset()

    def reset(self) -> None:
        """Nominal speed and step, no face yet."""
        self.speed_step.reset()
        self.estimator.reset()
        self.face = FaceState(
            t=-math.inf, valid=False, e_x=1, attention=1, lost_reason="no face yet"
        )

    def read_face(self, face: OpenFaceFrame | FaceState | None, now: float) -> FaceState:
        """This tick's face state from a frame, a ready state, or the last one aged."""
        if isinstance(face, FaceState):
            state = face
        elif face is not None:
            state = self.estimator.update(face, now=now)
        else:
            state = self.face
        if state.valid and now - state.t > self.config.max_face_age:
            state = FaceState(
                t=state.t,
                valid=False,
                expression=state.expression,
                e_x=1,
                expression_confidence=0.0,
                attention=1,
                lost_reason=f"no face frame for {now - state.t:.2f} s",
            )
        self.face = state
        return state

    def advance(self, face: FaceState, dt: float) -> MotionBounds:
        """One period of the rules over ``dt`` [s], and the bounds they give."""
        rules = self.speed_step
        if not self.config.uses_psychology:
            rules.nominal()
        elif not face.valid:
            rules.cautious()
        else:
            rules.advance(face.e_x, face.attention, face.a_h, face.abnormal, dt)
        f = self.config.psdapf
        ee_bound = min(rules.speed, rules.step / f.t_m)
        return MotionBounds(ee_bound, min(1.0, ee_bound / f.speed), rules.step / f.t_m)


__all__ = ["MotionBounds", "PsychologicalLimits"]
