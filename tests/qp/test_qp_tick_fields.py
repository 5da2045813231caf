"""The tick's rules, bounds and forces in one compiled call, against the Python they replace.

The reference below is the controller's tick before the call was compiled: the P-SDAPF
rules of :class:`~qp_psdapf.speed_step.SpeedAndStep` (Python floats), the
distance-weighted bounds written out with Python's ``min`` and ``max``, the gripper's
velocity from its last position, :func:`~qp_psdapf.qp.forces.repulsive_forces` and the
net force with its scale. :class:`TickFields` must give the same bits, tick after tick,
for every mode (no psychology, a lost face, a face), both readings of the psychology,
one or two obstacle points, non-finite turns and obstacle points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.human import FaceState
from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.qp.forces import repulsive_forces
from qp_psdapf.qp.psychological_limits import PsychologicalLimits, nearest_measured_part
from qp_psdapf.qp.tasks import DistanceRepulsionTask, GoalAttractionTask, VelocityRepulsionTask
from qp_psdapf.qp.tick_fields import F_NET, F_REP, F_REV, TickFields
from qp_psdapf.speed_step import SpeedAndStep


class Reference:
    """The tick's fields as the controller computed them in Python."""

    def __init__(self, config: ControllerConfig) -> None:
        self.config = config
        self.rules = SpeedAndStep(config.psdapf)
        f = config.psdapf
        self.weighted = (f.speed, f.step_max)
        self.previous: list[float] | None = None

    def tick(self, face, x, goal, points, bodies):  # type: ignore[no-untyped-def]
        cfg, f, dt = self.config, self.config.psdapf, self.config.dt
        if not cfg.uses_psychology:
            self.rules.nominal()
        elif not face.valid:
            self.rules.cautious()
        else:
            self.rules.advance(face.e_x, face.attention, face.a_h, face.abnormal, dt)
        speed, step = self.rules.speed, self.rules.step
        if cfg.psych != "paper":
            d = nearest_measured_part(x, bodies.start, bodies.end, bodies.radius, bodies.kind)
            u = min(max((d - cfg.comfort_near) / (cfg.comfort_far - cfg.comfort_near), 0.0), 1.0)
            w = 1.0 - u * u * (3.0 - 2.0 * u)
            last_speed, last_step = self.weighted
            speed = min(
                max(f.speed - w * (f.speed - speed), last_speed - f.v_b * dt),
                last_speed + f.v_up * dt,
            )
            step = min(
                max(f.step_max - w * (f.step_max - step), last_step - f.step_decrement * dt),
                last_step + f.step_increment * dt,
            )
            self.weighted = (speed, step)
        step_rate = step / f.t_m
        ee_bound = min(speed, step_rate)
        bounds = (ee_bound, min(1.0, ee_bound / f.speed), step_rate)
        xs = x.tolist()
        v_ee: tuple[float, ...] | np.ndarray = np.zeros(3)
        if self.previous is not None:
            v_ee = tuple((a - b) * (1.0 / dt) for a, b in zip(xs, self.previous, strict=True))
        self.previous = xs
        f_rep, f_rev = repulsive_forces(f, x, v_ee, goal, points)
        (g0, g1, g2), (r0, r1, r2), (v0, v1, v2) = goal.tolist(), f_rep.tolist(), f_rev.tolist()
        k, wr, wv = cfg.k_att, cfg.repulsion_weight, cfg.velocity_repulsion_weight
        f_net = [
            k * (g0 - xs[0]) + wr * r0 + wv * v0,
            k * (g1 - xs[1]) + wr * r1 + wv * v1,
            k * (g2 - xs[2]) + wr * r2 + wv * v2,
        ]
        net = math.sqrt(sum(v * v for v in f_net))
        sigma = 1.0 if net <= ee_bound else ee_bound / net
        ex, ey, ez = xs[0] - g0, xs[1] - g1, xs[2] - g2
        return bounds, sigma, math.sqrt(ex * ex + ey * ey + ez * ez), f_rep, f_rev, f_net


def _same(a: object, b: object) -> bool:
    """Equal to the bit, NaN included."""
    return bool(
        np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)
    )


def _faces(rng: np.random.Generator, t: float) -> FaceState:
    kind = rng.uniform()
    if kind < 0.1:
        return FaceState(t=t, valid=False, e_x=1, attention=1, expression_confidence=0.0)
    a_h = float(rng.choice([rng.uniform(0.0, 1.2), math.nan, math.inf])) if kind < 0.2 else 0.0
    if 0.2 <= kind < 0.6:
        a_h = float(rng.uniform(0.0, 1.0))
    return FaceState(t=t, e_x=int(rng.integers(2)), attention=int(rng.integers(2)), a_h=a_h)


