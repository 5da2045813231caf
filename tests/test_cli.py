"""The console script: --help lists the contract's subcommands."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from qp_psdapf.cli import SUBCOMMANDS, main


def test_help_lists_every_subcommand(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in ("compare", "bench", "face", "montecarlo", "config", "view"):
        assert name in out
    assert set(SUBCOMMANDS) == {"compare", "bench", "face", "montecarlo", "config", "view"}


def test_console_script_runs():
    result = subprocess.run(
        [sys.executable, "-m", "qp_psdapf", "--help"], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0
    assert "montecarlo" in result.stdout


def test_help_lists_the_subcommands_without_loading_the_simulator():
    """``qp-psdapf --help`` and ``--version`` import no MuJoCo; a subcommand loads its own."""
    code = (
        "import sys\n"
        "from qp_psdapf.cli import main\n"
        "for argv in (['--help'], ['--version'], ['nonsense']):\n"
        "    try:\n"
        "        main(argv)\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print('mujoco' in sys.modules)\n"
        "main(['compare', '--help'])\n"
        "print('mujoco' in sys.modules)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], check=False, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "False" in lines and lines[-1] == "True"
    assert lines.index("False") < len(lines) - 1
    assert "--scenario" in result.stdout  # compare's own arguments were registered


def test_every_subcommand_says_the_same_in_the_list_and_its_own_help():
    from qp_psdapf.cli import build_parser
    from qp_psdapf.cli.summaries import SUMMARIES

    full = build_parser()
    light = build_parser(only="")
    for parser in (full, light):
        actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        (subcommands,) = actions
        assert set(subcommands.choices) == set(SUBCOMMANDS)
        for name, sub in subcommands.choices.items():
            assert sub.description.startswith(SUMMARIES[name])


def test_bench_reports_the_contract_keys_from_a_real_run():
    from qp_psdapf.benchmark import realtime_factors, run_benchmark

    result = run_benchmark(ticks=20, realtime=False).to_dict()
    for key in (
        "qp_psdapf_median_us",
        "qp_psdapf_p99_us",
        "qp_psdapf_daqp_median_us",
        "speedup_vs_mink_osqp",
        "speedup_vs_mink_daqp",
        "first_tick_us",
    ):
        assert result[key] > 0.0, key
    assert set(result["scaling"]) == {"1_hand", "2_hands", "2_people"}
    assert 0 < result["kept_active_sets"] <= result["ticks"]
    assert all(v > 0.0 for v in result["scaling"].values())
    controller_factor, null_factor = realtime_factors(duration=0.5)
    assert controller_factor > 0.0 and null_factor > 0.0


def test_timed_episode_times_the_whole_episode_after_its_warm_up():
    from qp_psdapf.benchmark import timed_episode
    from qp_psdapf.sim.methods import make_method
    from qp_psdapf.sim.scenarios import scenario_model

    model = scenario_model()
    wall, log = timed_episode(model, make_method(model, "qp_psdapf"), "head_turn", 0.5)
    assert wall > 0.0
    assert abs(float(log.t[-1]) - 0.5) < 0.02  # the timed episode, not the 0.3 s warm-up
    assert len(log) >= 49


def test_bench_order_gives_every_controller_every_predecessor():
    """A rotating order fixes each controller's predecessor (its caches); a fresh one does not."""
    import collections
    import itertools

    import numpy as np

    from qp_psdapf.benchmark.run import _Loop

    names = {"ours": None, "ours_daqp": None, "2_hands": None, "2_people": None}
    loop = _Loop(names, {"osqp": None, "daqp": None}, np.zeros(8), np.zeros(3))  # type: ignore[arg-type]
    sequence = [name for _ in range(600) for name in loop.order()]
    assert all(sorted(sequence[i : i + 6]) == sorted([*names, "osqp", "daqp"])
               for i in range(0, len(sequence), 6))  # fmt: skip
    before = collections.defaultdict(collections.Counter)
    for previous, name in itertools.pairwise(sequence):
        before[name][previous] += 1
    for name, counts in before.items():
        others = [n for n in (*names, "osqp", "daqp") if n != name]
        assert set(others) <= set(counts), (name, counts)
        # Each of the others about equally often (about 100 times each in 600 ticks).
        assert min(counts[n] for n in others) > 0.5 * max(counts[n] for n in others), counts
    # The same seed each run: the benchmark's order is reproducible.
    again = _Loop(names, {"osqp": None, "daqp": None}, np.zeros(8), np.zeros(3))  # type: ignore[arg-type]
    assert [n for _ in range(600) for n in again.order()] == sequence


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare", "--scenario", "facial", "--seed", "-1"], "--seed: must be >= 0"),
        (["montecarlo", "--episodes", "2", "--seed", "-1"], "--seed: must be >= 0"),
        (["montecarlo", "--episodes", "2", "--jobs", "0"], "--jobs: must be >= 1"),
        (["montecarlo", "--episodes", "2", "--jobs", "-3"], "--jobs: must be >= 1"),
        (["compare", "--scenario", "facial", "--hand-speed", "100"], "a hand, not a projectile"),
        (["compare", "--scenario", "facial", "--duration", "inf"], "must be a finite number"),
    ],
)
def test_out_of_range_numbers_are_refused_by_the_parser(argv, message, capsys) -> None:
    from qp_psdapf.cli import main

    assert main(argv) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("command", ["compare", "montecarlo"])
