"""The compiled arrays of the perceived person's parts (qp/person_parts.py) against numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.core.rotations import x_axis_matrix
from qp_psdapf.human.bodies import MEASURED, PATH, PREDICTED
from qp_psdapf.qp import person_parts as pp


def reference_path(vectors, sizes):
    """The path's far end as the controller computed it in Python before the kernel."""
    lost = sizes[pp.LOST] != 0.0
    vx, vy, vz = (vectors[6] if lost else vectors[4]).tolist()
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    horizon = sizes[pp.PATH_HORIZON]
    if horizon <= 0.0 or speed <= 0.0 or speed < sizes[pp.PATH_MIN_SPEED]:
        return None
    hx, hy, hz = vectors[1].tolist()
    if lost:
        reach = sizes[pp.MAX_SPEED] * horizon
    else:
        reach = speed * horizon + 0.5 * sizes[pp.PATH_ACCELERATION] * horizon * horizon
    scale = reach / speed
    return np.array((hx + vx * scale, hy + vy * scale, hz + vz * scale))


def reference(fixed, forearm, vectors, sizes, present):
    """The rows built one by one with numpy, as the controller built them before the kernel.

    The head's and the elbow's uncertainties came later (each got a tracker of its own).
    """
    head, hand, predicted, head_v, hand_v, direction, _ = vectors
    s = sizes
    rows = [(a, b, r, v, u, MEASURED) for a, b, v, r, u in zip(*fixed[0], *fixed[1], strict=True)]
    if present & pp.HEAD:
        rows.append((head, head, s[pp.HEAD_RADIUS], head_v, s[pp.HEAD_UNCERTAINTY], MEASURED))
    if present & pp.HAND:
        rows.append((hand, hand, s[pp.HAND_RADIUS], hand_v, s[pp.HAND_UNCERTAINTY], MEASURED))
    if present & pp.FOREARM:
        rot = x_axis_matrix(tuple(direction.tolist()))
        a, b = rot @ forearm[0], rot @ forearm[1]
        rows.append(
            (
                hand + a,
                hand + b,
                s[pp.FOREARM_RADIUS],
                hand_v,
                s[pp.HAND_UNCERTAINTY] + s[pp.ELBOW_UNCERTAINTY],
                MEASURED,
            )
        )
    path = reference_path(vectors, sizes) if present & pp.HAND else None
    if path is not None:
        present |= pp.HAND_PATH
        rows.append((hand, path, s[pp.PATH_RADIUS], hand_v, s[pp.PATH_UNCERTAINTY], PATH))
    if present & pp.PREDICTED_HAND:
        rows.append((predicted, predicted, s[pp.PREDICTED_RADIUS], np.zeros(3), 0.0, PREDICTED))
    starts, ends, rads, vels, uncs, kinds = zip(*rows, strict=True)
    arrays = (
        np.array(starts, dtype=float),
        np.array(ends, dtype=float),
        np.array(rads, dtype=float),
        np.array(vels, dtype=float),
        np.array(uncs, dtype=float),
    )
    return arrays, np.array(kinds, dtype=np.intp), present


def random_inputs(rng: np.random.Generator, fixed_count: int):
    fixed = (
        np.stack(
            (
                rng.normal(size=(fixed_count, 3)),
                rng.normal(size=(fixed_count, 3)),
                rng.normal(size=(fixed_count, 3)) * rng.integers(0, 2),
            )
        ),
        np.stack((rng.uniform(0.05, 0.2, fixed_count), rng.uniform(0.0, 0.05, fixed_count))),
    )
    # The scene's forearm lies along the hand's local x, a hair off it (as MuJoCo's
    # quaternion leaves it); any segment must come out the same.
    if rng.random() < 0.5:
        forearm = np.array([[0.28, 0.0, -2.4424906541753447e-17], [0.06, 0.0, 2.4e-17]])
    else:
        forearm = rng.normal(0.0, 0.2, (2, 3))
    vectors = rng.normal(size=(len(pp.VECTORS), 3))
    choice = rng.integers(0, 4)
    if choice == 1:
        vectors[5] = (-1.0, 0.0, 0.0)  # opposite: half a turn
    elif choice == 2:
        vectors[5] = 0.0  # no direction: the identity
    sizes = rng.uniform(0.0, 0.2, len(pp.SIZES))
    sizes[pp.PATH_HORIZON] = rng.choice((0.0, 0.3, 0.7))
    sizes[pp.PATH_ACCELERATION] = rng.uniform(0.0, 6.0)
    sizes[pp.PATH_MIN_SPEED] = rng.choice((0.0, 0.25, 5.0))  # 5 m/s: no path
    sizes[pp.LOST] = float(rng.integers(0, 2))
    sizes[pp.MAX_SPEED] = 2.0
    if rng.random() < 0.1:
        vectors[4] = vectors[6] = 0.0  # a still hand: no path even at min speed 0
    return fixed, forearm, vectors, sizes


