"""What runs a Monte Carlo run's episodes: the interface every executor implements.

A backend takes :class:`~qp_psdapf.analysis.episodes.EpisodeTask` values
(:meth:`EpisodeBackend.submit`), hands back each episode's rows as it finishes, in
whatever order they finish (:meth:`EpisodeBackend.completed`), and stops promptly
when asked (:meth:`EpisodeBackend.cancel`). Used as a context manager it cancels
what is left when the ``with`` block ends on an error or a Ctrl-C, then releases
what it holds (:meth:`EpisodeBackend.close`).

The backends: :class:`~qp_psdapf.analysis.process_backend.ProcessBackend` (a local
process pool, the default) and :class:`~qp_psdapf.analysis.ray_backend.RayBackend`
(Ray tasks, on a local Ray or an existing cluster; ``pip install 'qp-psdapf[cluster]'``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator, Sequence
from types import TracebackType
from typing import Any

from .episodes import EpisodeTask

__all__ = ["BACKENDS", "EpisodeBackend", "EpisodeRows"]

#: The backends' names, as ``run_montecarlo(backend=...)`` and ``--backend`` take them.
BACKENDS = ("process", "ray")

EpisodeRows = list[dict[str, Any]]
"""One finished episode: its metrics rows, one per method."""


class EpisodeBackend(ABC):
    """Runs episodes somewhere and hands back their rows as they finish."""

    #: The backend's name (one of :data:`BACKENDS`).
    name: str = ""

    @abstractmethod
    def submit(self, tasks: Sequence[EpisodeTask]) -> None:
        """Queue episodes to run.

        Args:
            tasks: The episodes, in the order they should preferably start.
        """

    @abstractmethod
    def completed(self) -> Iterator[EpisodeRows]:
        """Each submitted episode's rows, as it finishes, until every one has.

        Yields:
            One finished episode's rows (in completion order, not submission order).
        """

    @abstractmethod
    def cancel(self) -> None:
        """Stop: drop the episodes not started, stop the running ones, within a second."""

    def close(self) -> None:  # noqa: B027 (a no-op unless the backend holds something)
        """Release what the backend holds (workers, a connection); idempotent."""

    def __enter__(self) -> EpisodeBackend:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        try:
            if kind is not None:
                self.cancel()
        finally:
            self.close()
