r"""The P-SDAPF speed and step rules compiled, for the controller's compiled tick.

The formulas are the fields' own (:func:`~qp_psdapf.fields.rules.speed_rule`,
:func:`~qp_psdapf.fields.rules.step_rule`, one source for floats, arrays and this),
compiled here with Python's ``max`` and ``min``: the same bits as
:func:`~qp_psdapf.fields.rules.speed_update` and
:func:`~qp_psdapf.fields.rules.step_update`, the float paths
:class:`~qp_psdapf.speed_step.SpeedAndStep` steps (tested). The fields package stays
free of numba; :mod:`qp_psdapf.core.kernel_cache` counts ``fields/rules.py`` among the
compiled sources (its docstring says it is numba-compiled).
"""

from __future__ import annotations

from typing import Any

import numba

from ..core.python_minmax import py_max, py_min
from ..fields.rules import speed_rule, step_rule

_speed_rule: Any = numba.njit(cache=True)(speed_rule)
_step_rule: Any = numba.njit(cache=True)(step_rule)


@numba.njit(cache=True)
def speed_update_compiled(
    speed: float,
    v_max: float,
    a_h: float,
    e_x: float,
    v_b: float,
    h: float,
    speed_min: float,
    speed_max: float,
    v_up: float,
) -> float:
    """:func:`~qp_psdapf.fields.rules.speed_update`, compiled (same arguments, same bits)."""
    recover = v_up if (e_x == 0.0 and h == 0.0) else 0.0
    rates = (e_x, h, a_h, v_max, v_b)
    return _speed_rule(speed, recover, rates, (speed_min, speed_max), py_max, py_min)


@numba.njit(cache=True)
def step_update_compiled(
    step: float,
    abnormal: bool,
    step_min: float,
    step_max: float,
    decrement: float,
    increment: float,
) -> float:
    """:func:`~qp_psdapf.fields.rules.step_update`, compiled (same arguments, same bits)."""
    shrink = 1.0 if abnormal else 0.0
    bounds, changes = (step_min, step_max), (decrement, increment)
    return _step_rule(step, shrink, bounds, changes, py_max, py_min)


__all__ = ["speed_update_compiled", "step_update_compiled"]
