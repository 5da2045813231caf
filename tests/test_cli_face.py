"""``qp-psdapf face FILE [--json]``: summary keys, table, and bad files (exit 2)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from qp_psdapf.cli import main

AUS = [
    "AU01_r",
    "AU02_r",
    "AU04_r",
    "AU05_r",
    "AU06_r",
    "AU07_r",
    "AU09_r",
    "AU10_r",
    "AU12_r",
    "AU14_r",
    "AU15_r",
    "AU17_r",
    "AU20_r",
    "AU23_r",
    "AU25_r",
    "AU26_r",
    "AU45_r",
]


def write_csv(path: Path, n: int = 60, fps: float = 30.0) -> Path:
    """A synthetic OpenFace 2 file: smiles in the middle third, one head turn, two lost frames."""
    header = [
        "frame",
        "face_id",
        "timestamp",
        "confidence",
        "success",
        "gaze_angle_x",
        "gaze_angle_y",
        "pose_Tx",
        "pose_Ty",
        "pose_Tz",
        "pose_Rx",
        "pose_Ry",
        "pose_Rz",
        *AUS,
    ]
    rows = []
    for k in range(n):
        smile = 2.5 if n // 3 <= k < 2 * n // 3 else 0.0
        yaw = -math.radians(35) if k >= n // 2 else 0.0
        success = 0 if k in (10, 11) else 1
        au = [smile if a in ("AU06_r", "AU07_r", "AU12_r") else 0.1 for a in AUS]
        vals = [
            k + 1,
            0,
            k / fps,
            0.98 if success else 0.0,
            success,
            0.0,
            0.0,
            0.0,
            0.0,
            500.0,
            0.0,
            yaw,
            0.0,
            *au,
        ]
        rows.append(", ".join(f"{v:.3f}" if isinstance(v, float) else str(v) for v in vals))
    path.write_text(", ".join(header) + "\n" + "\n".join(rows) + "\n")
    return path


def test_json_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_csv(tmp_path / "face.csv")
    assert main(["face", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("frames", "valid_frames", "face_lost_fraction", "expressions", "attention_events"):
        assert key in d
    assert set(d["expressions"]) == {"neutral", "happy", "sad", "surprise"}
    assert d["frames"] == 60 and d["valid_frames"] == 58
    assert d["face_lost_fraction"] == pytest.approx(2 / 60)
    assert sum(d["expressions"].values()) == 58
    assert d["expressions"]["happy"] > 15 and d["expressions"]["sad"] == 0
    assert d["attention_events"] == 2  # the face loss at frame 10 and the head turn at 1 s
    assert d["attention_event_times"][0] == pytest.approx(10 / 30, abs=1e-3)
    assert [e["cause"] for e in d["attention_event_details"]] == ["face_lost", "turn"]
    assert d["attention_event_details"][1]["direction"] == "left"


def test_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["face", str(write_csv(tmp_path / "face.csv"))]) == 0
    out = capsys.readouterr().out
    assert "valid frames      58 (96.7 %)" in out
    assert "attention events" in out and "turn left" in out and "face lost" in out


def test_bad_file_exits_2_with_file_line_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_csv(tmp_path / "face.csv")
    lines = path.read_text().split("\n")
    cells = lines[5].split(", ")
    cells[21] = "oops"  # AU12_r
    lines[5] = ", ".join(cells)
    path.write_text("\n".join(lines))
    assert main(["face", str(path), "--json"]) == 2
    err = capsys.readouterr().err
    assert f"{path}:6:22 (AU12_r): not a number: 'oops'" in err
    assert main(["face", str(tmp_path / "missing.csv")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_csv(tmp_path / "face.csv")
    assert main(["face", str(path), "--json", "--face-id", "3"]) == 2
    assert "no face_id 3" in capsys.readouterr().err
    assert main(["face", str(path), "--json", "--min-confidence", "0.99"]) == 0
    assert json.loads(capsys.readouterr().out)["valid_frames"] == 0
    assert main(["face", str(path), "--json", "--center-window", "1.5", "2.0"]) == 0
    d = json.loads(capsys.readouterr().out)
    # centred on the turned head, the first second (head straight) is a turn to the right,
    # which spans the face loss; the turn itself becomes the attentive pose
    assert d["attention_events"] == 1
    event = d["attention_event_details"][0]
    assert (event["cause"], event["direction"], event["start_s"]) == ("turn", "right", 0.0)
    assert event["end_s"] == pytest.approx(1.0, abs=0.04)
    assert main(["face", str(path), "--au-scale", "zero"]) == 2
