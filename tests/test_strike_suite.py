"""experiments/strike_suite.py: the faults' simulator settings and the camera's noise."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from qp_psdapf.sim.config import SimConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import strike_suite


def test_the_camera_noise_replaces_the_default_but_not_the_noise_fault():
    default = SimConfig().position_noise
    assert strike_suite.sim_config("none").position_noise == default
    assert strike_suite.sim_config("none", 0.0).position_noise == 0.0
    latency = strike_suite.sim_config("latency", 0.001)
    assert (latency.position_noise, latency.latency) == (0.001, 0.1)
    # The noise fault is its own camera noise, whatever the base one.
    noisy = strike_suite.FAULTS["noise"]["position_noise"]
    assert strike_suite.sim_config("noise", 0.0).position_noise == noisy


@pytest.mark.parametrize("bad", [-0.001, float("nan"), float("inf")])
def test_a_camera_noise_that_is_no_noise_is_refused(bad):
    with pytest.raises(ValueError, match="camera noise"):
        strike_suite.sim_config("none", bad)
    with pytest.raises(SystemExit):
        strike_suite.main(["--camera-noise", str(bad), "--seeds", "0"])


def test_a_strike_with_a_perfect_camera_is_another_episode():
    case = ("above", "gripper", 2.0, 0, "none", None)
    noisy = strike_suite.run_case(case, ("qp_psdapf",))[0]
    perfect = strike_suite.run_case(case, ("qp_psdapf",), camera_noise=0.0)[0]
    assert noisy["fault"] == perfect["fault"] == "none"
    # The same strike seen without noise: the tracker, so the arm, moved otherwise.
    assert noisy["min_separation_m"] != perfect["min_separation_m"]


def test_a_fault_of_ones_own_is_applied_on_top_of_the_camera_noise():
    faults = strike_suite.FAULTS | {"worse": {"latency": 0.1, "position_noise": 0.02}}
    sim = strike_suite.sim_config("worse", 0.0, faults)
    assert (sim.latency, sim.position_noise) == (0.1, 0.02)
    assert "worse" not in strike_suite.FAULTS  # the suite's own faults are not changed
    with pytest.raises(ValueError, match="unknown fault 'worse'"):
        strike_suite.sim_config("worse")


@pytest.mark.parametrize(
    "spec",
    [
        "worse={latency: 0.1}",  # not JSON
        "worse=[0.1]",  # not an object
        '={"latency": 0.1}',  # no name
        'worse={"lateness": 0.1}',  # no such field
        'worse={"latency": -0.1}',  # a bad value
        'worse={"latency": "fast"}',
    ],
)
def test_a_fault_spec_that_is_no_fault_is_refused_before_anything_runs(spec, tmp_path, capsys):
    with pytest.raises(SystemExit):
        strike_suite.main(["--fault-spec", spec, "--seeds", "1", "--out", str(tmp_path)])
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "metrics.csv").exists()


def test_an_unknown_fault_is_refused_before_anything_runs(tmp_path, capsys):
    with pytest.raises(SystemExit):
        strike_suite.main(["--faults", "none,lateness", "--seeds", "1", "--out", str(tmp_path)])
    assert "unknown fault 'lateness'" in capsys.readouterr().err


def test_a_tilt_outside_0_to_90_degrees_is_refused_before_anything_runs(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        strike_suite.main(["--tilt", "120", "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "--tilt" in capsys.readouterr().err
    assert not (tmp_path / "metrics.csv").exists()
