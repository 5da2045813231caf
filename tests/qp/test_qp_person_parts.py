"""The compiled arrays of the perceived person's parts (qp/person_parts.py) against numpy."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf.core.rotations import x_axis_matrix
from qp_psdapf.human.bodies import MEASURED, PATH, PREDICTED
from qp_psdapf.qp.person_parts import (
    FOREARM,
    HAND,
    HAND_PATH,
    HEAD,
    PREDICTED_HAND,
    VECTORS,
    person_parts,
)


def reference(fixed, forearm, vectors, radii, present):
    """The rows built one by one with numpy, as the controller built them before the kernel."""
    head, hand, path_end, predicted, head_v, hand_v, direction = vectors
    head_r, hand_r, forearm_r, path_r, predicted_r, hand_u, path_u = radii
    rows = [(s, e, r, v, u, MEASURED) for s, e, r, v, u in zip(*fixed, strict=True)]
    if present & HEAD:
        rows.append((head, head, head_r, head_v, 0.0, MEASURED))
    if present & HAND:
        rows.append((hand, hand, hand_r, hand_v, hand_u, MEASURED))
    if present & FOREARM:
        rot = x_axis_matrix(tuple(direction.tolist()))
        start, end = rot @ forearm[0], rot @ forearm[1]
        rows.append((hand + start, hand + end, forearm_r, hand_v, hand_u, MEASURED))
    if present & HAND_PATH:
        rows.append((hand, path_end, path_r, hand_v, path_u, PATH))
    if present & PREDICTED_HAND:
        rows.append((predicted, predicted, predicted_r, np.zeros(3), 0.0, PREDICTED))
    starts, ends, rads, vels, uncs, kinds = zip(*rows, strict=True)
    return (
        np.array(starts, dtype=float),
        np.array(ends, dtype=float),
        np.array(rads, dtype=float),
        np.array(vels, dtype=float),
        np.array(uncs, dtype=float),
        np.array(kinds, dtype=np.intp),
    )


def random_inputs(rng: np.random.Generator, fixed_count: int):
    fixed = (
        rng.normal(size=(fixed_count, 3)),
        rng.normal(size=(fixed_count, 3)),
        rng.uniform(0.05, 0.2, fixed_count),
        rng.normal(size=(fixed_count, 3)) * rng.integers(0, 2),
        rng.uniform(0.0, 0.05, fixed_count),
    )
    # The scene's forearm lies along the hand's local x, a hair off it (as MuJoCo's
    # quaternion leaves it); any segment must come out the same.
    if rng.random() < 0.5:
        forearm = np.array([[0.28, 0.0, -2.4424906541753447e-17], [0.06, 0.0, 2.4e-17]])
    else:
        forearm = rng.normal(0.0, 0.2, (2, 3))
    vectors = rng.normal(size=(len(VECTORS), 3))
    choice = rng.integers(0, 4)
    if choice == 1:
        vectors[6] = (-1.0, 0.0, 0.0)  # opposite: half a turn
    elif choice == 2:
        vectors[6] = 0.0  # no direction: the identity
    radii = tuple(rng.uniform(0.0, 0.2, 7).tolist())
    return fixed, forearm, vectors, radii


@pytest.mark.parametrize("fixed_count", [0, 1, 3])
def test_the_compiled_parts_equal_numpy_bit_for_bit(fixed_count: int) -> None:
    rng = np.random.default_rng(fixed_count)
    for case in range(400):
        present = case % 32
        if fixed_count == 0 and present == 0:
            continue
        fixed, forearm, vectors, radii = random_inputs(rng, fixed_count)
        got = person_parts(*fixed, forearm, vectors, *radii, present)
        want = reference(fixed, forearm, vectors, radii, present)
        names = ("start", "end", "radius", "velocity", "uncertainty")
        for name, a, b in zip(names, got[:5], want[:5], strict=True):
            assert a.dtype == b.dtype and a.shape == b.shape, name
            assert np.array_equal(a, b), (name, case, present, np.abs(a - b).max())
        assert np.array_equal(got[5], want[5]) and got[5].dtype == np.intp
        assert np.array_equal(got[6], np.zeros(len(got[2]), dtype=np.intp))


def test_absent_parts_are_not_read() -> None:
    """Rows of parts that are not present may hold anything, NaN included."""
    rng = np.random.default_rng(3)
    fixed, forearm, vectors, radii = random_inputs(rng, 2)
    vectors[0] = vectors[2] = vectors[3] = np.nan  # head, path, predicted: absent
    got = person_parts(*fixed, forearm, vectors, *radii, HAND | FOREARM)
    assert all(np.all(np.isfinite(a)) for a in got[:5])
    assert got[2].shape == (4,)
