"""Exceptions raised by qp-psdapf.

Every error the library raises on purpose derives from :class:`QpPsdapfError`,
so a caller can catch the whole family with one ``except`` clause. The
controller's control tick never raises: faults inside the loop are reported in
the command it returns (see :mod:`qp_psdapf.qp.controller`).
"""

from __future__ import annotations

from pathlib import Path


class QpPsdapfError(Exception):
    """Root of every exception raised by qp-psdapf."""


class RobotModelError(QpPsdapfError):
    """The TIAGo model cannot be found, read or built."""


class RobotDataNotFound(RobotModelError):
    """The ``example-robot-data`` package or the TIAGo URDF it ships is missing."""


class SceneError(QpPsdapfError):
    """A scene cannot be found or does not compile."""


class ConfigError(QpPsdapfError, ValueError):
    """A configuration value is out of range or inconsistent."""


class DataError(QpPsdapfError, ValueError):
    """Values handed to a function are malformed: shapes, non-finite numbers, no data."""


class UnknownNameError(QpPsdapfError, KeyError):
    """A name (a column, an action unit, a body) is not among the known ones."""


class NotSerialisableError(QpPsdapfError, TypeError):
    """A value cannot be written to JSON."""


class MissingDependencyError(QpPsdapfError, ImportError):
    """An optional dependency (matplotlib for the figures, say) is not installed."""


class ObservationError(QpPsdapfError, ValueError):
    """An observation given to a controller is malformed (shape, NaN, time)."""


class InputFileError(QpPsdapfError, ValueError):
    """A file from outside is malformed.

    The message names the file and, when known, the 1-based line and column,
    in the ``file:line:column: message`` form editors and terminals link to.

    Attributes:
        path: The offending file.
        line: 1-based line number, or ``None`` when the problem is file-wide.
        column: 1-based column (field) number, or ``None``.
        reason: The bare description of the problem.
    """

    def __init__(
        self,
        path: str | Path,
        reason: str,
        line: int | None = None,
        column: int | str | None = None,
    ) -> None:
        self.path = Path(path)
        self.line = line
        self.column = column
        self.reason = reason
        where = str(self.path)
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        super().__init__(f"{where}: {reason}")


class SolverError(QpPsdapfError):
    """A QP back end is unknown or unusable (raised at construction, not in the loop)."""
