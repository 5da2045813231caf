"""experiments/lost_others.py: a second hand its caller stops giving, remembered or not."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import lost_others


def test_the_directions_are_the_cubes_that_miss_the_robot():
    directions = lost_others.directions()
    assert len(directions) == 17 and (0, 0, 0) not in directions
    assert all(d[0] >= 0 for d in directions)


def test_a_lost_hand_remembered_is_kept_from_and_taken_as_gone_is_hit():
    rows = [lost_others.run_case(((0, 1, 0), 1.0, 0.1, remembered)) for remembered in (True, False)]
    remembered, gone = rows
    assert remembered["min_distance_m"] >= 0.05 and remembered["fallbacks"] == 0
    assert gone["min_distance_m"] < 0.05  # the arm went back to its goal, into the hand
    table = lost_others.summary_rows(rows, 0.05)
    assert [(r["hand"], r["below_dmin"]) for r in table] == [
        ("remembered", 0),
        ("taken as gone", 1),
    ]
