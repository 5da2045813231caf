"""The mean OpenFace action-unit intensities of each expression, for synthetic faces."""

from __future__ import annotations

from collections.abc import Mapping

from ...human.openface import AU_NAMES
from ...human.state import Expression


def _profile(**levels: float) -> tuple[float, ...]:
    """AU intensities [0–5], :data:`~qp_psdapf.human.AU_NAMES` order: 0.1 unless given."""
    base = {name: 0.1 for name in AU_NAMES}
    base["AU45_r"] = 0.2
    for key, value in levels.items():
        base[f"{key}_r"] = value
    return tuple(base[name] for name in AU_NAMES)


AU_PROFILES: Mapping[Expression, tuple[float, ...]] = {
    Expression.NEUTRAL: _profile(),
    Expression.HAPPY: _profile(AU06=2.4, AU07=1.8, AU12=3.0, AU10=1.0, AU14=0.6, AU25=0.8),
    Expression.SAD: _profile(AU01=1.2, AU04=2.2, AU15=2.0, AU17=2.2, AU07=0.5),
    Expression.SURPRISE: _profile(AU01=2.8, AU02=2.6, AU05=1.8, AU25=2.4, AU26=2.0),
}
"""Mean AU intensities per expression, :data:`~qp_psdapf.human.AU_NAMES` order [0–5].

Typical prototypes (FACS/EMFACS): happy AU06+AU12 (+AU07, AU10, AU25), sad
AU01+AU04+AU15+AU17, surprise AU01+AU02+AU05+AU25+AU26; neutral 0.1 everywhere
(AU45, blink, 0.2).
"""

__all__ = ["AU_PROFILES"]
