"""The default Monte Carlo backend: a pool of local worker processes.

With one job the episodes run in the calling process, one after another (no pool,
nothing to pickle). With more, a :class:`~concurrent.futures.ProcessPoolExecutor`
of ``jobs`` processes runs them; its workers ignore Ctrl-C (the terminal sends it
to the whole process group) and leave it to the parent, which cancels: the queued
episodes are dropped and the running workers are terminated, so a run stops at
once instead of waiting for the episodes in flight.
"""

from __future__ import annotations

import signal
from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing.process import BaseProcess

from ..core.exceptions import ConfigError
from .backend import EpisodeBackend, EpisodeRows
from .episodes import EpisodeTask, run_episode_task

__all__ = ["ProcessBackend"]

#: How long :meth:`ProcessBackend.completed` waits between checks [s] (Ctrl-C latency).
POLL_PERIOD = 0.5


def _ignore_interrupts() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessBackend(EpisodeBackend):
    """Episodes on ``jobs`` local processes (in this process when ``jobs`` is 1).

    Args:
        jobs: Worker processes.

    Raises:
        ConfigError: ``jobs`` below 1.
    """

    name = "process"

    def __init__(self, jobs: int) -> None:
        if jobs < 1:
            raise ConfigError(f"--jobs must be >= 1, got {jobs}")
        self.jobs = jobs
        self._queued: deque[EpisodeTask] = deque()
        self._pending: set[Future[EpisodeRows]] = set()
        self._pool: ProcessPoolExecutor | None = None

    def submit(self, tasks: Sequence[EpisodeTask]) -> None:
        """Queue episodes (started at once on the pool; in :meth:`completed` with one job)."""
        if self.jobs == 1:
            self._queued.extend(tasks)
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.jobs, initializer=_ignore_interrupts)
        self._pending.update(self._pool.submit(run_episode_task, task) for task in tasks)

    def completed(self) -> Iterator[EpisodeRows]:
        """Each episode's rows as it finishes (an episode's error is raised here)."""
        while self._queued:
            yield run_episode_task(self._queued.popleft())
        while self._pending:
            done, self._pending = wait(
                self._pending, timeout=POLL_PERIOD, return_when=FIRST_COMPLETED
            )
            for future in done:
                yield future.result()

    def cancel(self) -> None:
        """Drop the queued episodes and terminate the workers running the others."""
        self._queued.clear()
        for future in self._pending:
            future.cancel()
        self._pending = set()
        if self._pool is None:
            return
        workers = self._workers()
        self._pool.shutdown(wait=False, cancel_futures=True)
        for worker in workers:
            worker.terminate()
        for worker in workers:
            worker.join(timeout=1.0)

    def close(self) -> None:
        """Shut the pool down (waiting for it, after :meth:`cancel` a matter of ms)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def _workers(self) -> list[BaseProcess]:
        """The pool's live worker processes.

        ``ProcessPoolExecutor`` has no public way to stop a running task before
        Python 3.14 (``terminate_workers``); its ``_processes`` map is the one handle.
        """
        processes = getattr(self._pool, "_processes", None) or {}
        return [p for p in list(processes.values()) if p.is_alive()]
