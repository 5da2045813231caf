"""Which pairs become rows (qp/limits/fused_rows.py: choose_rows, choose_rows_per_part)."""

from __future__ import annotations

import numpy as np

from qp_psdapf.human.bodies import MEASURED, PATH
from qp_psdapf.qp.limits.fused_rows import (
    TRACKED_UNCERTAINTY,
    choose_rows,
    choose_rows_per_part,
)

# Four pairs of a path deep in the arm, one of a tracked hand, one of a lost hand.
KEY = np.array([-0.5, -0.4, -0.3, -0.2, 0.1, 0.2])
PART = np.array([0, 0, 0, 0, 1, 2], dtype=np.intp)
KIND = np.array([PATH, MEASURED, MEASURED], dtype=np.intp)
UNCERTAINTY = np.array([0.0, 0.01, 4.0 * TRACKED_UNCERTAINTY])


def _chosen(function, budget, *args):
    chosen = np.full(budget, -1, dtype=np.intp)
    k = function(*args, chosen)
    return chosen[:k].tolist()


def test_by_key_alone_a_long_path_takes_every_row():
    assert _chosen(choose_rows, 3, KEY, len(KEY)) == [0, 1, 2]


def test_every_tracked_part_first_gets_its_nearest_pair():
    chosen = _chosen(choose_rows_per_part, 3, KEY, PART, KIND, UNCERTAINTY, len(KEY))
    # The tracked hand's pair first, then the rest by key; the lost hand (its set wide,
    # its pairs' keys as low as they come) and the path are not owed a row.
    assert chosen == [4, 0, 1]


def test_with_rows_enough_every_pair_is_chosen_by_key_after_the_tracked_ones():
    chosen = _chosen(choose_rows_per_part, 10, KEY, PART, KIND, UNCERTAINTY, len(KEY))
    assert chosen == [4, 0, 1, 2, 3, 5]


def test_without_tracked_parts_the_choice_is_by_key_alone():
    kind = np.full(3, PATH, dtype=np.intp)
    for budget in (1, 3, 6):
        per_part = _chosen(choose_rows_per_part, budget, KEY, PART, kind, UNCERTAINTY, len(KEY))
        assert per_part == _chosen(choose_rows, budget, KEY, len(KEY))
