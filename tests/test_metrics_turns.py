"""Sharp turns and path length (qp_psdapf.analysis) on hand-made gripper paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _metrics_helpers import line_path
from numpy.testing import assert_allclose

from qp_psdapf import analysis as mt

DEG45 = math.radians(45.0)


def polygon_path(corners: list[list[float]], points_per_edge: int, start: float) -> np.ndarray:
    """A closed polygon traversed once, starting (and ending) ``start`` of the way along edge 0.

    Every edge is sampled with ``points_per_edge`` points including its corners, so the
    corners are vertices of the path at any density.
    """
    c = np.asarray(corners, dtype=float)
    k = len(c)
    u = np.linspace(0.0, 1.0, points_per_edge)[:, None]

    def edge(a: np.ndarray, b: np.ndarray, frac: np.ndarray) -> np.ndarray:
        return np.asarray(a + frac * (b - a))

    first = edge(c[0], c[1], np.array([[start]]))
    parts = [first, edge(first[0], c[1], u)]  # the rest of edge 0
    parts += [edge(c[i], c[(i + 1) % k], u) for i in range(1, k)]  # the full edges
    parts.append(edge(c[0], first[0], u))  # back along edge 0 to the start
    path = np.vstack(parts)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-15])
    return path[keep]


SQUARE = [[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [0.1, 0.1, 0.8], [0.0, 0.1, 0.8]]
TRIANGLE = [[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [0.05, 0.05 * math.sqrt(3), 0.8]]


# --- sharp turns -------------------------------------------------------------------------


@pytest.mark.parametrize("points_per_edge", [2, 3, 7, 41, 333, 2000])
@pytest.mark.parametrize("start", [0.5, 0.27, 0.813])
def test_square_has_four_sharp_turns_at_any_density(points_per_edge: int, start: float) -> None:
    path = polygon_path(SQUARE, points_per_edge, start)
    assert mt.sharp_turns(path) == 4


def test_square_started_at_a_corner_has_three() -> None:
    # The ends of a path are not vertices: the start/end corner has no turn.
    path = polygon_path(SQUARE, 50, 0.0)
    assert mt.sharp_turns(path) == 3


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_square_with_noise_below_the_step_still_has_four(seed: int) -> None:
    rng = np.random.default_rng(seed)
    path = polygon_path(SQUARE, 4000, 0.5 + 0.3 * rng.random())  # 25 µm spacing
    noisy = path + rng.uniform(-5e-4, 5e-4, path.shape)
    # The jitter dominates the polyline's own arc length (arc-length resampling
    # would see a random walk); the distance-gated resampling must not.
    assert mt.path_length(noisy) > 5 * mt.path_length(path)
    assert mt.sharp_turns(noisy) == 4


def test_straight_line_has_none_clean_or_noisy() -> None:
    assert mt.sharp_turns(line_path(2)) == 0
    assert mt.sharp_turns(line_path(5000)) == 0
    rng = np.random.default_rng(5)
    noisy = line_path(5000) + rng.uniform(-5e-4, 5e-4, (5000, 3))
    assert mt.sharp_turns(noisy) == 0


def test_circle_of_five_centimetres_has_none_but_a_tight_turn_counts() -> None:
    a = np.linspace(0.0, 2.0 * math.pi, 2000)
    circle = np.column_stack([0.05 * np.cos(a), 0.05 * np.sin(a), np.zeros_like(a)])
    angles = mt.turning_angles(mt.resample_path(circle))
    assert_allclose(angles, 0.1, atol=2e-3)  # 5 mm chord on r = 5 cm: 0.1 rad per vertex
    assert mt.sharp_turns(circle) == 0
    # a radius of 5 mm turns 1 rad (57°) per 5 mm chord: one long sharp turn, counted once
    small = circle / 10.0 + np.array([0.2, 0.0, 0.0])
    lead_in = np.column_stack([np.linspace(0.0, 0.2 + 0.005, 50), np.zeros(50), np.zeros(50)])
    assert mt.sharp_turns(np.vstack([lead_in, small])) == 1


def test_triangle_corners_split_over_two_vertices_count_once() -> None:
    # 120° turns: a chord that cuts a corner splits it into two angles that can
    # both exceed 45°. The count is by runs, so each corner counts once.
    split_found = False
    for start in np.linspace(0.3, 0.7, 9):
        path = polygon_path(TRIANGLE, 200, float(start))
        over = mt.turning_angles(mt.resample_path(path)) > DEG45
        split_found |= bool(np.any(over[1:] & over[:-1]))
        assert mt.sharp_turns(path) == 3
    assert split_found, "no offset straddled a corner: the test would not test the merge"


def test_hairpin_is_one_turn_and_zigzag_counts_each_corner() -> None:
    out = line_path(100, 0.1)
    assert mt.sharp_turns(np.vstack([out, out[::-1]])) == 1
    # zigzag: 5 legs of 3 cm at ±60° → 4 corners of 120°
    legs = [np.array([0.0, 0.0, 0.0])]
    for i in range(5):
        angle = math.radians(60.0 if i % 2 == 0 else -60.0)
        legs.append(legs[-1] + 0.03 * np.array([math.cos(angle), math.sin(angle), 0.0]))
    assert mt.sharp_turns(np.array(legs)) == 4


def test_sharp_turns_per_phase_drops_the_turn_at_a_goal_switch() -> None:
    # to the pick point along x, then to the place point along y: one 90° corner
    to_pick = np.column_stack([np.linspace(0, 0.1, 50), np.zeros(50), np.zeros(50)])
    to_place = np.column_stack([np.full(50, 0.1), np.linspace(0, 0.1, 50), np.zeros(50)])
    path = np.vstack([to_pick, to_place])
    phases = np.r_[np.zeros(50), np.ones(50)]
    assert mt.sharp_turns(path) == 1
    assert mt.sharp_turns(path, phases=phases) == 0
    with pytest.raises(ValueError, match="phases"):
        mt.sharp_turns(path, phases=phases[:10])


def test_resample_path_points_are_one_step_apart() -> None:
    path = polygon_path(SQUARE, 37, 0.4)
    r = mt.resample_path(path)
    assert_allclose(np.linalg.norm(np.diff(r, axis=0), axis=1), mt.SHARP_TURN_STEP, rtol=1e-9)
    assert len(r) == pytest.approx(0.4 / mt.SHARP_TURN_STEP, abs=3)  # corners cut a little
    # on a straight line: exactly every 5 mm of arc length, the last partial one dropped
    line = mt.resample_path(line_path(7, 0.0123))
    assert len(line) == 3
    assert_allclose(line[1] - line[0], 0.005 * np.array([0.6, 0.8, 0.0]), atol=1e-12)
    # a robot holding still with jitter below 5 mm has no segment at all
    rng = np.random.default_rng(0)
    assert len(mt.resample_path(rng.uniform(-1e-3, 1e-3, (3000, 3)))) == 1
    # 2-D paths and NaN rows
    assert mt.sharp_turns(polygon_path(SQUARE, 9, 0.5)[:, :2]) == 4
    with_nan = polygon_path(SQUARE, 20, 0.5)
    with_nan[10] = np.nan
    assert mt.sharp_turns(with_nan) == 4
    with pytest.raises(ValueError):
        mt.resample_path(line_path(5), step=0.0)


def test_path_length() -> None:
    assert mt.path_length(polygon_path(SQUARE, 13, 0.5)) == pytest.approx(0.4)
    assert mt.path_length(line_path(1)) == 0.0
