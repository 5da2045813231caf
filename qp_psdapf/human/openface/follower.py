"""Follow an OpenFace CSV while OpenFace writes it: frames as their rows arrive.

OpenFace's ``FeatureExtraction`` writes its CSV a row per frame as it goes, and gives
no end marker. :class:`OpenFaceFollower` reads such a file like ``tail -f``: it polls
the open file every ``poll`` seconds and yields each row's frame once its line is
complete, parsed and checked as :func:`~qp_psdapf.human.openface.read_openface` does
(:class:`~qp_psdapf.human.openface.rows.RowParser`: a finished well-formed file gives
exactly the reader's frames; a row the reader would refuse gives an invalid frame).

What it does with a file in the making:

- **not there yet**: it waits up to ``wait_for_file`` seconds for the file to appear,
  then raises :class:`~qp_psdapf.core.exceptions.InputFileError` ("no such file");
- **a partial line** (the header or a row in pieces, chunks of any size): buffered
  until its newline arrives; never an error while the writer is alive;
- **truncated or replaced** (the size drops below what was read, or the path names
  another file): :class:`~qp_psdapf.core.exceptions.InputFileError`. A restart is not
  followed silently: the new run's timestamps start again, which a consumer would
  take for time going backwards. Follow the new file with a new follower. (A file
  deleted while followed is read on through the open descriptor.)
- **stalled**: no new byte for ``stall_timeout`` seconds while the writer has not
  finished raises :class:`WriterStalledError` from the iteration (again after each
  further ``stall_timeout`` of silence). A stall is a lost face: the caller treats
  the face as invalid, the worst case. The follower keeps its place, so iterating
  again resumes where it stopped;
- **finished**: the iteration ends. The rule, since OpenFace writes no end marker:
  the writer is finished when the process ``writer_pid`` is no longer running
  (checked whenever a poll brings nothing new; the file is then read to its end),
  or, without ``writer_pid`` but with ``end_after``, when no byte arrived for
  ``end_after`` seconds and the last line is complete (a writer does not stop
  mid-line). With neither, it never
  finishes on its own: every silence is a stall. A last line without its newline
  when the writer has finished is parsed as a row (an invalid frame, "truncated
  last row", when its fields are short); a writer that finishes without a complete
  header is an :class:`~qp_psdapf.core.exceptions.InputFileError`.

Timing: a frame is yielded at most one ``poll`` (plus the parse, well under a
millisecond a row) after its line is complete in the file; the 30 Hz test measures it.
"""

from __future__ import annotations

import math
import os
import stat
import time
import weakref
from collections import deque
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType

from ...core.exceptions import ConfigError, InputFileError, QpPsdapfError
from .frame import OpenFaceFrame
from .rows import Line, RowParser
from .validity import DEFAULT_MIN_CONFIDENCE

#: Seconds between polls of the file unless told otherwise [s].
DEFAULT_POLL = 0.005
#: Silence after which a writer that has not finished counts as stalled [s].
DEFAULT_STALL_TIMEOUT = 1.0
#: How long to wait for the file to be created [s].
DEFAULT_WAIT_FOR_FILE = 10.0

_READ_SIZE = 1 << 20


class WriterStalledError(QpPsdapfError, TimeoutError):
    """The writer of a followed file went silent before finishing: treat the face as lost.

    Attributes:
        path: The followed file.
        idle: Seconds since its last new byte [s].
        frames: Frames yielded before the stall.
        reason: The bare description.
    """

    def __init__(self, path: Path, idle: float, frames: int) -> None:
        self.path = path
        self.idle = idle
        self.frames = frames
        self.reason = f"no new data for {idle:.2f} s and the writer has not finished"
        super().__init__(f"{path}: {self.reason}")


def process_running(pid: int) -> bool:
    """Whether process ``pid`` is running (a zombie, exited but not reaped, is not).

    Args:
        pid: The process id.

    Returns:
        ``False`` once the process has exited.
    """
    try:
        os.kill(pid, 0)  # signal 0: an existence check, nothing is sent
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process, running
    try:
        status = Path(f"/proc/{pid}/stat").read_text(encoding="ascii", errors="replace")
    except OSError:
        return True  # no /proc (not Linux): kill's answer stands
    return status.rpartition(")")[2].split()[:1] not in (["Z"], ["X"])


