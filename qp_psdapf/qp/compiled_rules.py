r"""The P-SDAPF speed and step rules compiled, for the controller's compiled tick.

The formulas are the fields' own (:func:`~qp_psdapf.fields.rules.speed_rule`,
:func:`~qp_psdapf.fields.rules.step_rule`: one source for floats, arrays and this),
compiled here; given Python's ``max`` and ``min``
(:mod:`~qp_psdapf.core.python_minmax`) they give the bits of the float paths
:class:`~qp_psdapf.speed_step.SpeedAndStep` steps (tested). The fields package stays
free of numba; :mod:`qp_psdapf.core.kernel_cache` counts ``fields/rules.py`` among the
compiled sources (its docstring says it is numba-compiled).
"""

from __future__ import annotations

from typing import Any

import numba

from ..fields.rules import speed_rule, step_rule

#: :func:`~qp_psdapf.fields.rules.speed_rule`, compiled (call it with ``py_max``, ``py_min``).
speed_rule_compiled: Any = numba.njit(cache=True)(speed_rule)
#: :func:`~qp_psdapf.fields.rules.step_rule`, compiled (call it with ``py_max``, ``py_min``).
step_rule_compiled: Any = numba.njit(cache=True)(step_rule)

__all__ = ["speed_rule_compiled", "step_rule_compiled"]
