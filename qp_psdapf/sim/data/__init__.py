r"""Real hand trajectories: one reader per data set, the move into the table scene, the replay.

:func:`read_hand_data` reads the recordings of ``../shared/data/hand_motion/``
(and a plain CSV) into a :class:`HandTrajectory`: times from 0 [s], the hand
(wrist) and, when recorded, the elbow [m], in the recording's frame turned
**z-up**. :func:`to_table_frame` moves it over the table of ``models/table.xml``
with a :class:`TableTransform`; :class:`ReplayedPerson` plays it as a
:class:`~qp_psdapf.sim.person.Person`.

Modules:

* :mod:`~qp_psdapf.sim.data.formats`: :data:`KINDS`, :func:`detect_kind` and
  :func:`read_hand_data`, which hands a file to its format's reader; bad files.
* One reader per data set, each describing its format and frame:
  :mod:`~qp_psdapf.sim.data.kth` (``"kth_handovers"``),
  :mod:`~qp_psdapf.sim.data.icl_assembly` (``"icl_human_assembly"``),
  :mod:`~qp_psdapf.sim.data.kinect` (``"icl_intent_traj_kinect"``),
  :mod:`~qp_psdapf.sim.data.zed` (``"dynamic_handover_zed"``),
  :mod:`~qp_psdapf.sim.data.plain_csv` (``"csv"``).
* :mod:`~qp_psdapf.sim.data.rows`: the numeric text tables the text readers share.
* :mod:`~qp_psdapf.sim.data.track`: :class:`HandTrajectory` and the handling of
  missing samples.
* :mod:`~qp_psdapf.sim.data.table_frame`: :class:`TableTransform`,
  :func:`to_table_frame`.
* :mod:`~qp_psdapf.sim.data.replay`: :class:`ReplayedPerson`.
"""

from __future__ import annotations

from .formats import KINDS, RATES, detect_kind, read_hand_data
from .icl_assembly import ICL_HUMAN_ASSEMBLY, OPTICAL_TO_Z_UP
from .kinect import ICL_INTENT_TRAJ_KINECT, KINECT_TO_Z_UP
from .kth import KTH_HANDOVERS
from .plain_csv import PLAIN_CSV
from .replay import ReplayedPerson
from .table_frame import MIN_HAND_HEIGHT, TABLE_POINT, TableTransform, to_table_frame
from .track import HandTrajectory, Side
from .zed import DYNAMIC_HANDOVER_ZED

__all__ = [
    "DYNAMIC_HANDOVER_ZED",
    "ICL_HUMAN_ASSEMBLY",
    "ICL_INTENT_TRAJ_KINECT",
    "KINDS",
    "KINECT_TO_Z_UP",
    "KTH_HANDOVERS",
    "MIN_HAND_HEIGHT",
    "OPTICAL_TO_Z_UP",
    "PLAIN_CSV",
    "RATES",
    "TABLE_POINT",
    "HandTrajectory",
    "ReplayedPerson",
    "Side",
    "TableTransform",
    "detect_kind",
    "read_hand_data",
    "to_table_frame",
]
