"""The psychological limits: the P-SDAPF reduction weighted by the distance to the person."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf.human import FaceState
from qp_psdapf.human.bodies import PART_KINDS, BodyPart, HumanBodies
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.qp.psychological_limits import (
    MotionBounds,
    PsychologicalLimits,
    nearest_measured_part,
)


def _slowed(config: ControllerConfig) -> PsychologicalLimits:
    limits = PsychologicalLimits(config)
    for k in range(300):  # 3 s of an abnormal face: the rules at their floors
        limits.advance(FaceState(t=0.01 * k, e_x=1), 0.01)
    return limits


def test_the_weight_is_one_near_zero_far_and_falls_in_between() -> None:
    limits = PsychologicalLimits(ControllerConfig(comfort_near=0.5, comfort_far=1.0))
    d = np.linspace(0.0, 1.5, 301)
    w = np.array([limits.weight(x) for x in d])
    assert np.all(w[d <= 0.5] == 1.0) and np.all(w[d >= 1.0] == 0.0)
    assert np.all(np.diff(w) <= 0.0)
    assert limits.weight(0.75) == pytest.approx(0.5)
    assert PsychologicalLimits(ControllerConfig(psych="paper")).weight(5.0) == 1.0


def test_nearest_measured_part_is_the_brute_force_distance_and_skips_the_rest() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        parts = [
            BodyPart.capsule(rng.normal(size=3), rng.normal(size=3), rng.uniform(0.0, 0.2),
                             kind=str(rng.choice(PART_KINDS)))
            for _ in range(4)
        ]  # fmt: skip
        bodies = HumanBodies.of(parts)
        x = rng.normal(size=3)
        expected = np.inf
        for p in parts:
            if p.kind != "measured":
                continue
            s = np.linspace(0.0, 1.0, 20001)[:, None]
            points = p.start + s * (p.end - p.start)
            expected = min(expected, float(np.min(np.linalg.norm(points - x, axis=1))) - p.radius)
        got = nearest_measured_part(x, bodies.start, bodies.end, bodies.radius, bodies.kind)
        assert got == pytest.approx(expected, abs=1e-6) if np.isfinite(expected) else got == np.inf


def _settled(limits: PsychologicalLimits, x: list[float], bodies: HumanBodies) -> MotionBounds:
    """The bounds at ``x`` after 2 s there (they move at the rules' rates)."""
    for _ in range(200):
        bounds = limits.bounds(np.array(x), bodies, 0.01)
    return bounds


def test_the_reduction_holds_near_the_person_and_lifts_far_from_them() -> None:
    config = ControllerConfig(comfort_near=0.5, comfort_far=1.0)
    f = config.psdapf
    paper = _slowed(ControllerConfig(psych="paper"))
    limits = _slowed(config)
    head = HumanBodies.of([BodyPart.sphere([1.0, 0.0, 1.0], 0.1, name="head")])
    literal = paper.bounds(np.array([5.0, 0.0, 1.0]), head, 0.01)
    assert literal.ee_bound == pytest.approx(min(f.speed_min, f.step_min / f.t_m))
    near = _settled(limits, [1.4, 0.0, 1.0], head)  # 0.3 m from the head's surface
    assert near.ee_bound == pytest.approx(literal.ee_bound)
    far = _settled(limits, [2.5, 0.0, 1.0], head)
    assert far.ee_bound == pytest.approx(min(f.speed, f.step_max / f.t_m))
    assert far.velocity_scale == pytest.approx(min(1.0, far.ee_bound / f.speed))
    between = _settled(limits, [1.85, 0.0, 1.0], head)  # 0.75 m: half the reduction
    assert literal.ee_bound < between.ee_bound < far.ee_bound
    # A path or a prediction is not the person: only measured parts count.
    ghost = HumanBodies.of([BodyPart.sphere([2.5, 0.0, 1.0], 0.1, kind="predicted")])
    assert _settled(limits, [2.5, 0.0, 1.0], ghost).ee_bound == pytest.approx(far.ee_bound)


def test_the_weighted_bound_moves_no_faster_than_the_rules() -> None:
    config = ControllerConfig()
    f = config.psdapf
    limits = _slowed(config)
    head = HumanBodies.of([BodyPart.sphere([1.0, 0.0, 1.0], 0.1, name="head")])
    previous = _settled(limits, [3.0, 0.0, 1.0], head).ee_bound
    rng = np.random.default_rng(2)
    for _ in range(300):  # the gripper jumping about near and far
        bound = limits.bounds(np.array([1.1 + rng.uniform(0.0, 0.5), 0.0, 1.0]), head, 0.01)
        change = bound.ee_bound - previous
        assert -f.v_b * 0.01 - 1e-12 <= change
        assert change <= max(f.v_up * 0.01, f.step_increment * 0.01 / f.t_m) + 1e-12
        previous = bound.ee_bound


def test_psych_must_be_a_known_law() -> None:
    with pytest.raises(ValueError, match="psych"):
        ControllerConfig(psych="calm")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="comfort_near"):
        ControllerConfig(comfort_near=1.0, comfort_far=0.5)
