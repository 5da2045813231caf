"""The metrics row of one episode (qp_psdapf.analysis.episode_metrics) from a hand-made log."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _metrics_helpers import episode_log

from qp_psdapf import analysis as mt

# --- one episode -------------------------------------------------------------------------


def test_episode_metrics_row() -> None:
    row = mt.episode_metrics(episode_log())
    assert tuple(row) == mt.METRICS_COLUMNS
    assert mt.METRICS_COLUMNS[:4] == ("scenario", "seed", "method", "success")
    assert len(mt.METRICS_COLUMNS) == 22
    assert mt.METRICS_COLUMNS[-2:] == ("near_abnormal_s", "near_abnormal_mean_speed")
    assert (row["scenario"], row["seed"], row["method"]) == ("facial", 7, "qp_psdapf")
    assert row["success"] is True
    # the goal is the last point; within 1 cm from the tick ~1 cm before it
    assert row["time_to_goal_s"] == pytest.approx(1.92, abs=0.011)
    assert row["min_separation_m"] == pytest.approx(0.04)
    assert row["below_dmin_s"] == pytest.approx(0.10)
    assert row["below_protective_s"] == pytest.approx(0.15)
    assert row["path_length_m"] == pytest.approx(0.3)
    assert row["sharp_turns"] == 0
    assert row["fall_backs"] == 0
    assert row["rms_jerk"] == pytest.approx(0.0, abs=1e-6)
    speed = 0.3 / 199 / 0.01
    assert row["mean_speed_normal"] == pytest.approx(speed)
    assert row["mean_speed_abnormal"] == pytest.approx(speed)
    assert row["min_step"] == pytest.approx(0.02)
    assert row["tick_median_us"] == pytest.approx(50.0)
    assert row["tick_p99_us"] == pytest.approx(50.0)
    assert row["qp_fallbacks"] == 2
    assert row["avoidable"] == "unknown"  # below d_min, oracle not run
    assert row["contact_closing_speed"] == 0.0
    for name, kind in mt.METRICS_TYPES.items():
        assert isinstance(row[name], kind), name


def test_contact_closing_speed_is_taken_at_the_smallest_separation_below_dmin() -> None:
    separation = np.array([0.3, 0.06, 0.04, 0.02, 0.03, 0.2])
    closing = np.array([0.5, 0.4, 0.1, -0.3, 0.2, 0.0])
    assert mt.contact_closing_speed(separation, closing, 0.05) == pytest.approx(-0.3)
    # the floor held: no value
    assert math.isnan(mt.contact_closing_speed(separation + 0.1, closing, 0.05))
    assert math.isnan(mt.contact_closing_speed(np.full(3, np.nan), np.zeros(3), 0.05))
    with pytest.raises(ValueError):
        mt.contact_closing_speed(separation, closing[:3], 0.05)


def test_avoidable_column_follows_the_verdict_and_the_floor() -> None:
    below = episode_log()  # goes to 0.04 m
    assert mt.episode_metrics(below, True)["avoidable"] == "true"
    assert mt.episode_metrics(below, False)["avoidable"] == "false"
    assert mt.episode_metrics(below)["avoidable"] == "unknown"
    held = episode_log()
    held.separation = np.full(len(below.t), 0.3)
    row = mt.episode_metrics(held, True)
    assert row["avoidable"] == ""
    assert math.isnan(row["contact_closing_speed"])


def test_empty_cells_when_the_floor_held_round_trip(tmp_path: Path) -> None:
    log = episode_log()
    log.separation = np.full(len(log.t), 0.3)
    held = mt.episode_metrics(log)
    path = mt.write_metrics_csv([held], tmp_path / "m.csv")
    header, line = path.read_text().splitlines()
    cells = dict(zip(header.split(","), line.split(","), strict=True))
    assert cells["avoidable"] == "" and cells["contact_closing_speed"] == ""
    back = mt.read_metrics_csv(path)[0]
    assert back["avoidable"] == "" and math.isnan(back["contact_closing_speed"])
    with pytest.raises(ValueError, match="avoidable"):
        mt.write_metrics_csv([dict(held, avoidable="maybe")], tmp_path / "bad.csv")


def test_episode_metrics_needs_the_meta_it_uses() -> None:
    log = episode_log()
    del log.meta["goal_tolerance"]
    with pytest.raises(ValueError, match="goal_tolerance"):
        mt.episode_metrics(log)
