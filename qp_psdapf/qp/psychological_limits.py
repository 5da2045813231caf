r"""What the face does to the arm: the P-SDAPF speed and step, and the bounds they give.

Each tick the face (an OpenFace frame, a ready :class:`~qp_psdapf.human.FaceState`,
or nothing: the last state ages) gives expression :math:`E_x` and attention
:math:`H, A_h`; the P-SDAPF rules (:class:`~qp_psdapf.speed_step.SpeedAndStep`)
advance the speed :math:`V` and step :math:`S`, and

.. math::

    b_{ee} = \min(V, S / t_m), \qquad s = \min(1, b_{ee} / V_{nom})

bound the gripper's speed [m/s] and scale the joint velocity limits. A face lost
for longer than ``max_face_age`` (or never seen) is the cautious case: the rules go to
the slowest speed and the smallest step at once (the distance-weighted bound below
follows at the rules' rates). These limits shape task motion only; when a
measured body needs it the solver lifts them (``PsdapfQP.limits_lifted``).

**Where the person is** (``ControllerConfig.psych = "distance"``, the default). The
comfort the rules buy matters near the person: with :math:`d` the distance from the
gripper to the surface of the person's nearest measured part, the reduction applies
with the weight

.. math::

    w(d) = 1 - \operatorname{smoothstep}\Big(\frac{d - r_n}{r_f - r_n}\Big),
    \qquad V_w = V_{nom} - w (V_{nom} - V), \quad S_w = S_{max} - w (S_{max} - S),

in full (:math:`w = 1`) within ``comfort_near`` :math:`r_n` (0.2 m), none beyond
``comfort_far`` :math:`r_f` (0.35 m), and :math:`b_{ee} = \min(V_w, S_w / t_m)`;
:math:`V_w` and :math:`S_w` change no faster than the rules' own rates (down at
:math:`V_b`, up at :math:`V_{up}`; the step's likewise), so a hand moving near the arm
does not make the bound flicker. The rules themselves run as the paper's, so an arm
coming towards an abnormal face meets the slow speed as it comes near. ``psych = "paper"``
keeps :math:`w = 1` everywhere.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from ..human import Expression, FaceState, HumanStateEstimator, OpenFaceFrame
from ..human.bodies import MEASURED, HumanBodies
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
        f = config.psdapf
        #: The rules' parameters as the compiled bounds read them (``RULE_*`` below).
        self.rule_parameters = np.array(
            (
                f.speed, f.speed_min, f.v_max, f.v_b, f.v_up, f.step_min, f.step_max,
                f.step_decrement, f.step_increment, f.t_m, config.comfort_near,
                config.comfort_far,
            ),
            dtype=float,
        )  # fmt: skip
        self.reset()

    def reset(self) -> None:
        """Nominal speed and step, no face yet."""
        self.speed_step.reset()
        self.estimator.reset()
        #: The last weighted speed [m/s] and step [m] (the rate limits start from them).
        self.weighted = (float(self.config.psdapf.speed), float(self.config.psdapf.step_max))
        self.face = FaceState(
            t=-math.inf, valid=False, e_x=1, attention=1, lost_reason="no face yet"
        )
        # The last ready state handed in, and what it was read as.
        self._checked: tuple[FaceState | None, FaceState] = (None, self.face)

    def read_face(self, face: OpenFaceFrame | FaceState | None, now: float) -> FaceState:
        """This tick's face state from a frame, a ready state, or the last one aged.

        A ready state that is malformed (:meth:`FaceState.check`: a NaN, a flag out of
        range, a time after ``now``) is a lost face, as a frame without one is: the
        cautious mode, not an exception.
        """
        if isinstance(face, FaceState):
            checked, state = self._checked
            if face is not checked:
                problem = face.check(now)
                state = face
                if problem is not None:
                    state = _lost(now, Expression.NEUTRAL, f"malformed face state: {problem}")
                self._checked = face, state
        elif face is not None:
            state = self.estimator.update(face, now=now)
        else:
            state = self.face
        if state.valid and now - state.t > self.config.max_face_age:
            state = _lost(state.t, state.expression, f"no face frame for {now - state.t:.2f} s")
        self.face = state
        return state

    def advance(self, face: FaceState, dt: float) -> None:
        """One period of the rules over ``dt`` [s].

        The controller's tick does this, the bounds and the forces in one compiled call
        (:class:`~qp_psdapf.qp.tick_fields.TickFields`, tested equal to these methods).
        """
        rules = self.speed_step
        if not self.config.uses_psychology:
            rules.nominal()
        elif not face.valid:
            rules.cautious()
        else:
            rules.advance(face.e_x, face.attention, face.a_h, face.abnormal, dt)

    def weight(self, distance: float) -> float:
        """:math:`w(d)` of the module docstring, for the distance ``d`` [m] to the person."""
        cfg = self.config
        if cfg.psych == "paper":
            return 1.0
        return float(comfort_weight(float(distance), cfg.comfort_near, cfg.comfort_far))

    def bounds(
        self, gripper: npt.NDArray[np.float64], bodies: HumanBodies, dt: float
    ) -> MotionBounds:
        """The bounds for the gripper at ``gripper`` [m] beside ``bodies``, over ``dt`` [s]."""
        rules = self.speed_step
        speed, step = float(rules.speed), float(rules.step)
        if self.config.psych != "paper":
            w = self.weight(
                nearest_measured_part(gripper, bodies.start, bodies.end, bodies.radius, bodies.kind)
            )
            speed, step = weighted_speed_and_step(
                speed, step, w, *self.weighted, self.rule_parameters, float(dt)
            )
            self.weighted = (speed, step)
        return MotionBounds(*motion_bounds(speed, step, self.rule_parameters))


#: ``PsychologicalLimits.rule_parameters``: the nominal and slowest speed [m/s], the
#: turn's, the face's and the recovery's rates [m/s²], the smallest and largest step
#: [m], the step's rates [m/s], :math:`t_m` [s], the comfort radii [m].
(
    RULE_SPEED, RULE_SPEED_MIN, RULE_V_MAX, RULE_V_B, RULE_V_UP, RULE_STEP_MIN, RULE_STEP_MAX,
    RULE_STEP_DECREMENT, RULE_STEP_INCREMENT, RULE_T_M, RULE_NEAR, RULE_FAR,
) = range(12)  # fmt: skip


@numba.njit(cache=True)
def comfort_weight(distance: float, near: float, far: float) -> float:
    r""":math:`w(d) = 1 - \operatorname{smoothstep}((d - r_n) / (r_f - r_n))` [-]."""
    u = (distance - near) / (far - near)
    u = py_min(py_max(u, 0.0), 1.0)
    return 1.0 - u * u * (3.0 - 2.0 * u)


@numba.njit(cache=True)
def weighted_speed_and_step(
    speed: float,
    step: float,
    w: float,
    last_speed: float,
    last_step: float,
    p: npt.NDArray[np.float64],
    dt: float,
) -> tuple[float, float]:
    r""":math:`V_w, S_w` from the rules' :math:`V, S` and the weight ``w``, rate-limited.

    Each changes from its last value (``last_speed`` [m/s], ``last_step`` [m]) no faster
    than the rules' own rates over ``dt`` [s]; ``p``: :attr:`~PsychologicalLimits.rule_parameters`.
    """
    nominal, step_max = p[RULE_SPEED], p[RULE_STEP_MAX]
    speed_w = py_min(
        py_max(nominal - w * (nominal - speed), last_speed - p[RULE_V_B] * dt),
        last_speed + p[RULE_V_UP] * dt,
    )
    step_w = py_min(
        py_max(step_max - w * (step_max - step), last_step - p[RULE_STEP_DECREMENT] * dt),
        last_step + p[RULE_STEP_INCREMENT] * dt,
    )
    return speed_w, step_w


@numba.njit(cache=True)
def motion_bounds(
    speed: float, step: float, p: npt.NDArray[np.float64]
) -> tuple[float, float, float]:
    r"""The bounds ``(ee_bound, velocity_scale, step_rate)`` of the speed and step.

    :math:`b_{ee} = \min(V, S/t_m)`, :math:`s = \min(1, b_{ee} / V_{nom})`, :math:`S / t_m`.
    """
    step_rate = step / p[RULE_T_M]
    ee_bound = py_min(speed, step_rate)
    return ee_bound, py_min(1.0, ee_bound / p[RULE_SPEED]), step_rate


@numba.njit(cache=True)
def nearest_measured_part(
    x: npt.NDArray[np.float64],
    start: npt.NDArray[np.float64],
    end: npt.NDArray[np.float64],
    radius: npt.NDArray[np.float64],
    kind: npt.NDArray[np.intp],
) -> float:
    """Distance from the point ``x`` to the surface of the nearest measured part [m].

    ``inf`` when there is none (the path and the prediction are not the person).
    """
    best = np.inf
    for j in range(start.shape[0]):
        if kind[j] != MEASURED:
            continue
        a0, a1, a2 = start[j, 0], start[j, 1], start[j, 2]
        d0, d1, d2 = end[j, 0] - a0, end[j, 1] - a1, end[j, 2] - a2
        length2 = d0 * d0 + d1 * d1 + d2 * d2
        t = 0.0
        if length2 > 0.0:
            t = ((x[0] - a0) * d0 + (x[1] - a1) * d1 + (x[2] - a2) * d2) / length2
            t = min(max(t, 0.0), 1.0)
        e0, e1, e2 = x[0] - a0 - t * d0, x[1] - a1 - t * d1, x[2] - a2 - t * d2
        best = min(best, math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - radius[j])
    return best


def _lost(t: float, expression: Expression, reason: str) -> FaceState:
    """The cautious state of a lost face: :math:`E_x = 1`, :math:`H = 1`, no confidence."""
    return FaceState(
        t=t,
        valid=False,
        expression=expression,
        e_x=1,
        expression_confidence=0.0,
        attention=1,
        lost_reason=reason,
    )


__all__ = [
    "MotionBounds",
    "PsychologicalLimits",
    "comfort_weight",
    "motion_bounds",
    "nearest_measured_part",
    "weighted_speed_and_step",
]
