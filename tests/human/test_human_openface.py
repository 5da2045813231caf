"""The OpenFace reader: dialects, track contents, and every bad-input case."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _human_synth import Synth, column_index, multi_face, replace_cell

from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import AU_NAMES, OpenFaceFrame, gaze_angle_from_vectors, read_openface


def write(tmp_path: Path, text: str, name: str = "f.csv") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8", newline="")
    return p


# ------------------------------------------------------------------ dialects


@pytest.mark.parametrize("sep", [",", ", ", ",  "])
@pytest.mark.parametrize("eol", ["\n", "\r\n"])
def test_full_file_round_trips_values(tmp_path: Path, sep: str, eol: str) -> None:
    s = Synth(n=8)
    track = read_openface(s.write(tmp_path / "f.csv", "full", sep=sep, eol=eol))
    assert len(track) == 8
    np.testing.assert_allclose(track.timestamp, s.timestamp)
    np.testing.assert_allclose(track.au_intensity, s.au)
    np.testing.assert_allclose(track.gaze_angle, s.gaze_angle)
    np.testing.assert_allclose(track.head_rotation, s.pose_r)
    np.testing.assert_allclose(track.head_translation, s.pose_t)
    np.testing.assert_allclose(track.confidence, 0.98)
    assert track.valid.all() and track.success.all()
    assert track.face_id == 0
    assert not track.gaze_angle_derived
    assert list(track.frame_number) == list(range(1, 9))
    assert list(track.line) == list(range(2, 10))
    assert track.au("AU12") is not None
    np.testing.assert_allclose(track.au("AU12_r"), s.au[:, AU_NAMES.index("AU12_r")])


def test_without_face_id_bom_and_no_final_newline(tmp_path: Path) -> None:
    s = Synth(n=5)
    text = "\ufeff" + s.text("full", face_id=False, final_newline=False)
    track = read_openface(write(tmp_path, text))
    assert track.face_id is None and len(track) == 5


def test_reduced_and_au_only_layouts(tmp_path: Path) -> None:
    s = Synth(n=6)
    reduced = read_openface(s.write(tmp_path / "r.csv", "reduced", face_id=False, sep=","))
    assert reduced.head_translation is None
    assert reduced.head_rotation is not None and reduced.gaze_angle is not None
    au_only = read_openface(s.write(tmp_path / "a.csv", "au_only", sep=","))
    assert au_only.gaze_angle is None and au_only.head_rotation is None
    np.testing.assert_allclose(au_only.au_intensity, s.au)


def test_openface_1x_header_derives_gaze_angles(tmp_path: Path) -> None:
    s = Synth(n=6)
    track = read_openface(s.write(tmp_path / "old.csv", "1x", face_id=False))
    assert track.gaze_angle_derived
    np.testing.assert_allclose(track.gaze_angle, s.gaze_angle, atol=1e-5)


def test_gaze_angle_formula_hand_computed() -> None:
    # mean vector (0.1, -0.2, -0.9): atan2(0.1, 0.9), atan2(-0.2, 0.9)
    got = gaze_angle_from_vectors([0.2, -0.2, -0.8], [0.0, -0.2, -1.0])
    np.testing.assert_allclose(got, [math.atan2(0.1, 0.9), math.atan2(-0.2, 0.9)])


def test_multi_face_selection(tmp_path: Path) -> None:
    a, b = Synth(n=4, seed=1), Synth(n=4, seed=2)
    path = write(tmp_path, multi_face([a.text("full"), b.text("full")]))
    with pytest.raises(InputFileError, match=r"2 faces \(face_id 0, 1\); choose one"):
        read_openface(path)
    face1 = read_openface(path, face_id=1)
    assert face1.face_id == 1
    np.testing.assert_allclose(face1.au_intensity, b.au)
    assert list(face1.line) == [3, 5, 7, 9]
    with pytest.raises(InputFileError, match="no face_id 7"):
        read_openface(path, face_id=7)


def test_image_sequence_equal_timestamps_are_accepted(tmp_path: Path) -> None:
    s = Synth(n=5, timestamp=np.zeros(5))
    track = read_openface(s.write(tmp_path / "stills.csv"))
    assert track.is_image_sequence and track.duration == 0.0


def test_track_is_read_only_and_indexable(tmp_path: Path) -> None:
    track = read_openface(Synth(n=3).write(tmp_path / "f.csv"))
    with pytest.raises(ValueError, match="read-only"):
        track.timestamp[0] = 1.0
    frame = track[-1]
    assert isinstance(frame, OpenFaceFrame) and frame.line == 4 and frame.valid
    assert [f.frame_number for f in track] == [1, 2, 3]


# ------------------------------------------------------------------ per-frame invalid


def test_success_zero_and_low_confidence_mark_face_lost(tmp_path: Path) -> None:
    s = Synth(
        n=6,
        success=np.array([1, 0, 1, 1, 1, 1]),
        confidence=np.array([0.98, 0.0, 0.3, 0.98, 0.5, 0.98]),
    )
    track = read_openface(s.write(tmp_path / "f.csv"))
    assert list(track.valid) == [True, False, False, True, True, True]
    assert track.invalid_reason[1] == "face not tracked (success = 0)"
    assert track.invalid_reason[2] == "low confidence 0.30 < 0.5"
    assert track.lost_fraction == pytest.approx(2 / 6)
    strict = read_openface(tmp_path / "f.csv", min_confidence=0.9)
    assert not strict.valid[4]


@pytest.mark.parametrize("cell", ["nan", "-nan", "NaN", "-nan(ind)", "inf", "-inf", ""])
def test_nan_inf_or_empty_measurement_marks_frame_invalid(tmp_path: Path, cell: str) -> None:
    text = replace_cell(Synth(n=4).text(), 2, "AU12_r", cell)
    track = read_openface(write(tmp_path, text))
    assert list(track.valid) == [True, True, False, True]
    assert track.invalid_reason[2] is not None and track.invalid_reason[2].startswith("AU12_r is")


def test_out_of_range_measurements_mark_frame_invalid(tmp_path: Path) -> None:
    text = replace_cell(Synth(n=4).text(), 0, "AU06_r", "5.5")
    text = replace_cell(text, 1, "pose_Ry", "-4.0")
    text = replace_cell(text, 3, "confidence", "1.7")
    track = read_openface(write(tmp_path, text))
    assert list(track.valid) == [False, False, True, False]
    assert track.invalid_reason[0] == "AU06_r = 5.5 outside [0, 5]"
    assert track.invalid_reason[1] == "pose_Ry = -4 outside [-pi, pi]"
    assert track.invalid_reason[3] == "confidence = 1.7 outside [0, 1]"


def test_live_frame_validation_matches_reader() -> None:
    ok = OpenFaceFrame.from_values(1.0, au_intensity=np.ones(17), gaze_angle=[0.1, 0.0])
    assert ok.valid and ok.invalid_reason is None
    au = np.ones(17)
    au[3] = np.nan
    lost = OpenFaceFrame.from_values(1.0, au_intensity=au)
    assert not lost.valid and lost.invalid_reason == "AU05_r is nan"
    assert (
        OpenFaceFrame.from_values(1.0, success=0).invalid_reason == "face not tracked (success = 0)"
    )
    assert not OpenFaceFrame.from_values(1.0, confidence=0.1).valid
    with pytest.raises(ValueError, match="17 values"):
        OpenFaceFrame.from_values(1.0, au_intensity=np.ones(3))


# ------------------------------------------------------------------ file-fatal


def expect_error(path: Path, line: int | None, column: str | None, match: str) -> InputFileError:
    with pytest.raises(InputFileError, match=match) as info:
        read_openface(path)
    err = info.value
    assert err.path == path
    assert err.line == line
    assert err.column == column
    where = f"{path}" + (f":{line}" if line is not None else "") + (f":{column}" if column else "")
    assert str(err).startswith(where + ": ")
    return err


def test_missing_required_column(tmp_path: Path) -> None:
    text = Synth(n=3).text(sep=",").replace("confidence,", "conf,", 1)
    expect_error(write(tmp_path, text), 1, None, "missing required column 'confidence'")


def test_half_present_group_is_an_error(tmp_path: Path) -> None:
    text = Synth(n=3).text(sep=",").replace("AU12_r", "AU13_r", 1)
    expect_error(write(tmp_path, text), 1, None, r"missing required column 'AU12_r'.*action-unit")


def test_truncated_last_row(tmp_path: Path) -> None:
    s = Synth(n=5)
    text = s.text(sep=",")
    lines = text.rstrip("\n").split("\n")
    lines[-1] = ",".join(lines[-1].split(",")[:7])
    text = "\n".join(lines)
    header = text.split("\n")[0].split(",")
    path = write(tmp_path, text)
    expect_error(path, 6, f"8 ({header[7]})", "truncated last row: 7 of")
    track = read_openface(path, drop_truncated_last_row=True)
    assert len(track) == 4


def test_short_or_long_row_in_the_middle(tmp_path: Path) -> None:
    text = Synth(n=4).text(sep=",")
    lines = text.split("\n")
    lines[2] = lines[2] + ",1.0"
    expect_error(write(tmp_path, "\n".join(lines)), 3, "62", "row has 62 fields")
    lines = text.split("\n")
    lines[2] = lines[2].rsplit(",", 1)[0]
    err = expect_error(write(tmp_path, "\n".join(lines), "b.csv"), 3, "61 (AU45_c)", "row has")
    assert err.reason.endswith("the header has 61")


def test_non_numeric_cell_names_line_and_column(tmp_path: Path) -> None:
    text = Synth(n=4).text()
    j = column_index(text, "AU12_r")
    for bad in ["abc", "1.2.3", "0x10", "1_0", "１"]:
        path = write(tmp_path, replace_cell(text, 2, "AU12_r", bad))
        expect_error(path, 4, f"{j} (AU12_r)", "not a number")


def test_timestamps_going_backwards_or_repeating(tmp_path: Path) -> None:
    j = column_index(Synth(n=3).text(), "timestamp")
    s = Synth(n=5, timestamp=np.array([0.0, 0.1, 0.2, 0.15, 0.3]))
    expect_error(
        s.write(tmp_path / "b.csv"), 5, f"{j} (timestamp)", "goes backwards: 0.15 s after 0.2 s"
    )
    s = Synth(n=4, timestamp=np.array([0.0, 0.1, 0.1, 0.2]))
    expect_error(s.write(tmp_path / "r.csv"), 4, f"{j} (timestamp)", "repeats")
    s = Synth(n=3, timestamp=np.array([-0.1, 0.0, 0.1]))
    expect_error(s.write(tmp_path / "n.csv"), 2, f"{j} (timestamp)", "negative timestamp")
    text = replace_cell(Synth(n=3).text(), 1, "timestamp", "nan")
    expect_error(write(tmp_path, text), 3, f"{j} (timestamp)", "finite")


def test_success_must_be_zero_or_one(tmp_path: Path) -> None:
    text = replace_cell(Synth(n=3).text(), 0, "success", "2")
    j = column_index(text, "success")
    expect_error(write(tmp_path, text), 2, f"{j} (success)", "success must be 0 or 1")


def test_non_integer_frame_or_face_id(tmp_path: Path) -> None:
    text = replace_cell(Synth(n=3).text(), 1, "face_id", "0.5")
    expect_error(write(tmp_path, text), 3, "2 (face_id)", "face_id must be a non-negative integer")


@pytest.mark.parametrize(
    ("content", "line", "match"),
    [
        (b"", None, "empty file"),
        (b"\n\n", None, "empty file"),
        (b"frame, timestamp, confidence, success, AU01_r\n", 1, "missing required column"),
        (b"1,0.0,0.9,1\n2,0.1,0.9,1\n", 1, "no header line"),
        (b"frame,x,y\n1,2,3\n", 1, "missing required column 'timestamp'"),
        (
            b"frame,timestamp,confidence,success,foo\n1,0,1,1,2\n",
            1,
            "no action-unit, gaze or head-pose",
        ),
        (b"frame,timestamp,timestamp\n", 1, "duplicate column name 'timestamp'"),
        (b"frame,,timestamp\n", 1, "empty column name"),
        (b"frame,timestamp\x00\n", 1, "NUL byte"),
        (b"frame,timestamp\n1,\xff\xfe\n", 2, "not UTF-8"),
    ],
)
def test_malformed_files(tmp_path: Path, content: bytes, line: int | None, match: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_bytes(content)
    with pytest.raises(InputFileError, match=match) as info:
        read_openface(path)
    assert info.value.line == line


def test_header_only_and_blank_line_inside(tmp_path: Path) -> None:
    text = Synth(n=3).text()
    expect_error(write(tmp_path, text.split("\n")[0] + "\n"), 1, None, "no data rows")
    lines = text.split("\n")
    lines.insert(2, "")
    expect_error(write(tmp_path, "\n".join(lines), "g.csv"), 3, None, "empty line")


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="no such file"):
        read_openface(tmp_path / "absent.csv")
    with pytest.raises(InputFileError, match="is a directory"):
        read_openface(tmp_path)
