r"""The parameters of the task-space planners, with the reasons for their defaults.

:class:`PlainApfConfig` (Khatib's APF), :class:`SdapfConfig` (the paper's previous
method) and :class:`PsdapfConfig` (the paper's method: SDAPF plus the
psychological speed and step rules). Each is frozen and checks itself on
construction, raising :class:`~qp_psdapf.core.exceptions.ConfigError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from ..core.exceptions import ConfigError


def _positive(config: object, *names: str) -> None:
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value > 0.0):
            raise ConfigError(f"{type(config).__name__}.{name} must be > 0, got {value!r}")


def _non_negative(config: object, *names: str) -> None:
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(f"{type(config).__name__}.{name} must be >= 0, got {value!r}")


@dataclass(frozen=True)
class PlainApfConfig:
    """Parameters of :class:`PlainApf` (Khatib's APF with a fixed step).

    The defaults suit a TIAGo end effector reaching across a 0.8 m table beside a
    person's hand (see each attribute); forces are in the field's own units.

    Attributes:
        k_att: Attractive gain :math:`k_{att}` [force/m]. Sets the force scale: 1
            gives a force of 0.8 at the far side of the table.
        k_rep: Repulsive gain :math:`k_{rep}` [force·m²]. 0.01 makes the repulsion
            equal to the attraction of a goal 0.4 m away at about 18 cm from the hand
            centre, three times it at 15 cm and 7.5 times it at 12 cm.
        p0: Influence radius :math:`p_0` of the hand [m]. 0.25 m: a 5 cm hand radius,
            the gripper's own size, and 15 cm of warning.
        speed: Speed setpoint [m/s]. 0.2 m/s: below the 0.25 m/s "reduced speed" of
            ISO 10218-1, and in the range of the paper's figures (0.1–0.3 m/s).
        step: Fixed step size :math:`S` [m]. 0.04 m: one planning step of
            ``speed * t_m``.
        t_m: Duration of one planning step [s]; the end effector advances at most
            ``step / t_m`` per second. 0.2 s.
        goal_tolerance: Distance at which the goal counts as reached [m]. 2 mm.
    """

    k_att: float = 1.0
    k_rep: float = 0.01
    p0: float = 0.25
    speed: float = 0.2
    step: float = 0.04
    t_m: float = 0.2
    goal_tolerance: float = 0.002

    def __post_init__(self) -> None:
        _positive(self, "k_att", "p0", "speed", "step", "t_m", "goal_tolerance")
        _non_negative(self, "k_rep")


@dataclass(frozen=True)
class SdapfConfig:
    r"""Parameters of :class:`Sdapf`, the paper's previous method.

    Attributes:
        k_att: Attractive gain :math:`k_{att}` [force/m]; 1 as for the plain APF.
        k_rep: Repulsive gain :math:`k_r` of :math:`F_{rep}` [force·m^(2-n)]. With
            ``n = 2`` the repulsion is scaled by the squared goal distance; 0.05 makes
            :math:`F_{rep1}` equal to the attraction at about 17.5 cm from a hand 0.4 m
            from the goal (a static hand on the path is passed 15–20 cm from its centre).
        p0: Influence radius :math:`p_0` of :math:`F_{rep}` [m]; 0.25 m as for the APF.
        n: Goal-distance exponent :math:`n` [-]. 2: both repulsion terms vanish at
            the goal, so the goal is always an equilibrium.
        k_ro: Scale factor :math:`k_{ro}` of :math:`F_{rev}` [force·s/m]. 2: at
            :math:`p_{min}` and 0.2 m/s of closing speed it is 0.4, the attraction of a
            goal 0.4 m away.
        p_min: Minimum influence radius :math:`p_{min}` [m], where :math:`f_d = 1`.
            0.1 m: hand radius plus gripper radius, i.e. contact.
        p_max: Maximum influence radius :math:`p_{max}` [m], where :math:`f_d` starts.
            0.3 m: a hand moving at 1 m/s covers it in 0.2 s.
        gamma: Speed scale factor :math:`\gamma` [-]. 1: the hand counts as fast
            (:math:`k_v > 0`) when it moves faster than the end effector.
        speed: Speed setpoint [m/s]; 0.2 m/s as for the APF.
        t_m: The paper's :math:`\Delta t_m`, the time one planning step lasts [s].
            0.2 s, so the step far from the hand is ``speed * t_m`` = 4 cm.
        d0: The step :math:`d_0` within :math:`p_d` of the hand [m]. 0.03 m, which
            caps the speed near the hand at ``d0 / t_m`` = 0.15 m/s.
        p_d: Distance :math:`p_d` below which the step is ``d0`` [m]. 0.3 m; must be
            at least ``p_max`` (paper) and ``p0`` (so the uncapped "toGoal" step is
            only taken where no repulsion acts).
        rev_form: Which :math:`F_{rev}` to use: ``"safe"`` (default,
            :func:`~qp_psdapf.fields.velocity_repulsive_force_safe`, always away from
            the hand) or ``"literal"`` (the printed equation, which pulls towards it).
        goal_tolerance: Distance at which the goal counts as reached [m]. 2 mm.
    """

    k_att: float = 1.0
    k_rep: float = 0.05
    p0: float = 0.25
    n: float = 2.0
    k_ro: float = 2.0
    p_min: float = 0.1
    p_max: float = 0.3
    gamma: float = 1.0
    speed: float = 0.2
    t_m: float = 0.2
    d0: float = 0.03
    p_d: float = 0.3
    rev_form: Literal["safe", "literal"] = "safe"
    goal_tolerance: float = 0.002

    def __post_init__(self) -> None:
        _positive(self, "k_att", "p0", "n", "p_min", "p_max", "speed", "t_m", "d0", "p_d")
        _positive(self, "goal_tolerance")
        _non_negative(self, "k_rep", "k_ro", "gamma")
        name = type(self).__name__
        if not self.p_min < self.p_max:
            raise ConfigError(
                f"{name}: need p_min < p_max, got p_min={self.p_min!r}, p_max={self.p_max!r}"
            )
        if self.p_d < max(self.p_max, self.p0):
            raise ConfigError(
                f"{name}.p_d must be >= p_max and >= p0 (got p_d={self.p_d!r}, "
                f"p_max={self.p_max!r}, p0={self.p0!r})"
            )
        if self.rev_form not in ("safe", "literal"):
            raise ConfigError(f"{name}.rev_form must be 'safe' or 'literal', got {self.rev_form!r}")


@dataclass(frozen=True)
class PsdapfConfig(SdapfConfig):
    r"""Parameters of :class:`Psdapf`: those of SDAPF plus the psychological rules.

    Rates are per second; the planner applies ``rate * dt`` per tick, so the
    behaviour does not depend on the control rate.

    Attributes:
        speed: Nominal speed, the ceiling of the speed rule [m/s]; 0.2 m/s.
        speed_min: Floor of the speed rule [m/s]. 0.05 m/s: slow enough to be
            unthreatening, fast enough to keep progressing.
        v_b: The paper's :math:`V_b` as a rate: speed lost per second while the face
            is abnormal [m/s²]. 0.5: from 0.2 to 0.05 m/s in 0.3 s.
        v_max: The paper's :math:`V_{max}` as a rate: speed lost per second for a
            quarter turn of head/gaze (scaled by :math:`A_h / (\pi/2)`) [m/s²]; 0.5.
        v_up: Speed regained per second once the face is normal again [m/s²].
            0.25: back to nominal in 0.6 s, gentler than the slowing.
        step_min: Floor of the step rule [m]; 0.02 m as in the paper (a speed cap of
            ``step_min / t_m`` = 0.1 m/s).
        step_max: Ceiling and initial value of the step rule [m]. 0.05 m, above every
            SDAPF step away from the goal, so a normal face leaves SDAPF unchanged.
        step_decrement: Step lost per second while abnormal [m/s]. 0.1: to the floor
            in 0.3 s.
        step_increment: Step regained per second while normal [m/s]. 0.05.
        use_current_hand: Keep the current hand as an obstacle besides the predicted
            one (default). ``False`` is the paper's literal substitution, in which
            only the prediction repels.
    """

    speed_min: float = 0.05
    v_b: float = 0.5
    v_max: float = 0.5
    v_up: float = 0.25
    step_min: float = 0.02
    step_max: float = 0.05
    step_decrement: float = 0.1
    step_increment: float = 0.05
    use_current_hand: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        _positive(self, "speed_min", "step_min", "step_max")
        _non_negative(self, "v_b", "v_max", "v_up", "step_decrement", "step_increment")
        name = type(self).__name__
        if self.speed_min > self.speed:
            raise ConfigError(
                f"{name}: need speed_min <= speed, got {self.speed_min!r} > {self.speed!r}"
            )
        if self.step_min > self.step_max:
            raise ConfigError(
                f"{name}: need step_min <= step_max, got {self.step_min!r} > {self.step_max!r}"
            )


__all__ = ["PlainApfConfig", "PsdapfConfig", "SdapfConfig"]
