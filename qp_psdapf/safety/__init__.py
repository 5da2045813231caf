"""Safety assessment: the true separation, escape motions and the evasion oracle.

:class:`~qp_psdapf.safety.oracle.EvasionOracle` decides, for an episode in which
the separation went below ``d_min``, whether some motion of this arm could have
kept it (DESIGN.md, Safety model): what separates "could not" from "did not".
"""

from __future__ import annotations

from .meter import SEPARATION_CAP, SeparationMeter

__all__ = ["SEPARATION_CAP", "SeparationMeter"]
