"""The closed loop: determinism, complete logs, the CSV contract, compare and montecarlo."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from qp_psdapf import ConfigError
from qp_psdapf.analysis import (
    METRICS_COLUMNS,
    parse_methods,
    read_metrics_csv,
    run_comparison,
    run_montecarlo,
)
from qp_psdapf.cli import main
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim import EpisodeLog
from qp_psdapf.sim.methods import METHOD_NAMES, make_method
from qp_psdapf.sim.runner import SimConfig, run_episode
from qp_psdapf.sim.scenarios import SCENARIO_NAMES, ScenarioOptions, build_scenario, scenario_model

SHORT = ScenarioOptions(duration=1.5)


def _run(method: str, seed: int = 0, scenario: str = "head_turn", options=SHORT, sim=None):
    model = scenario_model()
    spec = build_scenario(scenario, seed, options)
    return run_episode(model, spec, make_method(model, method), sim)


def test_runs_are_deterministic_per_seed():
    first, again, other = _run("qp_psdapf", 3), _run("qp_psdapf", 3), _run("qp_psdapf", 4)
    for name in EpisodeLog.array_fields():
        if name == "tick_us":
            continue
        assert np.array_equal(getattr(first, name), getattr(again, name), equal_nan=True), name
    assert not np.array_equal(first.hand_measured, other.hand_measured)  # perception noise


def test_logs_are_complete():
    log = _run("qp_psdapf")
    n = len(log)
    assert n == round(1.5 / 0.01)
    log.validate()
    for name in (
        "t",
        "q",
        "ee",
        "goal",
        "hand",
        "hand_measured",
        "head",
        "separation",
        "protective",
        "speed",
        "velocity_scale",
        "step_size",
        "tick_us",
    ):
        assert np.all(np.isfinite(getattr(log, name))), name
    assert np.all(np.diff(log.t) > 0)
    assert log.meta["method"] == "qp_psdapf" and log.meta["scenario"] == "head_turn"
    assert log.meta["warnings"] == {}  # MuJoCo stepped without warnings
    assert np.all(log.expression >= 0)  # the QP reads faces
    assert np.all(_run("mink_ca").expression == -1)  # stock mink does not


def test_every_method_runs_every_scenario_briefly():
    model = scenario_model()
    for scenario in SCENARIO_NAMES:
        try:
            spec = build_scenario(scenario, 1, ScenarioOptions(duration=0.3))
        except ConfigError as error:  # replay without the shared data
            assert scenario == "replay" and "needs" in str(error)
            continue
        for method in METHOD_NAMES:
            log = run_episode(model, spec, make_method(model, method))
            assert np.all(np.isfinite(log.q)), (scenario, method)


def test_mink_margin_baseline_uses_the_qp_floor():
    model = scenario_model()
    separation = ControllerConfig().separation
    plain, margin = make_method(model, "mink_ca"), make_method(model, "mink_ca_margin")
    assert (plain.name, margin.name) == ("mink_ca", "mink_ca_margin")
    # The last limit is the one between the robot and the person.
    assert plain.ik.limits[-1].minimum_distance_from_collisions == separation.d_min
    assert margin.ik.limits[-1].minimum_distance_from_collisions == separation.floor
    assert separation.floor > separation.d_min


def test_kinematic_mode_follows_the_targets():
    log = _run("qp_psdapf", sim=SimConfig(physics=False))
    assert np.all(np.isfinite(log.q))
    assert float(np.linalg.norm(log.ee[-1] - log.ee[0])) > 0.05  # it moved


def test_qp_keeps_the_floor_where_stock_mink_does_not():
    """head_turn at 1.0 m/s: the must-show of the experiments, as a regression test."""
    fast = ScenarioOptions(hand_speed=1.0)
    ours, stock = _run("qp_psdapf", options=fast), _run("mink_ca", options=fast)
    d_min = ours.meta["d_min"]
    assert ours.separation.min() >= d_min
    assert stock.separation.min() < d_min


def test_comparison_writes_the_contract(tmp_path):
    result = run_comparison(
        "head_turn", tmp_path, methods=["qp_psdapf", "apf"], options=SHORT, figures=True
    )
    rows = read_metrics_csv(tmp_path / "metrics.csv")
    header = (tmp_path / "metrics.csv").read_text().splitlines()[0].split(",")
    assert header == list(METRICS_COLUMNS)
    assert [r["method"] for r in rows] == ["qp_psdapf", "apf"]
    assert all(r["scenario"] == "head_turn" and r["seed"] == 0 for r in rows)
    for method in ("qp_psdapf", "apf"):
        log = EpisodeLog.load(tmp_path / "logs" / f"{method}.npz")
        assert len(log) == len(result.logs[method])
    names = {p.name for p in result.figures}
    assert {"trajectories_3d.png", "separation.png", "panels_qp_psdapf.png"} <= names
    assert not list(tmp_path.rglob("*.tmp"))


def test_compare_command_end_to_end(tmp_path, capsys):
    out = tmp_path / "cmp"
    status = main(
        [
            "compare",
            "--scenario",
            "pick_place",
            "--duration",
            "1.0",
            "--methods",
            "qp_psdapf,mink_ca",
            "--out",
            str(out),
            "--no-figures",
            "--hand-speed",
            "0.8",
        ]
    )
    assert status == 0
    text = capsys.readouterr().out
    assert "qp_psdapf" in text and "mink_ca" in text and str(out / "metrics.csv") in text
    assert len(read_metrics_csv(out / "metrics.csv")) == 2


def test_compare_rejects_bad_arguments(tmp_path, capsys):
    assert (
        main(["compare", "--scenario", "head_turn", "--methods", "magic", "--out", str(tmp_path)])
        == 2
    )
    assert "unknown method" in capsys.readouterr().err
    assert (
        main(["compare", "--scenario", "head_turn", "--hand-speed", "-1", "--out", str(tmp_path)])
        == 2
    )
    assert (
        main(
            [
                "compare",
                "--scenario",
                "head_turn",
                "--face-csv",
                str(tmp_path / "nope.csv"),
                "--out",
                str(tmp_path),
            ]
        )
        == 2
    )
    with pytest.raises(ConfigError):
        parse_methods("")


@pytest.mark.parametrize("jobs", [1, 2])
def test_montecarlo_rows_and_summary(tmp_path, jobs):
    rows, summary, csv = run_montecarlo(
        2,
        tmp_path,
        jobs=jobs,
        methods=["qp_psdapf", "mink_ca"],
        options=ScenarioOptions(duration=1.0),
    )
    assert len(rows) == 4 and {r["seed"] for r in rows} == {0, 1}
    assert len(read_metrics_csv(csv)) == 4
    assert {s["method"] for s in summary} == {"qp_psdapf", "mink_ca"}
    assert (tmp_path / "summary.json").is_file()
    assert all(math.isfinite(r["min_separation_m"]) for r in rows)


def test_montecarlo_command_end_to_end(tmp_path, capsys):
    out = tmp_path / "mc"
    args = ["montecarlo", "--episodes", "2", "--jobs", "1", "--duration", "1.0"]
    assert main([*args, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "qp_psdapf" in text and "mink_ca" in text and "success_rate" in text
    assert len(read_metrics_csv(out / "metrics.csv")) == 4
    assert (out / "summary.json").is_file()
    assert (out / "montecarlo.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["montecarlo", "--episodes", "0", "--out", str(out)]) == 2
    assert "--episodes must be >= 1" in capsys.readouterr().err


def test_compare_runs_a_strike_with_faults_and_scores_it(tmp_path, capsys):
    out = tmp_path / "strike"
    status = main(
        [
            "compare",
            "--scenario",
            "strike",
            "--direction",
            "left",
            "--hand-speed",
            "1.5",
            "--methods",
            "qp_psdapf,mink_ca",
            "--dropout",
            "0.3",
            "--latency",
            "0.05",
            "--outliers",
            "0.05",
            "--out",
            str(out),
            "--no-figures",
        ]
    )
    assert status == 0
    rows = {r["method"]: r for r in read_metrics_csv(out / "metrics.csv")}
    stock = rows["mink_ca"]
    assert stock["min_separation_m"] < 0.05  # stock mink is hit
    assert stock["avoidable"] in ("true", "false")  # and judged by the oracle
    assert math.isfinite(stock["contact_closing_speed"])
    run = json.loads((out / "run.json").read_text())
    assert run["perception"]["dropout"] == 0.3 and run["perception"]["outliers"] == 0.05
    assert run["options"]["direction"] == "left"
    assert "mink_ca" in run["oracle"] and run["oracle"]["mink_ca"]["reason"]
    log = EpisodeLog.load(out / "logs" / "qp_psdapf.npz")
    assert log.meta["perception"]["latency"] == 0.05 and log.meta["outliers_delivered"] >= 0


def test_strike_and_fault_arguments_are_checked(tmp_path, capsys):
    base = ["compare", "--scenario", "strike", "--out", str(tmp_path), "--no-figures"]
    assert main([*base, "--outliers", "2"]) == 2
    assert "--outliers" in capsys.readouterr().err
    assert main([*base, "--dropout", "-1"]) == 2
    assert main([*base, "--hand-speed", "100"]) == 2
    assert main([*base, "--direction", "sideways"]) == 2


def test_montecarlo_draws_random_strikes(tmp_path):
    rows, summary, _ = run_montecarlo(
        3, tmp_path, jobs=1, methods=["mink_ca"], scenario="strike", first_seed=5
    )
    assert {r["scenario"] for r in rows} == {"strike"}
    assert len(rows) == 3 and summary[0]["episodes"] == 3
    for r in rows:
        assert r["avoidable"] in ("", "true", "false")
        assert (r["avoidable"] == "") == (r["below_dmin_s"] == 0.0)


def test_the_face_reading_baselines_read_a_malformed_face_state_as_lost():
    """psdapf (the paper's planner) is handed a ready face state with a NaN E_x: it is
    read as a lost face, as by the QP controller, and a good one after it as it is."""
    from qp_psdapf.human import FaceState
    from qp_psdapf.qp import Observation, TrackedPoint
    from qp_psdapf.robot import READY_QPOS

    model = scenario_model()
    method = make_method(model, "psdapf")
    q = np.array(READY_QPOS)
    method.reset(q)
    hand = np.array([1.0, 0.3, 0.9])
    for t, face, valid in (
        (0.0, FaceState(t=0.0, e_x=float("nan")), False),
        (0.01, FaceState(t=0.01), True),
    ):
        out = method.step(
            Observation(
                t=t, q=q, goal=np.array([0.6, 0.0, 0.9]), hand=TrackedPoint(t, hand), face=face
            )
        )
        assert out.face is not None and out.face.valid is valid
        assert math.isfinite(out.speed)
        assert valid or "malformed" in (out.face.lost_reason or "")
