"""The ``replay`` scenario: a real face recording and a real hand trajectory.

The ``head_turn`` task, with a real OpenFace recording as the face
(``--face-csv``) and a real hand trajectory (``--hand-data``) as the hand; by
default the recordings of ``../shared/data`` (or ``$QP_PSDAPF_DATA``).
"""

from __future__ import annotations

import os
from pathlib import Path

from ...core.exceptions import ConfigError
from ...human import read_openface
from ..data import ReplayedPerson, read_hand_data, to_table_frame
from ..face import ReplayedFace, face_truth
from ..runner import EpisodeSpec
from .building import episode_spec
from .options import ScenarioOptions
from .paper import HEAD_TURN_GOALS


def shared_data() -> Path:
    """The shared data folder: ``$QP_PSDAPF_DATA``, else ``shared/data`` beside the checkout."""
    override = os.environ.get("QP_PSDAPF_DATA")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[3].parent / "shared" / "data"


def replay(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """A real face recording and a real hand trajectory, with the ``head_turn`` task."""
    options = options or ScenarioOptions()
    data = shared_data()
    face_csv = options.face_csv or data / "openface" / "facsvatar" / "head_test_openface2_full.csv"
    hand_file = options.hand_data or data / "hand_motion" / "kth_handovers"
    missing = [
        f"{flag} {path}"
        for path, flag in ((face_csv, "--face-csv"), (hand_file, "--hand-data"))
        if not Path(path).exists()
    ]
    if missing:
        raise ConfigError(
            "the replay scenario needs a face recording and a hand recording; absent: "
            + ", ".join(missing)
            + " (give the files, or point QP_PSDAPF_DATA at the shared data folder)"
        )
    track = read_openface(face_csv)
    trajectory = to_table_frame(read_hand_data(hand_file, index=options.hand_data_index))
    truth = face_truth(track)
    person = ReplayedPerson(trajectory, truth=truth)
    # As long as the longer recording (the face's head turns may come after the hand's
    # move), at least 5 s, at most 20 s.
    face_length = float(track.timestamp[-1] - track.timestamp[0]) if len(track) else 0.0
    duration = options.duration or min(20.0, max(person.duration, face_length, 5.0))
    face = ReplayedFace(track)
    return episode_spec(
        "replay",
        seed,
        person,
        face,
        HEAD_TURN_GOALS,
        duration,
        meta={"face_csv": str(face_csv), "hand_data": str(hand_file)},
    )


__all__ = ["replay", "shared_data"]
