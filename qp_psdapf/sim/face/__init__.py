r"""The robot's camera view of the person's face, as OpenFace would report it.

A :class:`FaceSource` delivers :class:`~qp_psdapf.human.OpenFaceFrame` values on
the simulation clock: :meth:`FaceSource.frames` returns the frames *delivered*
in ``(t_from, t_to]``, in order, each with its *capture* time as ``.t``
(delivery = capture + latency), exactly what a live OpenFace pipeline hands the
controller.

:class:`SyntheticFace` synthesises frames from a :class:`~qp_psdapf.sim.person.Person`:
frame :math:`k` captured at :math:`k/r` (30 Hz) and delivered one latency
(0.033 s) later; action units from the true expression's profile
(:data:`AU_PROFILES`) plus noise; the true gaze and head pose plus noise; the
head's translation from a level camera at TIAGo's head; Poisson face-lost
episodes; every draw deterministic per frame. The model, in full:
:mod:`qp_psdapf.sim.face.synthetic`.

:class:`ReplayedFace` plays an :class:`~qp_psdapf.human.OpenFaceTrack` (e.g. a
``--face-csv`` file) on the simulation clock, and :func:`face_truth` gives a
replayed face's "true" expression and attention per time, taken from
:meth:`~qp_psdapf.human.HumanStateEstimator.estimate` — for a real recording the
estimate is the only truth there is.

:class:`FollowedFace` (``--face-csv FILE --follow``) plays a CSV that OpenFace is
still writing, through an :class:`~qp_psdapf.human.OpenFaceFollower`: placed on the
clock as a replay by the frames' timestamps, the episode waiting for rows that have
not arrived (live, real-time paced), the face lost when the writer stalls or ends.

Modules (under ``qp_psdapf.sim.face``): ``source`` (:class:`FaceSource`, the
rate, the latency), ``profiles`` (:data:`AU_PROFILES`), ``synthetic``
(:class:`SyntheticFace`), ``replayed`` (:class:`ReplayedFace`), ``followed``
(:class:`FollowedFace`) and ``truth`` (:class:`FaceTruth`, :func:`face_truth`).
"""

from __future__ import annotations

from .followed import FollowedFace
from .profiles import AU_PROFILES
from .replayed import ReplayedFace
from .source import DEFAULT_LATENCY, DEFAULT_RATE, FaceSource
from .synthetic import DEFAULT_CAMERA_POSITION, LOST_REASON, SyntheticFace
from .truth import FaceTruth, TruthSample, face_truth

__all__ = [
    "AU_PROFILES",
    "DEFAULT_CAMERA_POSITION",
    "DEFAULT_LATENCY",
    "DEFAULT_RATE",
    "LOST_REASON",
    "FaceSource",
    "FaceTruth",
    "FollowedFace",
    "ReplayedFace",
    "SyntheticFace",
    "TruthSample",
    "face_truth",
]
