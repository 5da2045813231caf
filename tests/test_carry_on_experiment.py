"""experiments/carry_on.py: one strike with and without the arm's carry-on."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import carry_on


def test_the_slow_strike_that_found_it_goes_below_d_min_only_without_the_carry_on(tmp_path):
    assert carry_on.main(["--faults", "none", "--out", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "summary.json").read_text())
    runs = {run["carry_on"]: run for run in record["runs"]}
    assert record["case"] == {"direction": "person", "aim": "path", "speed": 0.1, "seed": 0}
    assert runs[True]["min_separation_m"] >= 0.05 > runs[False]["min_separation_m"]
    # Without it the arm closes on the forearm faster, carried on past its command.
    assert runs[False]["max_closing_near_m_s"] > runs[True]["max_closing_near_m_s"]
    assert (tmp_path / "carry_on_none.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv", [["--faults", "magic"], ["--faults", ""], ["--speed", "0"]])
def test_bad_arguments_are_refused_before_anything_runs(argv, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        carry_on.main([*argv, "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert not (tmp_path / "summary.json").exists()
