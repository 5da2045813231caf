"""Safety assessment: the true separation, escape motions and the evasion oracle.

:class:`~qp_psdapf.safety.oracle.EvasionOracle` decides, for an episode in which
the separation went below ``d_min``, whether some motion of this arm could have
kept it (DESIGN.md, Safety model): what separates "could not" from "did not".
"""

from __future__ import annotations

from .escapes import EscapeMotion, escape_library, gripper_ik, time_optimal_references
from .meter import SEPARATION_CAP, ClosestPair, SeparationMeter
from .oracle import EpisodeRecord, EscapeTrial, EvasionOracle, OracleVerdict

__all__ = [
    "SEPARATION_CAP",
    "ClosestPair",
    "EpisodeRecord",
    "EscapeMotion",
    "EscapeTrial",
    "EvasionOracle",
    "OracleVerdict",
    "SeparationMeter",
    "escape_library",
    "gripper_ik",
    "time_optimal_references",
]
