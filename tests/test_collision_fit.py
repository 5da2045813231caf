"""Fitted primitives bound their points, and are tight."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from qp_psdapf import RobotModelError
from qp_psdapf.robot.collision_fit import enclosing_circle, fit_box, fit_capsule, read_stl_vertices

coords = st.floats(-1.0, 1.0, allow_nan=False, width=32)


@settings(max_examples=80, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(2, 40), st.just(2)), elements=coords))
def test_enclosing_circle_encloses_and_touches(points):
    center, radius = enclosing_circle(points)
    dist = np.linalg.norm(points - center, axis=1)
    assert dist.max() <= radius + 1e-9
    assert dist.max() >= radius - 1e-9  # at least one point on the circle


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(4, 60), st.just(3)), elements=coords))
def test_capsule_bounds_points(points):
    if np.ptp(points, axis=0).max() < 1e-3:
        return
    capsule = fit_capsule(points)
    assert capsule.distance(points).max() <= 1e-7


def test_capsule_of_a_segment_cloud_is_tight():
    rng = np.random.default_rng(0)
    t = rng.uniform(0, 1, 500)
    direction = rng.normal(size=(500, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    points = np.outer(t, [0.0, 0.0, 0.3]) + 0.05 * direction  # a capsule of radius 0.05
    capsule = fit_capsule(points)
    assert capsule.radius == pytest.approx(0.05, abs=2e-3)
    assert np.linalg.norm(capsule.end - capsule.start) == pytest.approx(0.3, abs=0.02)


def test_margin_is_minkowski_padding():
    rng = np.random.default_rng(1)
    points = rng.normal(size=(200, 3)) * [0.2, 0.05, 0.05]
    plain, padded = fit_capsule(points), fit_capsule(points, margin=0.01)
    assert padded.radius == pytest.approx(plain.radius + 0.01)
    assert np.allclose(padded.start, plain.start) and np.allclose(padded.end, plain.end)


def test_box_bounds_points():
    rng = np.random.default_rng(2)
    points = rng.uniform(-1, 1, size=(100, 3)) * [0.1, 0.2, 0.3] + 0.5
    box = fit_box(points, margin=0.001)
    assert np.all(np.abs(points - box.center) <= box.half_extents)


def test_bad_inputs(tmp_path):
    with pytest.raises(RobotModelError):
        fit_capsule(np.zeros((1, 3)))
    with pytest.raises(RobotModelError):
        fit_capsule(np.zeros((5, 3)), margin=-1.0)
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"\x00" * 90)
    with pytest.raises(RobotModelError, match=r"junk\.stl"):
        read_stl_vertices(junk)
    with pytest.raises(RobotModelError, match="cannot read"):
        read_stl_vertices(tmp_path / "missing.stl")
    ascii_stl = tmp_path / "tri.stl"
    ascii_stl.write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n"
    )
    assert read_stl_vertices(ascii_stl).shape == (3, 3)
