"""Fuzzing the OpenFace reader: damaged bytes give an InputFileError or an honest parse.

"Honest" means: every value the reader returns is what the damaged text says
in that cell (checked against an independent, naive re-parse of the same
bytes), and every frame it calls valid really is (finite, tracked, confident,
in range). Any other exception type fails the test; the deadline catches hangs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from _human_synth import Synth
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import AU_NAMES, read_openface
from qp_psdapf.human.openface import (
    GAZE_ANGLE_COLUMNS,
    HEAD_ROTATION_COLUMNS,
    HEAD_TRANSLATION_COLUMNS,
)

BASE = Synth(n=6, seed=3).text("full", sep=", ").encode()
REDUCED = Synth(n=6, seed=4).text("reduced", face_id=False, sep=",", eol="\r\n").encode()
INTERESTING = b"0123456789.,-+eE\n\r nNaAiIf_x\x00\xff\t"


TOKENS = ["", "nan", "-nan(ind)", "inf", "-1", "9", "1e400", "0", "1", "0.5", "abc", "1_0", "-0"]


@st.composite
def damaged(draw: st.DrawFn) -> bytes:
    """A fuzz base with 1-3 damages: random bytes replaced, deleted, inserted,
    the file cut short, or a whole cell overwritten with an awkward token."""
    data = bytearray(draw(st.sampled_from([BASE, REDUCED])))
    for _ in range(draw(st.integers(1, 3))):
        if not data:
            break
        body = data.find(b"\n") + 1
        lo = draw(st.sampled_from([0, body, body]))
        pos = draw(st.integers(min(lo, len(data) - 1), len(data) - 1))
        byte = draw(st.one_of(st.sampled_from(list(INTERESTING)), st.integers(0, 255)))
        op = draw(st.sampled_from(["replace", "delete", "insert", "truncate", "cell", "cell"]))
        if op == "replace":
            data[pos] = byte
        elif op == "delete":
            del data[pos]
        elif op == "insert":
            data.insert(pos, byte)
        elif op == "truncate":
            del data[pos:]
        else:
            start = data.rfind(b",", 0, pos) + 1
            stop = data.find(b",", pos)
            stop = len(data) if stop < 0 else stop
            if b"\n" in data[start:stop]:
                continue
            data[start:stop] = draw(st.sampled_from(TOKENS)).encode()
    return bytes(data)


NAN_WORDS = {
    "nan",
    "-nan",
    "+nan",
    "nan(ind)",
    "-nan(ind)",
    "1.#qnan",
    "-1.#qnan",
    "1.#ind",
    "-1.#ind",
}


def naive_value(cell: str) -> float:
    s = cell.strip()
    if not s or s.lower() in NAN_WORDS:
        return math.nan
    return float(s)  # ValueError here means the reader should have refused the cell


def check_honest(data: bytes, path: Path) -> None:
    track = read_openface(path)
    lines = data.decode("utf-8-sig").split("\n")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    header = [h.strip() for h in lines[0].split(",")]
    col = {name: j for j, name in enumerate(header)}
    body = [ln for ln in lines[1:] if ln.strip()]
    assert len(track) == len(body)

    groups: list[tuple[np.ndarray | None, tuple[str, ...]]] = [
        (track.timestamp[:, None], ("timestamp",)),
        (track.confidence[:, None], ("confidence",)),
        (track.au_intensity, AU_NAMES),
        (None if track.gaze_angle_derived else track.gaze_angle, GAZE_ANGLE_COLUMNS),
        (track.head_rotation, HEAD_ROTATION_COLUMNS),
        (track.head_translation, HEAD_TRANSLATION_COLUMNS),
    ]
    for k, lineno in enumerate(track.line):
        cells = lines[lineno - 1].split(",")
        assert len(cells) == len(header)
        for values, names in groups:
            if values is None:
                continue
            for j, name in enumerate(names):
                expected = naive_value(cells[col[name]])
                got = float(values[k, j])
                assert (math.isnan(expected) and math.isnan(got)) or expected == got, (
                    f"line {lineno} {name}: text says {cells[col[name]]!r}, reader gave {got}"
                )
        success = naive_value(cells[col["success"]])
        if track.valid[k]:
            assert success == 1.0
            assert track.confidence[k] >= 0.5
            for values, _ in groups[1:]:
                if values is not None:
                    assert np.all(np.isfinite(values[k]))
            if track.au_intensity is not None:
                assert np.all((track.au_intensity[k] >= 0) & (track.au_intensity[k] <= 5))
        else:
            assert track.invalid_reason[k]
    assert np.all(np.diff(track.timestamp) > 0) or track.is_image_sequence


@settings(
    max_examples=200,
    deadline=1000,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=damaged())
def test_damaged_file_is_rejected_or_parsed_honestly(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "fuzz.csv"
    path.write_bytes(data)
    try:
        check_honest(data, path)
    except InputFileError as error:
        assert str(error).startswith(str(path))
        assert error.reason


def test_undamaged_bases_parse() -> None:
    # The fuzz bases themselves must parse (else the fuzz would only test errors).
    import tempfile

    for base in (BASE, REDUCED):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "ok.csv"
            p.write_bytes(base)
            check_honest(base, p)
            assert read_openface(p).valid.all()
