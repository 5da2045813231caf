"""The qp_psdapf.fields package: its public names, its imports, its errors."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from _fields_helpers import ZERO3

from qp_psdapf import fields
from qp_psdapf.core.exceptions import ConfigError, QpPsdapfError

# --- the package: its public names, its imports, its errors --------------------------------

#: The public contract of ``qp_psdapf.fields`` (the names the single module had).
PUBLIC = {
    "DISTANCE_EPS": float,
    "HALF_PI": float,
    "attractive_force": None,
    "classic_repulsive_force": None,
    "distance_factor": None,
    "distance_scale": None,
    "predicted_hand_position": None,
    "predicted_hand_velocity": None,
    "psdapf_speed": None,
    "psdapf_step_size": None,
    "psdapf_velocity": None,
    "repulsive_force": None,
    "repulsive_force_literal": None,
    "repulsive_force_terms": None,
    "sdapf_step_size": None,
    "speed_factor": None,
    "turning_angle": None,
    "velocity_repulsive_force": None,
    "velocity_repulsive_force_safe": None,
}


def test_fields_keeps_its_public_names() -> None:
    assert set(fields.__all__) == set(PUBLIC) - {"HALF_PI"}
    for name, kind in PUBLIC.items():
        value = getattr(fields, name)
        assert isinstance(value, kind) if kind else callable(value), name
    assert fields.DISTANCE_EPS == 1e-6
    assert math.pi / 2.0 == fields.HALF_PI
    for alias in ("ArrayLike", "FloatArray", "IntArray"):
        assert hasattr(fields, alias)


def test_fields_imports_only_numpy_and_core() -> None:
    """fields sits on core alone: the rest of the package uses it, it uses none of it."""
    outside = {"__future__", "collections", "math", "numpy", "typing"}
    for path in sorted(Path(fields.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                assert {a.name.split(".")[0] for a in node.names} <= outside, path.name
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                assert (node.module or "").split(".")[0] in outside, path.name
            elif isinstance(node, ast.ImportFrom) and node.level > 1:
                assert node.level == 2 and (node.module or "").startswith("core"), path.name


@pytest.mark.parametrize(
    "call",
    [
        lambda: fields.turning_angle(0.3, 0.0, 0.0),
        lambda: fields.predicted_hand_velocity(ZERO3, ZERO3, 0.0),
        lambda: fields.distance_scale(0.3, 0.1),
        lambda: fields.distance_scale(np.array([0.3]), np.array([0.1])),
        lambda: fields.speed_factor(ZERO3, ZERO3, -1.0),
        lambda: fields.velocity_repulsive_force(ZERO3, ZERO3, ZERO3, ZERO3, -1.0, 0.1, 0.3, 1.0),
        lambda: fields.velocity_repulsive_force_safe(
            ZERO3, ZERO3, ZERO3, ZERO3, 1.0, 0.3, 0.1, 1.0
        ),
        lambda: fields.classic_repulsive_force(ZERO3, ZERO3, 1.0, 0.0),
        lambda: fields.repulsive_force_terms(ZERO3, ZERO3, ZERO3, -1.0, 0.25, 2.0),
        lambda: fields.repulsive_force_literal(ZERO3, ZERO3, ZERO3, 1.0, 0.25, 0),
        lambda: fields.sdapf_step_size(0.5, 0.0, ZERO3, 0.2, 0.0, 0.3, 0.5),
        lambda: fields.psdapf_speed(0.1, -0.1, 0.0, 0, 0.05, 0),
        lambda: fields.psdapf_step_size(0.05, True, 0.0, 0.05, 0.01, 0.01),
    ],
)
def test_bad_parameters_raise_config_errors(call) -> None:
    with pytest.raises(ConfigError) as info:
        call()
    assert isinstance(info.value, QpPsdapfError) and isinstance(info.value, ValueError)
