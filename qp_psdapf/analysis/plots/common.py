"""What every figure shares: its size, the method colours, the canvas and the titles.

matplotlib is an optional dependency (``pip install "qp-psdapf[experiments]"``),
imported only inside :func:`new_figure`, which draws on a standalone
:class:`matplotlib.figure.Figure` with the Agg canvas: no pyplot, no global
backend switch, no window, safe in worker processes. Every figure is
1600 × 1000 px and is written atomically (a temporary file in the target folder,
then ``os.replace``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ...core.atomic import atomic_open
from ...core.exceptions import DataError, MissingDependencyError
from ...sim.log import EpisodeLog
from ..metrics.progress import goal_phases

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DPI",
    "FIGURE_SIZE",
    "HAND_COLOUR",
    "INSTALL_HINT",
    "METHOD_COLOURS",
    "FloatArray",
    "join_unique",
    "log_colours",
    "log_method",
    "method_colour",
    "new_figure",
    "phase_goals",
    "require_logs",
    "require_rows",
    "save_figure",
    "scenario_and_seed",
]

FloatArray = npt.NDArray[np.float64]

FIGURE_SIZE = (16.0, 10.0)
"""Figure size [in]; at :data:`DPI` it is 1600 × 1000 px."""

DPI = 100
"""Resolution of the PNG files [px/in]."""

HAND_COLOUR = "tab:green"
"""The human hand, as in the paper's figures."""

METHOD_COLOURS: Mapping[str, str] = {
    "qp_psdapf": "tab:blue",
    "psdapf": "tab:purple",
    "sdapf": "tab:orange",
    "apf": "tab:gray",
    "mink_ca": "tab:red",
    "mink_ca_margin": "tab:pink",
}
"""Colour of each method's gripper (never green, the hand's colour)."""

_SPARE_COLOURS = ("tab:brown", "tab:olive", "tab:cyan", "black")

INSTALL_HINT = (
    "qp_psdapf.analysis.plots needs matplotlib, an optional dependency: "
    'pip install "qp-psdapf[experiments]"'
)
"""The message of the :class:`MissingDependencyError` raised without matplotlib."""

_STYLE: Any = {"font.size": 11, "axes.titlesize": 13, "legend.fontsize": 10}


@contextmanager
def new_figure(path: str | Path) -> Iterator[Figure]:
    """A standalone figure on the Agg canvas, written to ``path`` when the block ends.

    Args:
        path: The PNG file to write.

    Yields:
        The figure, :data:`FIGURE_SIZE` at :data:`DPI`, constrained layout.

    Raises:
        MissingDependencyError: matplotlib is not installed (an ImportError; the
            message says how to get it).
    """
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise MissingDependencyError(INSTALL_HINT) from error
    with matplotlib.rc_context(_STYLE):
        figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, layout="constrained")
        FigureCanvasAgg(figure)
        yield figure
        save_figure(figure, path)


def save_figure(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` as a PNG at ``path``, atomically; returns ``path``."""
    path = Path(path)
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format="png", dpi=DPI)
    return path


def method_colour(method: str, index: int = 0) -> str:
    """The colour of a method: :data:`METHOD_COLOURS`, else a spare colour by ``index``."""
    return METHOD_COLOURS.get(method, _SPARE_COLOURS[index % len(_SPARE_COLOURS)])


def log_method(log: EpisodeLog) -> str:
    """The method of an episode (``meta["method"]``, ``?`` when missing)."""
    return str(log.meta.get("method", "?"))


def log_colours(logs: Sequence[EpisodeLog]) -> list[str]:
    """The colour of each episode's method, in order."""
    return [method_colour(log_method(log), i) for i, log in enumerate(logs)]


def join_unique(values: Sequence[Any]) -> str:
    """The distinct values as text, in order of first appearance, comma-separated."""
    unique = list(dict.fromkeys(str(v) for v in values))
    return ", ".join(unique) if unique else "?"


def scenario_and_seed(logs: Sequence[EpisodeLog]) -> str:
    """``scenario X, seed N`` of the logs (several values joined), for titles."""
    scenarios = join_unique([log.meta.get("scenario", "?") for log in logs])
    seeds = join_unique([log.meta.get("seed", "?") for log in logs])
    return f"scenario {scenarios}, seed {seeds}"


def require_logs(logs: Sequence[EpisodeLog]) -> None:
    """Check there is an episode to plot.

    Raises:
        DataError: ``logs`` is empty (a ValueError).
    """
    if not logs:
        raise DataError("no episode log to plot")


def require_rows(rows: Sequence[Mapping[str, Any]], what: str) -> None:
    """Check there is a row to plot.

    Args:
        rows: The records to plot.
        what: What a row is, for the message (``"metrics row"``).

    Raises:
        DataError: ``rows`` is empty (a ValueError).
    """
    if not rows:
        raise DataError(f"no {what} to plot")


def phase_goals(log: EpisodeLog) -> FloatArray:
    """The goal of each phase of an episode, in order [m], shape (P, 3)."""
    goal = np.asarray(log.goal, dtype=float)
    if len(goal) == 0:
        return np.zeros((0, 3))
    phases = goal_phases(goal)
    first = np.flatnonzero(np.r_[True, np.diff(phases) > 0])
    return np.asarray(goal[first])
