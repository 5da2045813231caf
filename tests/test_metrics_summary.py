"""Per-method summaries and fixed-width tables of metrics rows (qp_psdapf.analysis)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from _metrics_helpers import episode_log

from qp_psdapf import analysis as mt
from qp_psdapf.human import Expression

# --- summary and table -------------------------------------------------------------------


def hand_rows() -> list[dict[str, Any]]:
    base = mt.episode_metrics(episode_log())
    spec = [
        # method, success, time, below_dmin, sharp, falls, min_sep
        ("sdapf", True, 10.0, 0.0, 3, 2, 0.06),
        ("qp_psdapf", True, 8.0, 0.0, 0, 0, 0.07),
        ("sdapf", False, math.nan, 0.2, 5, 1, 0.03),
        ("qp_psdapf", True, 9.0, 0.0, 1, 0, 0.08),
        ("sdapf", True, 12.0, 0.01, 4, 3, 0.05),
        ("qp_psdapf", True, 13.0, 0.0, 0, 1, 0.065),
    ]
    return [
        dict(
            base,
            method=m,
            success=s,
            time_to_goal_s=t,
            below_dmin_s=b,
            sharp_turns=st,
            fall_backs=f,
            min_separation_m=d,
        )
        for m, s, t, b, st, f, d in spec
    ]


def test_summarise_hand_made_rows() -> None:
    summary = mt.summarise(hand_rows())
    assert [s["method"] for s in summary] == ["sdapf", "qp_psdapf"]  # first appearance
    for s in summary:
        assert tuple(s) == mt.SUMMARY_COLUMNS
    sd, qp = summary
    assert sd["episodes"] == 3
    assert sd["success_rate"] == pytest.approx(2 / 3)
    assert sd["episodes_below_dmin"] == 2
    assert sd["median_time_to_goal_s"] == pytest.approx(11.0)  # successful episodes only
    assert sd["median_sharp_turns"] == 4
    assert sd["median_fall_backs"] == 2
    assert sd["mean_sharp_turns"] == pytest.approx(4.0)
    assert sd["mean_fall_backs"] == pytest.approx(2.0)
    assert sd["min_separation_m"] == pytest.approx(0.03)
    assert qp["success_rate"] == 1.0
    assert qp["episodes_below_dmin"] == 0
    assert qp["median_time_to_goal_s"] == pytest.approx(9.0)
    assert qp["mean_sharp_turns"] == pytest.approx(1 / 3)
    assert qp["min_separation_m"] == pytest.approx(0.065)
    # a method that never succeeded has no median time (NaN), without a warning
    failed = mt.summarise([dict(hand_rows()[2])])
    assert math.isnan(failed[0]["median_time_to_goal_s"])
    assert mt.summarise([]) == []


def test_format_table_is_fixed_width() -> None:
    summary = mt.summarise(hand_rows())
    table = mt.format_table(summary, ["method", "episodes", "success_rate", "min_separation_m"])
    lines = table.splitlines()
    assert len(lines) == 4
    assert lines[0].split() == ["method", "episodes", "success_rate", "min_separation_m"]
    assert set(lines[1]) <= {"-", " "}
    assert len({len(line) for line in lines}) == 1  # numbers right-aligned to one edge
    assert lines[2].startswith("sdapf ")
    assert "0.6667" in lines[2]
    assert lines[3].rstrip().endswith("0.065")
    row_table = mt.format_table(hand_rows()[:1])
    assert "yes" in row_table  # booleans
    assert "nan" in mt.format_table([{"x": math.nan}])
    assert mt.format_table([], ["a", "b"]).splitlines()[0].split() == ["a", "b"]


def test_near_abnormal_counts_only_the_abnormal_ticks_within_half_a_metre() -> None:
    t = np.arange(0.0, 1.0, 0.1)  # 10 ticks, 9 intervals
    ee = np.c_[0.1 * np.arange(10), np.zeros(10), np.zeros(10)]  # 1 m/s along x
    person = np.zeros((10, 3))
    elbow, head = person + np.array([0.0, 0.0, -0.3]), person + np.array([5.0, 5.0, 5.0])
    distance = mt.distance_to_person(ee, person, elbow, head)
    np.testing.assert_allclose(distance, ee[:, 0])  # the hand is the nearest part
    expression = np.full(10, int(Expression.NEUTRAL))
    attentive = np.ones(10, dtype=bool)
    assert mt.near_abnormal(t, ee, distance, expression, attentive)[0] == 0.0
    expression[:] = int(Expression.SURPRISE)
    seconds, speed = mt.near_abnormal(t, ee, distance, expression, attentive)
    assert seconds == pytest.approx(0.6)  # ticks at 0.0 ... 0.5 m
    assert speed == pytest.approx(1.0)
    attentive[:] = False
    expression[:] = int(Expression.NEUTRAL)  # looking away is abnormal too
    assert mt.near_abnormal(t, ee, distance, expression, attentive)[0] == pytest.approx(0.6)
    far = mt.near_abnormal(t, ee, distance + 1.0, expression, attentive)
    assert far[0] == 0.0 and np.isnan(far[1])


def test_the_summary_weights_the_near_abnormal_speed_by_its_time() -> None:
    base = mt.episode_metrics(episode_log())
    rows = [
        {**base, "near_abnormal_s": 1.0, "near_abnormal_mean_speed": 0.1},
        {**base, "near_abnormal_s": 3.0, "near_abnormal_mean_speed": 0.3},
        {**base, "near_abnormal_s": 0.0, "near_abnormal_mean_speed": float("nan")},
    ]
    summary = mt.summarise(rows)[0]
    assert summary["mean_near_abnormal_s"] == pytest.approx(4.0 / 3.0)
    assert summary["near_abnormal_mean_speed"] == pytest.approx((0.1 + 0.9) / 4.0)


def test_a_table_fits_the_terminal_and_says_what_it_left_out() -> None:
    rows = [mt.episode_metrics(episode_log())]
    full = mt.format_table(rows)
    assert max(len(line) for line in full.splitlines()) > 80
    narrow = mt.format_table(rows, width=80)
    lines = narrow.splitlines()
    assert all(len(line) <= 80 for line in lines[:-1])
    assert lines[-1].startswith("(") and "more column" in lines[-1]
    assert lines[0].split()[0] == "scenario"
