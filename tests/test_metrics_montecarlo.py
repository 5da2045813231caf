"""run_montecarlo (qp_psdapf.analysis): run.json, interruption, episodes across processes."""

from __future__ import annotations

import pytest

from qp_psdapf import analysis as mt


def test_run_json_records_what_produced_the_run(tmp_path) -> None:
    import json

    from qp_psdapf import __version__
    from qp_psdapf.qp import ControllerConfig

    config = ControllerConfig(psych="paper")
    mt.run_montecarlo(1, tmp_path, jobs=1, methods=["mink_ca"], oracle=False, config=config)
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["qp_psdapf"] == __version__
    assert record["packages"]["mujoco"] and record["packages"]["mink"]
    assert record["config"]["psych"] == "paper"
    assert record["config"]["separation"]["d_min"] == config.separation.d_min
    commit = record["commit"]
    assert commit is None or len(commit.split("+")[0]) == 40


def test_an_interrupted_montecarlo_keeps_the_episodes_it_finished(tmp_path) -> None:
    calls: list[int] = []

    def interrupt_after_two(done: int, total: int) -> None:
        calls.append(done)
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        mt.run_montecarlo(
            5, tmp_path, jobs=1, methods=["mink_ca"], oracle=False, progress=interrupt_after_two
        )
    kept = mt.read_metrics_csv(tmp_path / "metrics.csv")
    assert [r["seed"] for r in kept] == [0, 1] and calls == [1, 2]


def test_montecarlo_across_processes_reports_every_episode(tmp_path) -> None:
    seen: list[int] = []
    rows, _, _ = mt.run_montecarlo(
        4, tmp_path, jobs=2, methods=["mink_ca"], oracle=False,
        progress=lambda done, total: seen.append(done),
    )  # fmt: skip
    assert seen == [1, 2, 3, 4]
    assert [r["seed"] for r in rows] == [0, 1, 2, 3]
