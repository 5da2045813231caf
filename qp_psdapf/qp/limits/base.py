"""What every limit shares."""

from __future__ import annotations

#: "No bound" in a row's right-hand side, for solvers that dislike ``inf``.
NO_BOUND = 1e30

__all__ = ["NO_BOUND"]
