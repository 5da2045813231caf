"""The console script: --help lists the contract's subcommands."""

from __future__ import annotations

import subprocess
import sys

from qp_psdapf.cli import SUBCOMMANDS, main


def test_help_lists_every_subcommand(capsys):
    try:
        main(["--help"])
    except SystemExit as exit_:
        assert exit_.code == 0
    out = capsys.readouterr().out
    for name in ("compare", "bench", "face", "montecarlo"):
        assert name in out
    assert set(SUBCOMMANDS) == {"compare", "bench", "face", "montecarlo"}


def test_console_script_runs():
    result = subprocess.run(
        [sys.executable, "-m", "qp_psdapf", "--help"], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0
    assert "montecarlo" in result.stdout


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
    assert all(v > 0.0 for v in result["scaling"].values())
    controller_factor, null_factor = realtime_factors(duration=0.5)
    assert controller_factor > 0.0 and null_factor > 0.0
