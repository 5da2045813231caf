"""Shared bits of the experiment scripts: the results folder and printing."""

from __future__ import annotations

from pathlib import Path

from qp_psdapf.analysis import format_table

RESULTS = Path(__file__).resolve().parents[1] / "results"


def print_rows(rows: list[dict], columns: list[str]) -> None:
    print(format_table(rows, columns))
