r"""The paper's equations, as pure vectorisable numpy functions.

One home for each equation of P-SDAPF (Ling, Liu and Tian) and of the SDAPF it
extends. Positions are in [m], velocities in [m/s], angles in [rad]; forces are
in the field's own "N-like" units (they are only ever compared with each other
or normalised into a direction). Every function is free of state and imports
nothing from the rest of the package but :mod:`qp_psdapf.core` (its errors), so
the human-state code, the task-space planners and the QP controller all compute
a given equation the same way.

The modules, one family of equations each:

- :mod:`~qp_psdapf.fields.prediction`: attention and hand-motion prediction
  (Sec. III-C): :func:`turning_angle`, :func:`predicted_hand_position`,
  :func:`predicted_hand_velocity`.
- :mod:`~qp_psdapf.fields.forces`: the position fields: :func:`attractive_force`,
  :func:`classic_repulsive_force`, :func:`repulsive_force` (and its terms and
  literal form).
- :mod:`~qp_psdapf.fields.velocity_repulsion`: :func:`distance_factor`,
  :func:`speed_factor` and the velocity repulsive force :math:`F_{rev}`.
- :mod:`~qp_psdapf.fields.rules`: the speed and step rules: :func:`sdapf_step_size`,
  :func:`psdapf_velocity`, :func:`psdapf_speed`, :func:`psdapf_step_size`.
- :mod:`~qp_psdapf.fields.vectors`: the vector helpers they share, in a batch
  (numpy) and a one-point (float) form.

Shapes: positions and velocities are 3-vectors, or stacks of them of shape
``(..., 3)`` that broadcast against each other; distances, rates and flags are
scalars or arrays of the matching leading shape ``(...)``. Gains and radii are
scalars. For single finite points some equations take a float fast path (the
controller calls them every tick); it shares the batch path's formulas and agrees
with it to the last bit of a norm.

Where the paper's literal equation is unsafe or ill-posed, the literal form
keeps the contract name and a safe variant sits next to it
(:func:`velocity_repulsive_force_safe`, :func:`psdapf_speed`); the printed
vector power of :math:`F_{rep}` is kept as :func:`repulsive_force_literal`.
``docs/interpretation.md`` says which form the planners and the controller use,
and why.

Distances near zero: wherever a magnitude divides by a distance ``p`` (or by
the goal distance :math:`\rho_g`) it uses :math:`\max(p, \epsilon)` with
:data:`DISTANCE_EPS` instead, so results stay finite (very large, never
``inf`` or NaN); directions are exact unit vectors down to any non-zero
distance. At exactly zero distance (robot on the obstacle, or on the goal) the
direction is undefined and taken as the zero vector.

Errors: invalid gains, radii or periods raise
:class:`~qp_psdapf.core.exceptions.ConfigError` (a ``ValueError``).
"""

from __future__ import annotations

from .forces import (
    attractive_force,
    classic_repulsive_force,
    repulsive_force,
    repulsive_force_literal,
    repulsive_force_terms,
)
from .prediction import predicted_hand_position, predicted_hand_velocity, turning_angle
from .rules import psdapf_speed, psdapf_step_size, psdapf_velocity, sdapf_step_size
from .vectors import DISTANCE_EPS
from .vectors import HALF_PI as HALF_PI
from .vectors import ArrayLike as ArrayLike
from .vectors import FloatArray as FloatArray
from .vectors import IntArray as IntArray
from .velocity_repulsion import (
    distance_factor,
    distance_scale,
    speed_factor,
    velocity_repulsive_force,
    velocity_repulsive_force_safe,
)

__all__ = [
    "DISTANCE_EPS",
    "attractive_force",
    "classic_repulsive_force",
    "distance_factor",
    "distance_scale",
    "predicted_hand_position",
    "predicted_hand_velocity",
    "psdapf_speed",
    "psdapf_step_size",
    "psdapf_velocity",
    "repulsive_force",
    "repulsive_force_literal",
    "repulsive_force_terms",
    "sdapf_step_size",
    "speed_factor",
    "turning_angle",
    "velocity_repulsive_force",
    "velocity_repulsive_force_safe",
]
