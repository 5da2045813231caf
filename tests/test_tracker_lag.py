"""experiments/tracker_lag.py: a strike's measurements replayed through trackers."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from qp_psdapf.human.tracking import TrackerConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import tracker_lag


@pytest.fixture(scope="module")
def noisy_strike():
    """The hand from above at 2 m/s, seen through 1 cm of noise (seed 0)."""
    return tracker_lag.strike_log("above", "gripper", 2.0, 0, "noise")


def test_a_faster_model_follows_the_strike_sooner_and_a_still_hand_less_still(noisy_strike):
    log = noisy_strike
    speed = np.linalg.norm(tracker_lag.true_velocity(log), axis=1)
    assert 1.9 < speed.max() < 2.1  # the strike's peak speed, from the true hand
    slow, fast = (
        tracker_lag.lag_summary(log, *tracker_lag.replay(log, TrackerConfig(acceleration_noise=s)))
        for s in (3.0, 10.0)
    )
    assert slow["start_s"] == fast["start_s"] > tracker_lag.REST_FROM
    assert fast["strike_speed_lag"] < slow["strike_speed_lag"]
    assert fast["rest_speed_mean"] > slow["rest_speed_mean"] > 0.0
    assert fast["rest_speed_p95"] > slow["rest_speed_p95"]


def test_the_replay_is_the_track_the_controller_had(monkeypatch):
    """Replayed with the default configuration, the tracked velocity at every tick is the
    one the controller's own tracker gave its forces (a spy on the real step)."""
    from qp_psdapf.qp import PsdapfController

    seen: list[np.ndarray] = []
    real_step = PsdapfController.step

    def recording_step(self, observation):
        command = real_step(self, observation)
        seen.append(self.person.hand_velocity.copy())
        return command

    monkeypatch.setattr(PsdapfController, "step", recording_step)
    log = tracker_lag.strike_log("left", "path", 1.5, 1, "outliers")
    _, velocity = tracker_lag.replay(log, TrackerConfig())
    assert len(seen) >= len(log.t)  # the method's warm-up ticks come first
    np.testing.assert_allclose(velocity, np.array(seen[-len(log.t) :]), rtol=0.0, atol=1e-12)
    assert np.abs(velocity).max() > 1.0  # the strike was followed, not a still hand


def test_the_script_writes_its_summary_and_figure_and_refuses_bad_values(tmp_path, capsys):
    out = tmp_path / "lag"
    assert tracker_lag.main(["--accelerations", "5,10", "--out", str(out)]) == 0
    record = json.loads((out / "summary.json").read_text())
    assert [r["acceleration_noise"] for r in record["replays"]] == [5.0, 10.0]
    assert (out / "tracker_lag.png").stat().st_size > 10_000
    assert "strike_speed_lag" in capsys.readouterr().out
    for bad in (["--accelerations", "-1"], ["--accelerations", ","], ["--speed", "0"]):
        with pytest.raises(SystemExit):
            tracker_lag.main([*bad, "--out", str(out)])
