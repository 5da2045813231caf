"""The rules expressions are recognised by: an AU set and its neutral and posed levels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.exceptions import ConfigError
from ..openface import AU_NAMES
from ..state import Expression

DECISION_POINT = 0.5
"""Normalised score :math:`z_k` at which a frame counts as showing expression :math:`k` [-]."""


@dataclass(frozen=True)
class ExpressionRule:
    """How one expression is recognised from its characteristic action units.

    Attributes:
        expression: The expression this rule detects (not ``NEUTRAL``).
        action_units: Its AU columns, e.g. ``("AU06_r", "AU07_r", "AU12_r")``.
        neutral: :math:`n_k`, their mean intensity on the neutral face [0–5].
        expressed: :math:`e_k`, their mean intensity when the expression is
            posed [0–5]; must exceed ``neutral``.
    """

    expression: Expression
    action_units: tuple[str, ...]
    neutral: float = 0.0
    expressed: float = 2.0

    def __post_init__(self) -> None:
        if self.expression == Expression.NEUTRAL:
            raise ConfigError("ExpressionRule: neutral is the absence of a rule, not a rule")
        if not self.action_units:
            raise ConfigError(f"ExpressionRule {self.expression.name}: no action units")
        unknown = [a for a in self.action_units if a not in AU_NAMES]
        if unknown:
            raise ConfigError(
                f"ExpressionRule {self.expression.name}: unknown action unit(s) "
                f"{', '.join(unknown)}; known: {', '.join(AU_NAMES)}"
            )
        if not (np.isfinite(self.neutral) and np.isfinite(self.expressed)):
            raise ConfigError(f"ExpressionRule {self.expression.name}: levels must be finite")
        if not self.expressed > self.neutral:
            raise ConfigError(
                f"ExpressionRule {self.expression.name}: expressed level {self.expressed:g} "
                f"must exceed the neutral level {self.neutral:g}"
            )

    @property
    def threshold(self) -> float:
        """Mean AU intensity [0–5] at the decision point, :math:`(n_k + e_k)/2`."""
        return 0.5 * (self.neutral + self.expressed)


PAPER_RULES: tuple[ExpressionRule, ...] = (
    ExpressionRule(Expression.SURPRISE, ("AU01_r", "AU02_r", "AU25_r")),
    ExpressionRule(Expression.SAD, ("AU04_r", "AU15_r", "AU17_r")),
    ExpressionRule(Expression.HAPPY, ("AU06_r", "AU07_r", "AU12_r")),
)
"""The paper's Table I with the default levels (neutral 0, posed 2.0, decision at 1.0)."""