def test_an_unusable_out_folder_is_a_clear_error(command, tmp_path, capsys) -> None:
    from qp_psdapf.cli import main

    a_file = tmp_path / "taken"
    a_file.write_text("x")
    base = ["compare", "--scenario", "facial"] if command == "compare" else [
        "montecarlo", "--episodes", "1"]  # fmt: skip
    for out, message in ((a_file, "is a file, not a folder"), ("/proc/x", "cannot write there")):
        assert main([*base, "--out", str(out)]) == 2
        assert message in capsys.readouterr().err


def test_hand_data_outside_replay_and_missing_replay_data_are_clear_errors(
    tmp_path, capsys, monkeypatch
) -> None:
    from qp_psdapf.cli import main

    out = ["--out", str(tmp_path / "out")]
    assert main(["compare", "--scenario", "facial", "--hand-data", "x.csv", *out]) == 2
    assert "--scenario replay only" in capsys.readouterr().err
    monkeypatch.setenv("QP_PSDAPF_DATA", str(tmp_path / "nothing"))
    assert main(["compare", "--scenario", "replay", "--methods", "mink_ca", *out]) == 2
    err = capsys.readouterr().err
    assert "--face-csv" in err and "--hand-data" in err and "QP_PSDAPF_DATA" in err


def test_a_rerun_replaces_the_previous_run_and_a_failed_run_leaves_no_folder(
    tmp_path, monkeypatch
) -> None:
    from qp_psdapf.cli import main

    out = tmp_path / "run"
    base = [
        "compare",
        "--scenario",
        "facial",
        "--duration",
        "0.3",
        "--no-figures",
        "--out",
        str(out),
    ]
    assert main([*base, "--methods", "sdapf,mink_ca"]) == 0
    assert {p.name for p in (out / "logs").iterdir()} == {"sdapf.npz", "mink_ca.npz"}
    assert main([*base, "--methods", "apf"]) == 0
    assert {p.name for p in (out / "logs").iterdir()} == {"apf.npz"}  # the old logs are gone
    (out / "notes.txt").write_text("mine")  # what is not a run's is left alone
    assert main([*base, "--methods", "apf"]) == 0
    assert (out / "notes.txt").read_text() == "mine"
    monkeypatch.setenv("QP_PSDAPF_DATA", str(tmp_path / "nothing"))
    failed = tmp_path / "failed"
    assert main(["compare", "--scenario", "replay", "--out", str(failed)]) == 2
    assert not failed.exists()
