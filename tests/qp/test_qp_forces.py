"""The compiled P-SDAPF repulsions (qp/forces.py) against the fields' own functions."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf import fields as eq
from qp_psdapf.planners import PsdapfConfig
from qp_psdapf.qp.forces import repulsive_forces

CONFIG = PsdapfConfig()


def reference(
    config: PsdapfConfig,
    x: np.ndarray,
    v_ee: np.ndarray,
    goal: np.ndarray,
    points: list[tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray]:
    """The sum through the fields' public functions, gated as the controller gates it."""
    f_rep, f_rev = np.zeros(3), np.zeros(3)
    for x_o, v_o in points:
        p = float(np.linalg.norm(x - x_o))
        if p < config.p0:
            f_rep = f_rep + eq.repulsive_force(x, goal, x_o, config.k_rep, config.p0, config.n)
        if p < config.p_max:
            f_rev = f_rev + eq.velocity_repulsive_force_safe(
                x, v_ee, x_o, v_o, config.k_ro, config.p_min, config.p_max, config.gamma
            )
    return f_rep, f_rev


def random_case(rng: np.random.Generator, count: int) -> tuple[np.ndarray, ...]:
    x = rng.uniform(-0.5, 0.5, 3)
    scale = rng.choice([1e-7, 1e-3, 0.05, 0.2, 0.5])
    points = [
        (x + rng.normal(0.0, scale, 3), rng.normal(0.0, rng.choice([0.0, 0.1, 1.0]), 3))
        for _ in range(count)
    ]
    goal = x + rng.normal(0.0, rng.choice([1e-8, 0.1, 0.5]), 3)
    return x, rng.normal(0.0, 0.3, 3), goal, points


@pytest.mark.parametrize("count", [0, 1, 2])
def test_compiled_forces_equal_the_fields(count: int) -> None:
    rng = np.random.default_rng(count)
    worst = 0.0
    active = 0
    for _ in range(3000):
        x, v_ee, goal, points = random_case(rng, count)
        got = repulsive_forces(CONFIG, x, v_ee, goal, points)
        want = reference(CONFIG, x, v_ee, goal, points)
        for g, w in zip(got, want, strict=True):
            assert g.shape == (3,)
            worst = max(worst, float(np.max(np.abs(g - w)) / max(1.0, float(np.max(np.abs(w))))))
        active += int(np.any(want[0] != 0.0) or np.any(want[1] != 0.0))
    assert worst <= 1e-12
    if count:
        assert active > 500  # the cases reach inside the radii, not only the far field


def test_edge_cases_equal_the_fields() -> None:
    x = np.array([0.1, 0.2, 0.3])
    cases = [
        (x.copy(), np.zeros(3)),  # on the gripper: no away direction
        (x + 1e-160, np.array([0.0, 0.0, 1.0])),  # subnormal-scale offset
        (x + np.array([CONFIG.p0, 0.0, 0.0]), np.zeros(3)),  # on the radius
        (x + np.array([CONFIG.p_max - 1e-12, 0.0, 0.0]), np.array([-2.0, 0.0, 0.0])),
    ]
    for goal in (x.copy(), x + 0.3):
        for point in cases:
            for v_ee in (np.zeros(3), np.array([0.3, 0.0, 0.0])):
                got = repulsive_forces(CONFIG, x, v_ee, goal, [point])
                want = reference(CONFIG, x, v_ee, goal, [point])
                np.testing.assert_allclose(got[0], want[0], rtol=1e-12, atol=0.0)
                np.testing.assert_allclose(got[1], want[1], rtol=1e-12, atol=0.0)


def test_non_finite_input_takes_the_fields_path() -> None:
    x = np.array([0.0, 0.0, 0.0])
    hand = np.array([np.nan, 0.0, 0.0])
    f_rep, f_rev = repulsive_forces(CONFIG, x, np.zeros(3), x + 0.2, [(hand, np.zeros(3))])
    want = reference(CONFIG, x, np.zeros(3), x + 0.2, [(hand, np.zeros(3))])
    np.testing.assert_array_equal(f_rep, want[0])
    np.testing.assert_array_equal(f_rev, want[1])


def test_lists_and_readonly_arrays_give_the_same_forces() -> None:
    x = np.array([0.0, 0.1, 0.2])
    hand = x + np.array([0.08, 0.0, 0.0])
    frozen = hand.copy()
    frozen.setflags(write=False)
    want = repulsive_forces(CONFIG, x, np.zeros(3), x + 0.3, [(hand, np.zeros(3))])
    for point in (frozen, hand.tolist()):
        got = repulsive_forces(CONFIG, x.tolist(), [0, 0, 0], x + 0.3, [(point, np.zeros(3))])
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])


def test_the_away_direction_is_kept() -> None:
    """F_rev never pulls towards a hand the gripper closes on."""
    rng = np.random.default_rng(7)
    for _ in range(500):
        x, v_ee, goal, points = random_case(rng, 1)
        _, f_rev = repulsive_forces(CONFIG, x, v_ee, goal, points)
        assert float(f_rev @ (points[0][0] - x)) <= 1e-12


def test_each_configuration_gets_its_own_gains() -> None:
    """The kernel's parameters are built once per configuration: alternating between
    two configurations (and a third equal to the first but another object) gives each
    its own forces, those of the fields."""
    rng = np.random.default_rng(7)
    stiff = PsdapfConfig(k_rep=3.0 * CONFIG.k_rep, k_ro=2.0 * CONFIG.k_ro)
    again = PsdapfConfig()
    for _ in range(20):
        x, v_ee, goal, points = random_case(rng, 2)
        points = [(x + 0.15 * (p - x) / max(np.linalg.norm(p - x), 1e-9), v) for p, v in points]
        results = {}
        for name, config in (("default", CONFIG), ("stiff", stiff), ("again", again)):
            f_rep, f_rev = repulsive_forces(config, x, v_ee, goal, points)
            ref_rep, ref_rev = reference(config, x, v_ee, goal, points)
            np.testing.assert_allclose(f_rep, ref_rep, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(f_rev, ref_rev, rtol=1e-12, atol=1e-15)
            results[name] = f_rep
        np.testing.assert_array_equal(results["default"], results["again"])
        assert np.any(results["default"] != 0.0)  # inside p0: the gains matter
        assert not np.allclose(results["default"], results["stiff"])
