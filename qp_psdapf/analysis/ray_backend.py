"""A Monte Carlo backend on Ray: each episode a Ray task, locally or on a cluster.

Ray is an optional dependency (``pip install 'qp-psdapf[cluster]'``), imported only
when a :class:`RayBackend` is made. Without an address the backend starts a private
local Ray of ``jobs`` CPUs (no dashboard, the workers' output kept from the
terminal) and shuts it down when closed; with one (``auto``, ``HOST:PORT``,
``ray://HOST:10001``) it connects to that cluster, whose workers must have
``qp-psdapf`` installed, and only disconnects. A Ray already initialised in this
process (by the caller) is used as it is and left running.

Cancelling force-cancels every task not finished (``ray.cancel(force=True)``
kills the workers running them), so a Ctrl-C stops the run within a second or two.
"""

from __future__ import annotations

import logging
import socket
import subprocess
from collections.abc import Iterator, Sequence
from typing import Any

from ..core.exceptions import ConfigError, MissingDependencyError
from .backend import EpisodeBackend, EpisodeRows
from .episodes import EpisodeTask, run_episode_task

__all__ = ["RayBackend", "check_reachable", "import_ray"]

#: How long :meth:`RayBackend.completed` waits between checks [s]: ``ray.wait`` sees
#: a Ctrl-C only when it returns, and shutting the local Ray down takes ~1.4 s more.
POLL_PERIOD = 0.1

#: The local Ray's object store [bytes]: an episode's rows are a few kB, and a
#: small store needs no large ``/dev/shm`` (containers, CI).
OBJECT_STORE_BYTES = 128 * 1024**2

#: How long to try to reach a cluster's address before calling it unreachable [s] (Ray's
#: own client waits a minute or more on an address where nothing answers).
CONNECT_TIMEOUT = 5.0

#: What a missing Ray says.
INSTALL_HINT = "the ray backend needs Ray: pip install 'qp-psdapf[cluster]'"


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Fail fast on a cluster address where nothing listens (``auto`` is Ray's to find).

    Args:
        address: ``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``.
        timeout: How long to wait for the connection [s].

    Raises:
        ConfigError: ``address`` is not of those forms, or no one answers there.
    """
    if address == "auto":
        return
    where = address.removeprefix("ray://")
    host, _, port = where.rpartition(":")
    if not host or not port.isdigit():
        raise ConfigError(
            f"--address {address}: expected auto, HOST:PORT or ray://HOST:PORT (a Ray cluster's)"
        )
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ConfigError(
            f"cannot reach the Ray cluster at {address} ({reason}): is it running? "
            "(`ray start --head` prints its address)"
        ) from None


def import_ray() -> Any:
    """The ``ray`` module.

    Raises:
        MissingDependencyError: Ray is not installed (with the command that installs it).
    """
    try:
        import ray
    except ImportError as error:
        raise MissingDependencyError(INSTALL_HINT) from error
    return ray


class RayBackend(EpisodeBackend):
    """Episodes as Ray tasks, one CPU each.

    Args:
        jobs: CPUs of the local Ray it starts (default: the machine's); ignored when
            connecting to a cluster or using a Ray this process already runs.
        address: An existing cluster's address; ``None`` starts a local Ray.

    Raises:
        MissingDependencyError: Ray is not installed.
        ConfigError: ``jobs`` below 1, or Ray cannot start or reach the cluster.
    """

    name = "ray"

    def __init__(self, jobs: int | None = None, address: str | None = None) -> None:
        if jobs is not None and jobs < 1:
            raise ConfigError(f"--jobs must be >= 1, got {jobs}")
        self._ray = import_ray()
        self._started = False
        self._local = address is None
        self._pending: list[Any] = []
        if not self._ray.is_initialized():
            if address is not None:
                check_reachable(address)
            self._init(jobs, address)
        self._remote = self._ray.remote(num_cpus=1, max_retries=0)(run_episode_task)

    def _init(self, jobs: int | None, address: str | None) -> None:
        """Start a local Ray, or connect to ``address``; ConfigError when it fails."""
        quiet: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,
            "logging_level": logging.ERROR,
            "configure_logging": True,
        }
        try:
            if address is None:
                self._ray.init(
                    address="local",
                    num_cpus=jobs,
                    object_store_memory=OBJECT_STORE_BYTES,
                    **quiet,
                )
            else:
                self._ray.init(address=address, **quiet)
        except (ConnectionError, RuntimeError, ValueError) as error:
            self._ray.shutdown()
            where = "a local Ray" if address is None else f"the Ray cluster at {address}"
            raise ConfigError(f"cannot start or reach {where}: {error}") from error
        except BaseException:  # a Ctrl-C while it starts: leave no Ray behind
            self._ray.shutdown()
            raise
        self._started = True

    def submit(self, tasks: Sequence[EpisodeTask]) -> None:
        """Submit one Ray task per episode (Ray schedules them on the free CPUs)."""
        self._pending.extend(self._remote.remote(task) for task in tasks)

    def completed(self) -> Iterator[EpisodeRows]:
        """Each episode's rows as it finishes; an episode's error is raised as itself."""
        ray = self._ray
        while self._pending:
            ready, self._pending = ray.wait(self._pending, num_returns=1, timeout=POLL_PERIOD)
            for ref in ready:
                try:
                    rows: EpisodeRows = ray.get(ref)
                except ray.exceptions.RayTaskError as error:
                    cause = getattr(error, "cause", None)
                    if isinstance(cause, Exception):
                        raise cause from error  # the worker's error, not Ray's wrapper
                    raise
                yield rows

    def cancel(self) -> None:
        """Force-cancel every task not finished (their workers are killed)."""
        pending, self._pending = self._pending, []
        for ref in pending:
            self._ray.cancel(ref, force=True)

    def close(self) -> None:
        """Shut the local Ray down, or disconnect from the cluster, if this backend began it."""
        if self._started:
            self._started = False
            if self._local:
                _stop_autoscaler_monitor(self._ray)
            self._ray.shutdown()


def _stop_autoscaler_monitor(ray: Any) -> None:
    """Kill the local Ray's autoscaler monitor, which ``ray.shutdown`` waits a second for.

    ``ray.shutdown`` stops the local Ray's processes one by one, each with SIGTERM
    and up to a second's grace; the monitor's SIGTERM handler reports to the GCS,
    stopped just before, and so uses the whole second (most of the shutdown, and of
    a Ctrl-C's 2 s). Nothing of the monitor matters to a private local Ray. Ray has
    no public handle on it: on a Ray without this internal, nothing is done.
    """
    try:
        node = ray._private.worker._global_node
        monitors = [] if node is None else node.all_processes.get("monitor", [])
        for info in monitors:
            info.process.kill()
            info.process.wait(timeout=1.0)
    except (AttributeError, OSError, subprocess.SubprocessError):
        return
