"""The method lists of the runs: the defaults of ``compare`` and ``montecarlo``, parsed lists."""

from __future__ import annotations

from collections.abc import Sequence

from ..core.exceptions import ConfigError
from ..sim.methods import METHOD_NAMES

__all__ = ["DEFAULT_METHODS", "MONTECARLO_METHODS", "parse_methods"]

DEFAULT_METHODS: tuple[str, ...] = ("apf", "sdapf", "psdapf", "qp_psdapf", "mink_ca")
"""The methods :func:`~qp_psdapf.analysis.comparison.run_comparison` runs by default."""

MONTECARLO_METHODS: tuple[str, ...] = ("qp_psdapf", "mink_ca")
"""The methods :func:`~qp_psdapf.analysis.montecarlo.run_montecarlo` runs by default."""


def parse_methods(
    text: str | Sequence[str] | None, default: Sequence[str] = DEFAULT_METHODS
) -> list[str]:
    """Method names from a comma-separated list (or a sequence); checked against the known ones.

    Args:
        text: ``"qp_psdapf,mink_ca"``, a sequence of names, or ``None`` for ``default``.
        default: The names when ``text`` is ``None``.

    Returns:
        The names, in order, each once.

    Raises:
        ConfigError: No name is given, or a name is not one of
            :data:`~qp_psdapf.sim.methods.METHOD_NAMES`.
    """
    if text is None:
        return list(default)
    names = [m.strip() for m in (text.split(",") if isinstance(text, str) else text) if m.strip()]
    if not names:
        raise ConfigError("no method given")
    unknown = [m for m in names if m not in METHOD_NAMES]
    if unknown:
        raise ConfigError(
            f"unknown method(s) {', '.join(unknown)}; known: {', '.join(METHOD_NAMES)}"
        )
    return list(dict.fromkeys(names))
