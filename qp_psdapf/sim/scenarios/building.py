"""What every scenario builds its episode from: its reaches, its face stream, its spec."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ...human import OpenFaceFollower, read_openface
from ...robot import READY_QPOS
from ..face import FollowedFace, ReplayedFace, SyntheticFace
from ..person import MinimumJerkReach, Person
from ..runner import EpisodeSpec
from .options import ScenarioOptions

FloatArray = npt.NDArray[np.float64]


def reach_at_speed(
    start: float, origin: FloatArray, target: FloatArray, speed: float
) -> MinimumJerkReach:
    r"""A scripted reach from ``origin`` to ``target`` at a peak speed.

    Args:
        start: Start of the movement [s].
        origin: Hand centre at the start [m], shape (3,).
        target: Hand centre at the end [m], shape (3,).
        speed: Peak speed :math:`v_{peak}` [m/s] (> 0): the movement time is
            :math:`T = 1.875\,A / v_{peak}` for amplitude :math:`A`, at least 0.25 s.

    Returns:
        The reach (its target absolute).
    """
    amplitude = float(np.linalg.norm(np.asarray(target) - np.asarray(origin)))
    duration = max(0.25, 1.875 * amplitude / speed)
    return MinimumJerkReach(start, duration, tuple(float(v) for v in target))


def face_stream(
    person: Person, seed: int, options: ScenarioOptions, dropout_rate: float = 0.0
) -> FollowedFace | ReplayedFace | SyntheticFace:
    """The face the robot sees: ``--face-csv`` replayed (or followed), else synthesised.

    ``--face-csv`` with ``--follow`` is followed while OpenFace writes it
    (:class:`FollowedFace`); without, read whole and replayed.

    Args:
        person: The person whose face is synthesised.
        seed: The episode's seed (the face's noise is drawn from it).
        options: The scenario's options (``face_csv``, ``follow``).
        dropout_rate: Rate of face-lost episodes of a synthetic face [1/s].

    Returns:
        The face source.
    """
    if options.face_csv is not None and options.follow:
        return FollowedFace(
            OpenFaceFollower(
                options.face_csv,
                writer_pid=options.follow_pid,
                stall_timeout=options.follow_stall,
            )
        )
    if options.face_csv is not None:
        return ReplayedFace(read_openface(options.face_csv))
    return SyntheticFace(person, rng=np.random.default_rng([seed, 2]), dropout_rate=dropout_rate)


def episode_spec(
    name: str,
    seed: int,
    person: object,
    face: object,
    goals: tuple[tuple[float, ...], ...],
    duration: float,
    meta: dict[str, object] | None = None,
) -> EpisodeSpec:
    """A scenario's episode, from the ready pose.

    Args:
        name: The scenario's name.
        seed: The episode's seed.
        person: The person.
        face: The face source.
        goals: The gripper's successive goals [m].
        duration: Episode length [s].
        meta: Extra metadata recorded in the log.

    Returns:
        The episode.
    """
    return EpisodeSpec(
        scenario=name,
        seed=int(seed),
        person=person,
        face=face,
        goals=tuple(np.array(g, dtype=float) for g in goals),
        duration=float(duration),
        q0=np.array(READY_QPOS),
        meta=meta,
    )


__all__ = ["episode_spec", "face_stream", "reach_at_speed"]