@pytest.mark.parametrize(
    "config",
    [ControllerConfig(), ControllerConfig(psych="paper"), ControllerConfig(method="qp_no_psych")],
    ids=["distance", "paper", "no psychology"],
)
def test_the_compiled_tick_equals_the_python_it_replaced(config: ControllerConfig, scene) -> None:
    """The tasks' rows too: the forces the call writes in, the setters' bits."""
    rng = np.random.default_rng(11)
    terms = _force_tasks(scene, config)
    setters = _force_tasks(scene, config)
    fields, reference = TickFields(config, *terms), Reference(config)
    psychology = PsychologicalLimits(config)
    person = HumanBodies.of(
        [
            BodyPart.sphere((0.6, 0.0, 0.9), 0.05),
            BodyPart.capsule((0.7, 0.0, 0.9), (0.9, 0.1, 0.9), 0.04),
            BodyPart.sphere((0.5, 0.2, 0.9), 0.05, kind="predicted"),
        ]
    )
    x = np.array([0.5, 0.0, 0.9])
    speeds: list[float] = []
    seen = set()
    for k in range(600):
        x = x + rng.normal(0.0, 0.01, 3)
        goal = np.array([0.6, -0.2, 0.8]) + rng.normal(0.0, 0.05, 3)
        hand = x + rng.normal(0.0, 0.2, 3)
        points = [(hand, rng.normal(0.0, 0.5, 3))]
        if rng.uniform() < 0.5:
            predicted = (hand + rng.normal(0.0, 0.1, 3), rng.normal(0.0, 0.5, 3))
            if rng.uniform() < 0.05:
                predicted = (np.full(3, math.nan), predicted[1])  # the fields' own path
            points.append(predicted)
        bodies = person if rng.uniform() < 0.8 else HumanBodies()
        face = _faces(rng, 0.01 * k)
        bounds, sigma, distance = fields.compute(psychology, face, x, goal, points, bodies)
        want = reference.tick(face, x, goal, points, bodies)
        assert _same(bounds, want[0]) and _same(sigma, want[1]) and _same(distance, want[2])
        assert _same(fields.forces[F_REP], want[3]) and _same(fields.forces[F_REV], want[4])
        assert _same(fields.forces[F_NET], want[5])
        attraction, repulsion, velocity_repulsion = setters
        attraction.goal = goal
        attraction.set_scale(want[1], config.dt)
        repulsion.set_force(want[3], want[1], config.dt)
        velocity_repulsion.set_force(want[4], want[1], config.dt)
        for mine, theirs in zip(terms, setters, strict=True):
            assert mine.row.tobytes() == theirs.row.tobytes()
        rules = psychology.speed_step
        assert (rules.speed, rules.step) == (reference.rules.speed, reference.rules.step)
        if config.psych != "paper":
            assert psychology.weighted == reference.weighted
        speeds.append(rules.speed)
        seen.add(bounds[0])
    if config.uses_psychology:  # the faces moved the rules over most of their range
        f = config.psdapf
        assert max(speeds) - min(speeds) > 0.5 * (f.speed - f.speed_min) and len(seen) > 20


def _force_tasks(scene, config: ControllerConfig):
    """The attraction and the two repulsions, as the controller builds them."""
    reference = config.attraction_cost**2
    return (
        GoalAttractionTask(scene, cost=config.attraction_cost, k_att=config.k_att),
        DistanceRepulsionTask(scene, config.repulsion_weight, reference),
        VelocityRepulsionTask(scene, config.velocity_repulsion_weight, reference),
    )


def test_a_gripper_without_a_last_position_is_still() -> None:
    fields = TickFields(ControllerConfig())
    psychology = PsychologicalLimits(ControllerConfig())
    x, goal = np.array([0.5, 0.0, 0.9]), np.array([0.6, 0.0, 0.9])
    points = [(np.array([2.0, 0.0, 0.9]), np.zeros(3))]
    fields.compute(psychology, FaceState(t=0.0), x, goal, points, HumanBodies())
    assert np.all(fields.gripper_velocity == 0.0)
    fields.compute(psychology, FaceState(t=0.01), x + 0.001, goal, points, HumanBodies())
    np.testing.assert_allclose(fields.gripper_velocity, 0.1, rtol=1e-9)
    fields.reset(x)
    fields.compute(psychology, FaceState(t=0.02), x + 0.002, goal, points, HumanBodies())
    np.testing.assert_allclose(fields.gripper_velocity, 0.2, rtol=1e-9)
