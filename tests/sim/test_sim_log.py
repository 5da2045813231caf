"""EpisodeLog: the second hand's series, and logs written before they existed."""

from __future__ import annotations

import numpy as np

from qp_psdapf.sim.log import EpisodeLog
from qp_psdapf.sim.methods import QpMethod
from qp_psdapf.sim.runner import run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model


def test_a_two_handed_log_keeps_its_second_hand_and_an_old_one_reads_as_one_handed(tmp_path):
    model = scenario_model()
    options = ScenarioOptions(direction="left", hand_speed=1.0, second_hand="right", duration=1.5)
    log = run_episode(model, build_scenario("strike", 0, options), QpMethod(model, "qp_psdapf"))
    assert log.meta["hands"] == 2
    moved = np.linalg.norm(log.second_hand[-1] - log.second_hand[0])
    assert moved > 0.1  # the true second hand, recorded as it struck
    assert np.nanmax(np.linalg.norm(log.second_hand_measured - log.second_hand, axis=1)) < 0.2
    path = log.save(tmp_path / "two.npz")
    again = EpisodeLog.load(path)
    assert np.array_equal(again.second_hand, log.second_hand)
    assert np.array_equal(again.second_hand_measured, log.second_hand_measured)
    # A log written before the second hand was recorded: its series are NaN.
    with np.load(path) as archive:
        arrays = {k: archive[k] for k in archive.files if not k.startswith("second_hand")}
    np.savez_compressed(tmp_path / "old.npz", **arrays)
    old = EpisodeLog.load(tmp_path / "old.npz")
    assert old.second_hand.shape == (len(old), 3) and np.isnan(old.second_hand).all()
    one = run_episode(
        model,
        build_scenario("strike", 0, ScenarioOptions(direction="left", duration=0.3)),
        QpMethod(model, "qp_psdapf"),
    )
    assert np.isnan(one.second_hand).all() and np.isnan(one.second_hand_measured).all()