class OpenFaceFollower:
    """An OpenFace CSV read while it is written: iterate for its frames as rows arrive.

    The rules (a partial line, truncation, stall, finish) are those of
    :mod:`qp_psdapf.human.openface.follower`. Iterating blocks until the next frame;
    :meth:`read_available` takes what has arrived without waiting. Close it (or use it
    as a context manager) to release the file early; it is closed once finished.

    Args:
        path: The CSV OpenFace writes.
        face_id: The face to follow; ``None`` follows the first face seen.
        min_confidence: Confidence below which a frame counts as face lost [-].
        poll: Seconds between polls of the file [s] (> 0).
        stall_timeout: Silence after which an unfinished writer counts as stalled [s] (> 0).
        wait_for_file: How long to wait for the file to be created [s] (>= 0).
        end_after: Silence after which the writer counts as finished, when the last
            line is complete [s] (> 0); ``None``: silence alone never finishes it.
            Not used when ``writer_pid`` is given.
        writer_pid: The writing process: finished once it has exited.

    Raises:
        ConfigError: A timing is out of range, or ``min_confidence`` outside [0, 1].
    """

    def __init__(
        self,
        path: str | Path,
        *,
        face_id: int | None = None,
        min_confidence: float = DEFAULT_MIN_CONFIDENCE,
        poll: float = DEFAULT_POLL,
        stall_timeout: float = DEFAULT_STALL_TIMEOUT,
        wait_for_file: float = DEFAULT_WAIT_FOR_FILE,
        end_after: float | None = None,
        writer_pid: int | None = None,
    ) -> None:
        for name, value, low in (
            ("poll", poll, 0.0),
            ("stall_timeout", stall_timeout, 0.0),
            ("end_after", math.inf if end_after is None else end_after, 0.0),
        ):
            if not value > low:
                raise ConfigError(f"OpenFaceFollower: {name} must be > 0 s, got {value!r}")
        if not (math.isfinite(wait_for_file) and wait_for_file >= 0.0):
            raise ConfigError(f"wait_for_file must be >= 0 s, got {wait_for_file!r}")
        if not 0.0 <= min_confidence <= 1.0:
            raise ConfigError(f"min_confidence must be in [0, 1], got {min_confidence!r}")
        if writer_pid is not None and writer_pid <= 0:
            raise ConfigError(f"writer_pid must be a process id > 0, got {writer_pid!r}")
        self.path = Path(path)
        self.face_id = face_id
        self.min_confidence = float(min_confidence)
        self.poll = float(poll)
        self.stall_timeout = float(stall_timeout)
        self.wait_for_file = float(wait_for_file)
        self.end_after = end_after
        self.writer_pid = writer_pid
        self.frames_read = 0
        self._fd: int | None = None
        self._identity: tuple[int, int] | None = None
        self._closer: weakref.finalize[..., OpenFaceFollower] | None = None
        self._offset = 0
        self._buffer = b""
        self._lineno = 0
        self._parser: RowParser | None = None
        self._ready: deque[OpenFaceFrame] = deque()
        self._finished = False
        self._started: float | None = None
        self._last_data = math.nan  # clock of the last new byte
        self._quiet_since = math.nan  # start of the silence a stall is counted from

    @property
    def finished(self) -> bool:
        """Whether the writer has finished (every frame is then read), or the follower closed."""
        return self._finished

    @property
    def idle(self) -> float:
        """Seconds since the last new byte (since the file appeared, before any) [s]."""
        return 0.0 if math.isnan(self._last_data) else time.monotonic() - self._last_data

    def __iter__(self) -> Iterator[OpenFaceFrame]:
        """The frames, each once and in order, as they arrive (blocking).

        Raises:
            InputFileError: No file after ``wait_for_file``; a header the reader
                refuses; the file truncated or replaced.
            WriterStalledError: The writer went silent (iterate again to resume).
        """
        while True:
            while self._ready:
                self.frames_read += 1
                yield self._ready.popleft()
            if self._finished:
                return
            self._wait()

    def read_available(self) -> list[OpenFaceFrame]:
        """The frames that have arrived, without waiting (empty when none; never a stall).

        Raises:
            InputFileError: As :meth:`__iter__`.
        """
        if not self._finished and not self._read():
            self._check_end()
        out = list(self._ready)
        self._ready.clear()
        self.frames_read += len(out)
        return out

    def close(self) -> None:
        """Release the file; the follower reads nothing more (:attr:`finished` is then true)."""
        if self._closer is not None:
            self._closer()
        self._fd = None
        self._finished = True

    def __enter__(self) -> OpenFaceFollower:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def _wait(self) -> None:
        """Poll until a frame is ready or the writer finished; raise on a stall."""
        while not self._ready and not self._finished:
            if self._read():
                continue
            if self._check_end():
                return
            if self._fd is not None:
                now = time.monotonic()
                if now - self._quiet_since >= self.stall_timeout:
                    self._quiet_since = now
                    raise WriterStalledError(self.path, now - self._last_data, self.frames_read)
            time.sleep(self.poll)

    def _read(self) -> bool:
        """Read what is new; whether any byte came (new frames go to the ready queue)."""
        fd = self._fd if self._fd is not None else self._open()
        if fd is None:
            return False
        chunks = []
        while data := os.read(fd, _READ_SIZE):
            chunks.append(data)
        if not chunks:
            self._check_same_file(fd)
            return False
        self._last_data = self._quiet_since = time.monotonic()
        data = b"".join(chunks)
        self._offset += len(data)
        buffer = self._buffer + data
        cut = buffer.rfind(b"\n")
        if cut < 0:
            self._buffer = buffer
            return True
        self._buffer = buffer[cut + 1 :]
        self._lines(buffer[:cut].split(b"\n"))
        return True

    def _lines(self, raw: list[bytes], truncated_last: bool = False) -> None:
        """Parse complete lines (the header first) into the ready queue."""
        lines: list[Line] = []
        for data in raw:
            self._lineno += 1
            if self._parser is None:
                self._parser = RowParser(
                    self.path,
                    data.removesuffix(b"\r"),
                    face_id=self.face_id,
                    min_confidence=self.min_confidence,
                )
            else:
                lines.append((self._lineno, data))
        if self._parser is not None and lines:
            self._ready.extend(self._parser.frames(lines, truncated_last=truncated_last))

    def _open(self) -> int | None:
        """Open the file once it exists: its descriptor, ``None`` while it does not."""
        now = time.monotonic()
        if self._started is None:
            self._started = now
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except FileNotFoundError:
            if now - self._started >= self.wait_for_file:
                raise InputFileError(
                    self.path,
                    f"no such file: waited {self.wait_for_file:g} s for the writer to create it",
                ) from None
            return None
        except OSError as error:
            raise InputFileError(self.path, f"cannot read: {error.strerror or error}") from None
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            os.close(fd)
            raise InputFileError(self.path, "is a directory, not an OpenFace CSV file")
        self._fd = fd
        self._closer = weakref.finalize(self, os.close, fd)
        self._identity = (info.st_dev, info.st_ino)
        self._last_data = self._quiet_since = now
        return fd

    def _check_same_file(self, fd: int) -> None:
        """Raise if the file was truncated below what was read, or replaced."""
        size = os.fstat(fd).st_size
        if size < self._offset:
            self._fail(f"the file shrank from {self._offset} to {size} bytes while followed")
        try:
            info = os.stat(self.path)
        except FileNotFoundError:
            return  # deleted: the writer may still write through its descriptor
        if (info.st_dev, info.st_ino) != self._identity:
            self._fail("the file was replaced by another while followed")

    def _fail(self, what: str) -> None:
        self.close()
        self._finished = True
        raise InputFileError(
            self.path, f"{what} (OpenFace restarted?): follow the new file with a new follower"
        )

    def _check_end(self) -> bool:
        """After a poll that brought nothing: whether the writer has finished (then finish)."""
        if self._fd is None:
            return False
        if self.writer_pid is not None:
            done = not process_running(self.writer_pid)
            if done:
                self._read()  # what it wrote just before it exited
        else:
            done = (
                self.end_after is not None
                and not self._buffer
                and time.monotonic() - self._last_data >= self.end_after
            )
        if not done:
            return False
        if self._parser is None:
            self._finished = True
            self.close()
            raise InputFileError(
                self.path, "the writer finished without writing a complete header", line=1
            )
        if self._buffer:
            self._lines([self._buffer], truncated_last=True)
            self._buffer = b""
        self._finished = True
        self.close()
        return True


__all__ = [
    "DEFAULT_POLL",
    "DEFAULT_STALL_TIMEOUT",
    "DEFAULT_WAIT_FOR_FILE",
    "OpenFaceFollower",
    "WriterStalledError",
    "process_running",
]
