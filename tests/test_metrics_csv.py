"""metrics.csv I/O (qp_psdapf.analysis): exact round trip, atomic writes, malformed files."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import pytest
from _metrics_helpers import episode_log

from qp_psdapf import analysis as mt
from qp_psdapf.core.exceptions import InputFileError

# --- metrics.csv -------------------------------------------------------------------------


def sample_rows() -> list[dict[str, Any]]:
    a = mt.episode_metrics(episode_log())
    b = dict(a, method="sdapf", success=False, time_to_goal_s=math.nan, rms_jerk=0.1 + 0.2)
    c = dict(a, scenario='odd, "quoted" name', seed=2**63 - 25, min_separation_m=-1e-17)
    c["tick_p99_us"] = math.inf
    return [a, b, c]


def same(x: Any, y: Any) -> bool:
    if isinstance(x, float) and math.isnan(x):
        return isinstance(y, float) and math.isnan(y)
    return bool(x == y) and type(x) is type(y)


def test_csv_round_trip_exact(tmp_path: Path) -> None:
    rows = sample_rows()
    path = mt.write_metrics_csv(rows, tmp_path / "out" / "metrics.csv")
    assert path == tmp_path / "out" / "metrics.csv"
    text = path.read_text()
    assert text.splitlines()[0] == ",".join(mt.METRICS_COLUMNS)
    assert ",nan," in text
    back = mt.read_metrics_csv(path)
    assert len(back) == len(rows)
    for row, got in zip(rows, back, strict=True):
        assert tuple(got) == mt.METRICS_COLUMNS
        for name in mt.METRICS_COLUMNS:
            assert same(row[name], got[name]), (name, row[name], got[name])
    assert back[1]["rms_jerk"] == 0.1 + 0.2  # full precision, not 0.3


def test_csv_write_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "metrics.csv"
    mt.write_metrics_csv(sample_rows(), path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]
    before = path.read_bytes()
    # a row with a bad value: nothing written, the old file intact
    bad = dict(sample_rows()[0], sharp_turns=2.5)
    with pytest.raises(ValueError, match="sharp_turns"):
        mt.write_metrics_csv([bad], path)
    with pytest.raises(ValueError, match="lacks"):
        mt.write_metrics_csv([{"scenario": "x"}], path)

    # a failure at the rename: the temporary file is removed, the old file intact
    def failing_replace(src: Any, dst: Any) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        mt.write_metrics_csv(sample_rows()[:1], path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]


def test_csv_extra_keys_are_ignored_and_empty_is_header_only(tmp_path: Path) -> None:
    row = dict(sample_rows()[0], log_path="x.npz")
    path = mt.write_metrics_csv([row], tmp_path / "m.csv")
    assert "log_path" not in path.read_text()
    empty = mt.write_metrics_csv([], tmp_path / "e.csv")
    assert empty.read_text() == ",".join(mt.METRICS_COLUMNS) + "\n"
    assert mt.read_metrics_csv(empty) == []


def write_text(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "metrics.csv"
    path.write_text(text)
    return path


def good_lines(tmp_path: Path) -> list[str]:
    return mt.write_metrics_csv(sample_rows()[:2], tmp_path / "good.csv").read_text().splitlines()


def test_malformed_csv_names_line_and_column(tmp_path: Path) -> None:
    lines = good_lines(tmp_path)
    cells = lines[2].split(",")
    column = mt.METRICS_COLUMNS.index("min_separation_m")
    cells[column] = "close"
    path = write_text(tmp_path, "\n".join([*lines[:2], ",".join(cells)]) + "\n")
    with pytest.raises(InputFileError) as info:
        mt.read_metrics_csv(path)
    assert info.value.line == 3
    assert info.value.column == column + 1
    assert f"metrics.csv:3:{column + 1}:" in str(info.value)
    assert "min_separation_m" in str(info.value)
    assert "'close' is not a number" in str(info.value)


@pytest.mark.parametrize(
    ("edit", "line", "match"),
    [
        (lambda ls: [ls[0].replace("fall_backs", "fallbacks"), *ls[1:]], 1, "missing column"),
        (lambda ls: [ls[0] + ",extra", *ls[1:]], 1, "unknown column"),
        (lambda ls: [ls[0], ls[1] + ",1"], 2, "expected 22 cells, found 23"),
        (lambda ls: [ls[0], ls[1].replace(",True,", ",maybe,", 1)], 2, "not a boolean"),
        (lambda ls: [ls[0], ls[1].replace(",7,", ",7.5,", 1)], 2, "not an integer"),
        (lambda ls: [], None, "empty file"),
    ],
)
def test_malformed_csv_variants(tmp_path: Path, edit: Any, line: int | None, match: str) -> None:
    lines = good_lines(tmp_path)
    path = write_text(tmp_path, "\n".join(edit(lines)) + "\n" if edit(lines) else "")
    with pytest.raises(InputFileError, match=match) as info:
        mt.read_metrics_csv(path)
    assert info.value.line == line
    assert info.value.path == path


def test_missing_csv_is_an_input_file_error(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="cannot read"):
        mt.read_metrics_csv(tmp_path / "absent.csv")


def test_read_tolerates_column_order_and_blank_lines(tmp_path: Path) -> None:
    lines = [line.split(",") for line in good_lines(tmp_path)]
    swapped = [[cells[1], cells[0], *cells[2:]] for cells in lines]
    path = write_text(tmp_path, "\n".join(",".join(c) for c in swapped) + "\n\n")
    rows = mt.read_metrics_csv(path)
    assert len(rows) == 2
    assert tuple(rows[0]) == mt.METRICS_COLUMNS
    assert rows[0]["seed"] == 7
