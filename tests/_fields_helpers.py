"""Constants and hypothesis strategies shared by the tests of the paper's equations."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

HALF_PI = math.pi / 2.0


# --- strategies --------------------------------------------------------------------------

coord = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(coord, coord, coord).map(np.array)
speed_coord = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
vel3 = st.tuples(speed_coord, speed_coord, speed_coord).map(np.array)
distance = st.floats(0.0, 1.0, allow_nan=False)
FEW = settings(max_examples=60, deadline=None)
ZERO3 = np.zeros(3)


# --- a robot and a hand for the velocity repulsive force ---------------------------------

# Robot at the origin, hand 0.2 m ahead on +x: p = 0.2, f_d = 0.25 (p_min 0.1, p_max 0.3).
X_R = np.zeros(3)
X_O = np.array([0.2, 0.0, 0.0])
REV = {"k_ro": 2.0, "p_min": 0.1, "p_max": 0.3, "gamma": 1.0}
