"""experiments/face_frame_cost.py: a face frame's read, timed, on one episode per scenario."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import face_frame_cost


def test_it_reads_every_frame_and_reports_its_states_hash(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    frames = face_frame_cost.episodes(1)
    assert len(frames) == 2 and all(len(e) > 200 for e in frames)  # whole episodes at 30 Hz
    monkeypatch.setattr(sys, "argv", ["face_frame_cost.py", "--repeats", "2", "--seeds", "1"])
    face_frame_cost.main()
    first = capsys.readouterr().out
    assert first.startswith(f"{sum(len(e) for e in frames)} frames; a frame's read: ")
    face_frame_cost.main()
    assert capsys.readouterr().out.split("sha1 ")[1] == first.split("sha1 ")[1]  # same states
    monkeypatch.setattr(sys, "argv", ["face_frame_cost.py", "--repeats", "0"])
    with pytest.raises(SystemExit):
        face_frame_cost.main()
