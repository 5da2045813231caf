"""Figures of episodes and experiments, written as PNG files.

The paper's figures and the comparison plots every experiment uses, one module
per family:

- :mod:`.trajectories`: :func:`plot_trajectories_3d`, gripper and hand paths in
  3D, one panel per method (and one with all of them), as in the paper's
  Fig. 3(a, b) and 4(a, b);
- :mod:`.panels`: :func:`plot_paper_panels`, one method's YZ path, step size,
  speed, expression and turning angle against time, the paper's Fig. 3(c, d)
  and 4(c, d);
- :mod:`.separation`: :func:`plot_separation`, separation against time per
  method, with ``d_min`` and each method's protective separation distance;
- :mod:`.montecarlo`: :func:`plot_montecarlo`, per-method distributions of the
  Monte Carlo metrics;
- :mod:`.sweep`: :func:`plot_hand_speed_sweep`, minimum separation against the
  hand's speed;
- :mod:`.common`: what they share (size, colours, the canvas, titles).

matplotlib is an optional dependency (``pip install "qp-psdapf[experiments]"``),
imported only inside these functions; without it they raise
:class:`~qp_psdapf.core.exceptions.MissingDependencyError` (an ImportError).
They draw on a standalone :class:`matplotlib.figure.Figure` with the Agg canvas:
no pyplot, no global backend switch, no window, safe in worker processes. Every
figure is 1600 × 1000 px and is written atomically (a temporary file in the
target folder, then ``os.replace``), and every function returns the path it wrote.
"""

from __future__ import annotations

from .common import DPI, FIGURE_SIZE, HAND_COLOUR, METHOD_COLOURS, method_colour
from .montecarlo import plot_montecarlo
from .panels import plot_paper_panels
from .separation import plot_separation
from .sweep import plot_hand_speed_sweep
from .trajectories import plot_trajectories_3d

__all__ = [
    "DPI",
    "FIGURE_SIZE",
    "HAND_COLOUR",
    "METHOD_COLOURS",
    "method_colour",
    "plot_hand_speed_sweep",
    "plot_montecarlo",
    "plot_paper_panels",
    "plot_separation",
    "plot_trajectories_3d",
]
