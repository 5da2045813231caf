"""Following an OpenFace CSV while it is written: a writer process appends real rows at 30 Hz.

The writer is a separate process (``WRITER`` below, run with this interpreter) that
appends the rows of a real recording to a file the way OpenFace's FeatureExtraction
does, a row per frame, sometimes a line in two writes, and logs ``time.monotonic()``
(system-wide on Linux) once each row is complete in the file; the follower in this
process records when it yields each frame. The real recording is read from the shared
data folder (skipped when absent); the other cases use generated files.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from _human_synth import Synth, replace_cell

from qp_psdapf.cli import main
from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import OpenFaceFollower, OpenFaceFrame, WriterStalledError, read_openface
from qp_psdapf.human.openface.follower import process_running
from qp_psdapf.sim.face import FollowedFace, ReplayedFace
from qp_psdapf.sim.log import EpisodeLog

RATE = 30.0
PERIOD = 1.0 / RATE
ROWS = 60  # two seconds of recording

#: The writer: appends a header and rows to a file at a rate, logging when each is complete.
WRITER = r"""
import json, os, sys, time
o = json.loads(sys.argv[1])
lines = open(o["src"], "rb").read().split(b"\n")
header, rows = lines[0] + b"\n", [ln + b"\n" for ln in lines[1 : o["rows"] + 1]]
time.sleep(o.get("delay", 0.0))
fd = os.open(o["dst"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
os.write(fd, header[: len(header) // 2])  # the header in two pieces
time.sleep(0.01)
os.write(fd, header[len(header) // 2 :])
start, done = time.monotonic(), []
for k, row in enumerate(rows):
    wait = start + (k + 1) / o["rate"] - time.monotonic()
    if wait > 0:
        time.sleep(wait)
    if k % 3 == 1:  # every third line in two writes
        os.write(fd, row[: len(row) // 2])
        time.sleep(0.004)
        os.write(fd, row[len(row) // 2 :])
    else:
        os.write(fd, row)
    done.append(time.monotonic())
    if k + 1 == o.get("hang_after"):
        time.sleep(o["hang"])
os.close(fd)
with open(o["log"], "w") as f:
    json.dump(done, f)
"""


def start_writer(
    tmp_path: Path, src: Path, dst: Path, **options: object
) -> subprocess.Popen[bytes]:
    """The writer process appending ``src``'s rows to ``dst`` (``ROWS`` at ``RATE`` by default)."""
    script = tmp_path / "writer.py"
    script.write_text(WRITER, encoding="utf-8")
    settings: dict[str, object] = {"src": str(src), "dst": str(dst)}
    settings["log"] = str(tmp_path / "written.json")
    settings |= {"rows": ROWS, "rate": RATE, **options}
    return subprocess.Popen([sys.executable, str(script), json.dumps(settings)])


def assert_same_frames(got: list[OpenFaceFrame], expected: list[OpenFaceFrame]) -> None:
    """Frame by frame, field by field (arrays compared with NaN equal to NaN)."""
    assert len(got) == len(expected)
    for a, b in zip(got, expected, strict=True):
        for field in dataclasses.fields(OpenFaceFrame):
            x, y = getattr(a, field.name), getattr(b, field.name)
            if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
                assert np.array_equal(x, y, equal_nan=True), (a.line, field.name)
            else:
                assert x == y, (a.line, field.name, x, y)


def feed_and_follow(tmp_path: Path, src: Path) -> tuple[list[OpenFaceFrame], np.ndarray, Path]:
    """A writer process feeds ``src`` at 30 Hz; the frames followed and their latencies [s]."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    live = tmp_path / "live.csv"
    writer = start_writer(tmp_path, src, live, delay=0.2)
    yielded: list[float] = []
    frames: list[OpenFaceFrame] = []
    try:
        follower = OpenFaceFollower(live, writer_pid=writer.pid, stall_timeout=5.0)  # poll 5 ms
        for frame in follower:
            yielded.append(time.monotonic())
            frames.append(frame)
    finally:
        assert writer.wait(timeout=30) == 0
    written = json.loads((tmp_path / "written.json").read_text())
    assert follower.finished and len(frames) == ROWS == len(written)
    return frames, np.array(yielded) - np.array(written), live


def test_follower_fed_at_30_hz_yields_every_row_once_in_order_within_a_frame(
    tmp_path: Path, head_test_csv: Path
) -> None:
    """Every row once, in order, each within one frame period (33 ms) of its arrival.

    The machine is shared: a feed during which this process was descheduled for longer
    than a frame is run again, up to three feeds; the rows must be exact in every one.
    """
    worst: list[float] = []
    for attempt in range(3):
        frames, latency, live = feed_and_follow(tmp_path / f"feed{attempt}", head_test_csv)
        assert_same_frames(frames, list(read_openface(live)))
        assert [f.line for f in frames] == list(range(2, ROWS + 2))
        # never before the row was complete (the writer reads its clock just after the write)
        assert latency.min() > -0.001
        print(
            f"\nlatency over {ROWS} rows at 30 Hz: max {latency.max() * 1e3:.1f} ms, "
            f"median {np.median(latency) * 1e3:.1f} ms"
        )
        worst.append(float(latency.max()))
        if worst[-1] <= PERIOD:
            break
    assert min(worst) <= PERIOD, f"a frame came {min(worst) * 1e3:.1f} ms after its row"


def write_lines(path: Path, data: bytes) -> None:
    with path.open("ab") as f:
        f.write(data)


def synth_text(n: int = 6) -> str:
    return Synth(n=n).text()


def test_a_partial_last_line_waits_for_its_end(tmp_path: Path) -> None:
    text = synth_text().encode()
    path = tmp_path / "f.csv"
    cut = text.rindex(b"\n", 0, len(text) - 1) + 20  # in the last row
    write_lines(path, text[:cut])
    with OpenFaceFollower(path, stall_timeout=5.0) as follower:
        assert len(follower.read_available()) == 5
        assert follower.read_available() == []  # the partial row waits
        write_lines(path, text[cut:])
        last = follower.read_available()
    assert_same_frames(last, list(read_openface(path))[5:])


def test_the_header_and_rows_in_byte_sized_pieces_are_read_as_a_whole(tmp_path: Path) -> None:
    text = synth_text(3).encode()
    path = tmp_path / "f.csv"
    path.write_bytes(b"")
    got = []
    with OpenFaceFollower(path, stall_timeout=5.0) as follower:
        for k in range(0, len(text), 97):
            write_lines(path, text[k : k + 97])
            got += follower.read_available()
    assert_same_frames(got, list(read_openface(path)))


def test_a_stalled_writer_is_told_from_a_finished_one(tmp_path: Path) -> None:
    src = tmp_path / "src.csv"
    Synth(n=10).write(src)
    # A writer process that writes 4 rows then goes silent for 1 s, then writes the rest.
    live = tmp_path / "live.csv"
    writer = start_writer(tmp_path, src, live, rows=10, hang_after=4, hang=1.0)
    stalls: list[float] = []
    frames: list[OpenFaceFrame] = []
    follower = OpenFaceFollower(live, writer_pid=writer.pid, stall_timeout=0.3)
    last = time.monotonic()
    while not follower.finished:
        try:
            for frame in follower:
                frames.append(frame)
                last = time.monotonic()
        except WriterStalledError as error:
            stalls.append(time.monotonic() - last)
            assert error.frames == 4 and "has not finished" in str(error)
    assert writer.wait(timeout=10) == 0
    assert len(frames) == 10 and stalls  # every row once, the silence reported
    # detected within stall_timeout (+ a poll and a loaded machine's slack)
    assert 0.3 - 0.01 <= stalls[0] <= 0.3 + 0.1, stalls
    assert_same_frames(frames, list(read_openface(live)))


def test_a_silent_writer_without_an_end_rule_stalls_and_iteration_resumes(tmp_path: Path) -> None:
    text = synth_text(6).encode()
    path = tmp_path / "f.csv"
    head = text[: text.index(b"\n", text.index(b"\n") + 1) + 1]  # header + first row
    path.write_bytes(head)
    follower = OpenFaceFollower(path, stall_timeout=0.2)
    it: Iterator[OpenFaceFrame] = iter(follower)
    assert next(it).line == 2
    start = time.monotonic()
    with pytest.raises(WriterStalledError):
        next(it)
    assert 0.2 - 0.01 <= time.monotonic() - start <= 0.2 + 0.1
    write_lines(path, text[len(head) :])
    again = iter(follower)  # resumes where it stopped
    assert [next(again).line for _ in range(5)] == [3, 4, 5, 6, 7]
    follower.close()


def test_end_after_finishes_only_on_a_complete_last_line(tmp_path: Path) -> None:
    path = tmp_path / "f.csv"
    Synth(n=5).write(path)
    start = time.monotonic()
    assert len(list(OpenFaceFollower(path, end_after=0.1))) == 5
    assert time.monotonic() - start < 1.0
    cut = tmp_path / "cut.csv"
    Synth(n=5).write(cut, final_newline=False)
    with pytest.raises(WriterStalledError):  # a line without its end: not finished
        list(OpenFaceFollower(cut, end_after=0.05, stall_timeout=0.2))


def test_a_writer_that_dies_mid_row_leaves_an_invalid_last_frame(tmp_path: Path) -> None:
    text = synth_text(4).encode()
    path = tmp_path / "f.csv"
    path.write_bytes(text[: len(text) - 30])
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    assert not process_running(gone.pid)
    frames = list(OpenFaceFollower(path, writer_pid=gone.pid))
    assert [f.valid for f in frames] == [True, True, True, False]
    assert "truncated last row" in (frames[-1].invalid_reason or "")


def test_a_missing_file_times_out_with_a_clear_error(tmp_path: Path) -> None:
    start = time.monotonic()
    with pytest.raises(InputFileError, match=r"no such file: waited 0\.2 s"):
        list(OpenFaceFollower(tmp_path / "never.csv", wait_for_file=0.2))
    assert time.monotonic() - start >= 0.2


def test_bad_rows_become_invalid_frames_not_a_crash(tmp_path: Path) -> None:
    text = synth_text(8)
    text = replace_cell(text, 1, "AU12_r", "abc")  # not a number
    text = replace_cell(text, 3, "success", "2")  # not 0 or 1
    text = replace_cell(text, 5, "timestamp", "0.01")  # goes backwards
    lines = text.split("\n")
    lines[7] = lines[7][: len(lines[7]) // 2]  # a short row
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines), encoding="utf-8")
    with pytest.raises(InputFileError):
        read_openface(path)  # the reader refuses the file ...
    frames = list(OpenFaceFollower(path, end_after=0.05))  # ... the follower marks the rows
    assert [f.valid for f in frames] == [True, False, True, False, True, False, False, True]
    reasons = [f.invalid_reason or "" for f in frames]
    assert "not a number" in reasons[1] and "AU12_r" in reasons[1]
    assert "success must be 0 or 1" in reasons[3]
    assert "goes backwards" in reasons[5]
    assert "fields, the header has" in reasons[6]
    assert [f.line for f in frames] == list(range(2, 10))
    t = [f.t for f in frames]
    assert t == sorted(t)  # the bad timestamp is not used: time never goes back


def test_a_truncated_or_replaced_file_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "f.csv"
    Synth(n=4).write(path)
    follower = OpenFaceFollower(path, stall_timeout=5.0)
    assert len(follower.read_available()) == 4
    path.write_text(synth_text(1), encoding="utf-8")  # OpenFace restarted: same file, shorter
    with pytest.raises(InputFileError, match="shrank"):
        follower.read_available()
    follower = OpenFaceFollower(path, stall_timeout=5.0)
    follower.read_available()
    other = tmp_path / "g.csv"
    Synth(n=9).write(other)
    os.replace(other, path)
    with pytest.raises(InputFileError, match="replaced"):
        follower.read_available()


def test_followed_face_waits_for_rows_and_loses_the_face_on_a_stall(tmp_path: Path) -> None:
    path = tmp_path / "f.csv"
    text = synth_text(6)
    path.write_text(text, encoding="utf-8")
    replayed = ReplayedFace(read_openface(path))
    face = FollowedFace(OpenFaceFollower(path, stall_timeout=0.2))
    ticks = np.arange(0.0, 0.16, 0.01)
    for a, b in zip([-np.inf, *ticks[:-1]], ticks, strict=True):
        assert_same_frames(face.frames(a, b), replayed.frames(a, b))
    start = time.monotonic()
    late = face.frames(0.15, 0.25)  # beyond the file: waits, then the writer is stalled
    # (the stall counts from the last byte read, which the earlier ticks took)
    assert time.monotonic() - start >= 0.1 and face.stalls == 1
    assert_same_frames(late[:-1], replayed.frames(0.15, 0.25))
    assert not late[-1].valid and late[-1].t == 0.25
    assert "OpenFace stalled" in (late[-1].invalid_reason or "")
    start = time.monotonic()
    assert face.frames(0.25, 0.26) == []  # stalled: no more waiting
    write_lines(path, Synth(n=8).text().split("\n", 7)[7].encode())  # rows at 0.2 and 0.233 s
    assert [f.line for f in face.frames(0.26, 0.261)] == [8]  # late: delivered at once
    assert time.monotonic() - start < 0.1


def test_followed_face_ends_with_an_invalid_frame_when_the_writer_finishes(tmp_path: Path) -> None:
    path = tmp_path / "f.csv"
    Synth(n=3).write(path)
    face = FollowedFace(OpenFaceFollower(path, end_after=0.05))
    frames = face.frames(-np.inf, 1.0)
    assert [f.valid for f in frames] == [True, True, True, False]
    assert face.ended == "the OpenFace recording ended"
    assert face.frames(1.0, 2.0) == []


def test_compare_follows_a_face_csv_written_by_a_live_writer(
    tmp_path: Path, head_test_csv: Path
) -> None:
    live = tmp_path / "live.csv"
    out = tmp_path / "out"
    # The writer creates the file 0.3 s after it starts: compare starts before it.
    writer = start_writer(tmp_path, head_test_csv, live, delay=0.3)
    argv = ["compare", "--scenario", "head_turn", "--methods", "qp_psdapf", "--duration", "1"]
    argv += ["--face-csv", str(live), "--follow", "--no-figures", "--out", str(out)]
    try:
        status = main(argv)
        returned = time.monotonic()
    finally:
        writer.wait(timeout=30)
    assert status == 0
    assert (out / "metrics.csv").is_file()
    run = json.loads((out / "run.json").read_text())
    assert run["options"]["follow"] is True
    # Paced by the writer: the last tick (t = 0.99 s) waited for the first frame delivered
    # after it (capture + 33 ms latency), which the writer wrote about 1 s after its first.
    t = read_openface(live).timestamp
    needed = int(np.argmax(t - t[0] + 0.033 > 0.99))
    assert returned >= json.loads((tmp_path / "written.json").read_text())[needed]
    # The controller saw the live face (all but the ticks before the first frame's delivery).
    assert EpisodeLog.load(out / "logs" / "qp_psdapf.npz").face_valid.mean() > 0.9


def test_compare_follow_needs_a_face_csv(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = ["--no-figures", "--out", str(tmp_path / "o")]
    assert main(["compare", "--scenario", "head_turn", "--follow", *out]) == 2
    assert "--follow" in capsys.readouterr().err
    assert main(["compare", "--scenario", "replay", "--follow", "--face-csv", "x", *out]) == 2


def test_compare_follow_pid_ends_the_recording_with_the_writer(
    tmp_path: Path, head_test_csv: Path
) -> None:
    live = tmp_path / "live.csv"
    out = tmp_path / "out"
    writer = start_writer(tmp_path, head_test_csv, live)
    recording = ROWS / RATE  # [s]
    argv = ["compare", "--scenario", "head_turn", "--methods", "qp_psdapf"]
    argv += ["--duration", str(recording + 1.0), "--face-csv", str(live), "--follow"]
    argv += ["--follow-pid", str(writer.pid), "--follow-stall", "0.5"]
    argv += ["--no-figures", "--out", str(out)]
    try:
        assert main(argv) == 0
    finally:
        writer.wait(timeout=30)
    options = json.loads((out / "run.json").read_text())["options"]
    assert options["follow_pid"] == writer.pid
    assert options["follow_stall"] == 0.5
    log = EpisodeLog.load(out / "logs" / "qp_psdapf.npz")
    # After the recording ended the face is lost (the worst case), never the last frame held.
    after = log.t > recording + 0.2
    assert after.any() and not log.face_valid[after].any()
    assert log.face_valid[(log.t > 0.2) & (log.t < recording - 0.2)].mean() > 0.9


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--follow-pid", "123"], "--follow-pid and --follow-stall are read with --follow only"),
        (["--follow-stall", "0.5"], "--follow-pid and --follow-stall are read with --follow only"),
        (["--follow", "--face-csv", "x", "--follow-pid", "0"], "process id"),
        (["--follow", "--face-csv", "x", "--follow-stall", "0"], "--follow-stall"),
    ],
)
def test_follow_options_are_checked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    argv = ["compare", "--scenario", "head_turn", *extra, "--no-figures"]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
