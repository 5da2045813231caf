"""The human-state code on the real OpenFace files of ../shared/data (skipped when absent)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import detect_au_scale, read_openface, summarise

pytestmark = pytest.mark.realdata

# Files in those folders that are not OpenFace output, and the reason they are refused.
NOT_OPENFACE = {
    "MelhoresBrasil.csv": "missing required column 'timestamp'",
    "Tempos01br_s1.csv": "no header line",
    "Tempos01br_s2.csv": "no header line",
}


def all_csvs(*folders: Path) -> list[Path]:
    return sorted(p for folder in folders for p in folder.rglob("*.csv"))


def test_every_file_parses_or_is_rejected_for_a_good_reason(
    openface_dir: Path, labelled_au_dir: Path
) -> None:
    files = all_csvs(openface_dir, labelled_au_dir)
    assert len(files) >= 25
    for path in files:
        if path.name in NOT_OPENFACE:
            with pytest.raises(InputFileError, match=NOT_OPENFACE[path.name]) as info:
                read_openface(path)
            assert info.value.line == 1
            continue
        track = read_openface(path)
        assert len(track) > 0, path
        assert track.au_intensity is not None, path
        assert np.all(np.isfinite(track.au_intensity[track.valid])), path
        assert track.valid.mean() > 0.6, path


def test_known_contents(openface_dir: Path, labelled_au_dir: Path) -> None:
    smyle = read_openface(openface_dir / "smyle_openface_to_unity" / "SMYLE_AD_GGLM_GG_1_test.csv")
    assert len(smyle) == 705 and int((~smyle.valid).sum()) == 252
    assert set(smyle.invalid_reason) == {None, "face not tracked (success = 0)"}
    nod = read_openface(openface_dir / "smyle_openface_to_unity" / "ok_nod_test.csv")
    assert int((~nod.valid).sum()) == 5

    jt = read_openface(openface_dir / "facsvatar" / "jt_clean.csv")
    assert list(np.flatnonzero(~jt.valid)) == [474]  # the padded last row
    assert jt.invalid_reason[474].endswith("is empty")
    assert jt.head_translation is None and detect_au_scale(jt.au_intensity) == 1.0

    old = read_openface(openface_dir / "pyfeat_openface1x" / "OpenFace_Test.csv")
    assert old.gaze_angle_derived and old.face_id is None and len(old) == 100

    head = read_openface(openface_dir / "facsvatar" / "head_test_openface2_full.csv")
    assert len(head) == 715 and head.face_id is None and head.valid.all()
    assert detect_au_scale(head.au_intensity) == 5.0

    video = read_openface(labelled_au_dir / "tejada_long_video_subject01" / "01nathalia18.csv")
    assert len(video) == 17463 and video.gaze_angle is None
    reasons = [r for r in video.invalid_reason if r]
    assert reasons.count("face not tracked (success = 0)") == 30
    assert video.invalid_reason[0] == "low confidence 0.03 < 0.5"  # success = 1 but confidence 0.03

    stills = read_openface(labelled_au_dir / "tejada_emotion_frames" / "happiness.csv")
    assert stills.is_image_sequence and len(stills) == 58


def test_gaze_derivation_reproduces_openface2_angles(openface_dir: Path, tmp_path: Path) -> None:
    """Drop gaze_angle_x/y from real 2.x files (a scratch copy in tmp_path) and derive them."""
    for name in ("head_test_openface2_full.csv", "demo_openface2_full.csv"):
        src = openface_dir / "facsvatar" / name
        lines = src.read_text().replace("\r\n", "\n").rstrip("\n").split("\n")
        header = [c.strip() for c in lines[0].split(",")]
        drop = {header.index("gaze_angle_x"), header.index("gaze_angle_y")}
        kept = [",".join(c for j, c in enumerate(ln.split(",")) if j not in drop) for ln in lines]
        scratch = tmp_path / name
        scratch.write_text("\n".join(kept) + "\n")
        derived = read_openface(scratch)
        written = read_openface(src)
        assert derived.gaze_angle_derived and not written.gaze_angle_derived
        err = np.abs(derived.gaze_angle - written.gaze_angle)
        assert err.max() < 6e-4  # the written angles are rounded to 3 decimals


def test_sign_conventions_on_a_real_head_turn(head_test_csv: Path) -> None:
    track = read_openface(head_test_csv)
    yaw, gaze_x = track.head_rotation[:, 1], track.gaze_angle[:, 0]
    pitch, gaze_y = track.head_rotation[:, 0], track.gaze_angle[:, 1]
    assert np.corrcoef(yaw, gaze_x)[0, 1] < -0.8  # pose_Ry + <-> gaze_angle_x -
    assert np.corrcoef(pitch, gaze_y)[0, 1] > 0.7  # pose_Rx + <-> gaze_angle_y + (down)


def test_head_turn_events_on_the_facsvatar_recording(head_test_csv: Path) -> None:
    summary = summarise(read_openface(head_test_csv))
    turns = summary.turn_events
    got = [(e.direction, e.start, e.end) for e in turns]
    assert [d for d, _, _ in got] == ["down", "up", "right", "left"], got
    # visible in the file: pitch +32 deg (down) at ~9 s, -36 deg (up) at ~11 s,
    # yaw +34 deg (person's right) at 13.5-14.5 s, -36 deg (left) at 16.5-17.5 s
    windows = [(8.0, 10.0), (10.0, 12.5), (13.0, 15.5), (16.0, 18.5)]
    for (_, start, end), (lo, hi) in zip(got, windows, strict=True):
        assert lo <= start < end <= hi
    assert all(np.degrees(e.peak_angle) > 30 for e in turns)
