r"""Read OpenFace FeatureExtraction CSV files into typed, validated tracks.

OpenFace 2.x writes one row per video frame (or per still image) with a header
of column names. Real files differ in ways this reader accepts:

- separators ``","``, ``", "`` or ``",  "`` (names and cells are stripped);
  ``\n`` or ``\r\n`` line ends; an optional UTF-8 byte-order mark;
- with or without ``face_id`` (OpenFace 2.0.0–2.0.2 have none);
- the full 700+ column output or reduced column sets (AUs only, or the
  26-column "clean" files some tools write);
- the OpenFace 1.x / early 2.0 header without ``gaze_angle_x/y``: the angles
  are then **derived from the two eyes' gaze vectors** the way OpenFace 2 computes
  them (``GazeAnalysis::GetGazeAngle``),

  .. math::

      \bar g = \tfrac12 (g_0 + g_1), \quad
      \theta_x = \operatorname{atan2}(\bar g_x, -\bar g_z), \quad
      \theta_y = \operatorname{atan2}(\bar g_y, -\bar g_z),

  and :attr:`OpenFaceTrack.gaze_angle_derived` says so. On the OpenFace 2.x
  files of the shared data set, which carry both, this formula reproduces the
  written angles to 5e-4 rad (their 3-decimal rounding).

Column groups are all-or-nothing: the 17 action-unit intensities
(:data:`AU_NAMES`), the gaze angles (or the six gaze-vector columns), the head
rotation ``pose_Rx/Ry/Rz`` and the head translation ``pose_Tx/Ty/Tz``. A group that
is absent gives ``None`` in the track; a group that is half there is an error.
``timestamp``, ``confidence`` and ``success`` are always required, and at least one
of the groups must be present.

Bad input, and what happens to it
---------------------------------
*File-fatal* (:class:`~qp_psdapf.core.exceptions.InputFileError` naming file, 1-based
line and column as ``index (name)``): the file cannot be read or is not UTF-8
text; an empty file or a header with empty or duplicate names; a missing
required column or a half-present group; a row whose field count differs from
the header's (a *truncated last row* included, unless
``drop_truncated_last_row=True``); a cell in a used column that is not a number;
a missing, non-finite or negative timestamp; timestamps that do not increase
(going backwards, or repeating — except in an image sequence, where every
timestamp is equal); ``success`` other than 0 or 1; a non-integer ``frame`` or
``face_id``; several faces without ``face_id=`` to choose one, or a chosen face
that is absent.

*Per-frame invalid* (the frame is kept with ``valid=False`` and a reason, as a
live stream would deliver it): ``success = 0`` (face not tracked); confidence
below ``min_confidence``; NaN, infinity or an empty cell in a measurement
(action units, gaze, head pose, confidence, success); a measurement outside
its physical range (AU intensity outside [0, 5], angle beyond :math:`\pm\pi`,
confidence outside [0, 1]).

Why timestamps going backwards are fatal here: OpenFace writes a file's
timestamps from the video's frame times, increasing by construction, so a step
back means spliced runs or a multi-face file read as one face; reordering or
dropping frames would hide that. A *live* stream can deliver a stale or
out-of-order frame, and there the estimators mark that one frame invalid
(:class:`~qp_psdapf.human.estimator.HumanStateEstimator`).

Columns the reader does not use (landmarks, shape parameters, AU presence) are
not parsed; a damaged cell there goes unnoticed unless it changes the field
count.

A file OpenFace is *still writing* is read by :class:`OpenFaceFollower`: frames as
their rows arrive, the same parsing and checks row by row (a row the reader would
refuse becomes an invalid frame there: a live stream cannot stop), a partial last
line waited for, a stalled writer (:class:`WriterStalledError`) told from a finished
one (:mod:`~.follower` has the rules).

Modules: :mod:`~.schema` (column names and groups, which a header has),
:mod:`~.columns` (a column's cells as numbers, the timestamp and integer checks),
:mod:`~.validity` (per-frame checks), :mod:`~.gaze` (angles from gaze vectors),
:mod:`~.frame` (:class:`OpenFaceFrame`), :mod:`~.track` (:class:`OpenFaceTrack`),
:mod:`~.reader` (:func:`read_openface`), :mod:`~.rows` (rows as they arrive),
:mod:`~.follower` (:class:`OpenFaceFollower`).
"""

from __future__ import annotations

from .follower import OpenFaceFollower, WriterStalledError
from .frame import OpenFaceFrame
from .gaze import gaze_angle_from_vectors
from .reader import read_openface
from .schema import (
    AU_INTENSITY_MAX,
    AU_NAMES,
    GAZE_ANGLE_COLUMNS,
    GAZE_VECTOR_COLUMNS,
    HEAD_ROTATION_COLUMNS,
    HEAD_TRANSLATION_COLUMNS,
    REQUIRED_COLUMNS,
    ColumnLayout,
)
from .track import OpenFaceTrack
from .validity import DEFAULT_MIN_CONFIDENCE, frame_problems

__all__ = [
    "AU_INTENSITY_MAX",
    "AU_NAMES",
    "DEFAULT_MIN_CONFIDENCE",
    "GAZE_ANGLE_COLUMNS",
    "GAZE_VECTOR_COLUMNS",
    "HEAD_ROTATION_COLUMNS",
    "HEAD_TRANSLATION_COLUMNS",
    "REQUIRED_COLUMNS",
    "ColumnLayout",
    "OpenFaceFollower",
    "OpenFaceFrame",
    "OpenFaceTrack",
    "WriterStalledError",
    "frame_problems",
    "gaze_angle_from_vectors",
    "read_openface",
]