def run(fixed, forearm, vectors, sizes, present):
    rows = fixed[0].shape[1] + pp.MAX_TRACKED
    out_vectors, out_scalars = np.full((3, rows, 3), np.nan), np.full((2, rows), np.nan)
    got = pp.person_parts(*fixed, forearm, vectors, sizes, present, out_vectors, out_scalars)
    return out_vectors, out_scalars, got


@pytest.mark.parametrize("fixed_count", [0, 1, 3])
def test_the_compiled_parts_equal_numpy_bit_for_bit(fixed_count: int) -> None:
    rng = np.random.default_rng(fixed_count)
    paths = 0
    for case in range(400):
        present = case % 32 & ~pp.HAND_PATH
        fixed, forearm, vectors, sizes = random_inputs(rng, fixed_count)
        out_vectors, out_scalars, got = run(fixed, forearm, vectors, sizes, present)
        if not (present or fixed_count):
            continue  # no rows: the controller does not call the kernel
        want, kinds, want_present = reference(fixed, forearm, vectors, sizes, present)
        assert got == want_present
        paths += bool(got & pp.HAND_PATH)
        n = len(kinds)
        planes = (
            out_vectors[pp.START, :n],
            out_vectors[pp.END, :n],
            out_scalars[pp.RADIUS, :n],
            out_vectors[pp.VELOCITY, :n],
            out_scalars[pp.UNCERTAINTY, :n],
        )
        names = ("start", "end", "radius", "velocity", "uncertainty")
        for name, a, b in zip(names, planes, want, strict=True):
            assert a.shape == np.shape(b), name
            assert np.array_equal(a, b), (name, case, present, np.abs(a - b).max())
        assert np.array_equal(pp.part_kinds(fixed_count, got), kinds)
        assert np.all(np.isnan(out_scalars[:, n:]))  # rows past those written untouched
    assert paths > 20  # the path's branches were exercised


def test_absent_parts_are_not_read() -> None:
    """Rows of parts that are not present may hold anything, NaN included."""
    rng = np.random.default_rng(3)
    fixed, forearm, vectors, sizes = random_inputs(rng, 2)
    vectors[0] = vectors[2] = np.nan  # head, predicted: absent
    sizes[pp.PATH_HORIZON] = 0.0  # no path
    out_vectors, out_scalars, got = run(fixed, forearm, vectors, sizes, pp.HAND | pp.FOREARM)
    assert got == pp.HAND | pp.FOREARM
    assert np.all(np.isfinite(out_vectors[:, :4])) and np.all(np.isfinite(out_scalars[:, :4]))


def test_a_lost_track_reaches_along_its_heading_at_the_largest_speed() -> None:
    """While lost: from the hand along the heading, max_speed x horizon, whatever its speed."""
    vectors = np.zeros((len(pp.VECTORS), 3))
    vectors[1] = (0.5, 0.0, 1.0)  # the hand
    vectors[4] = (9.0, 9.0, 9.0)  # a velocity not used while lost
    for heading in (0.3, 2.0, 3.5):  # slower, as fast as and faster than the largest speed
        vectors[6] = (0.0, heading, 0.0)
        sizes = np.zeros(len(pp.SIZES))
        sizes[pp.PATH_HORIZON], sizes[pp.LOST], sizes[pp.MAX_SPEED] = 0.5, 1.0, 2.0
        end = np.zeros(3)
        assert pp.hand_path_end(vectors, sizes, end)
        np.testing.assert_allclose(end, (0.5, 1.0, 1.0), atol=1e-15)
    sizes[pp.LOST] = 0.0  # tracked: along the velocity, speed x horizon (no speed-up)
    assert pp.hand_path_end(vectors, sizes, end)
    np.testing.assert_allclose(end, (0.5 + 4.5, 4.5, 1.0 + 4.5), atol=1e-12)
