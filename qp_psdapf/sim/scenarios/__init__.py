r"""The experiments of the paper (Sec. V), and their random and replayed variants.

Each builder returns an :class:`~qp_psdapf.sim.runner.EpisodeSpec`: the person,
the face stream, the gripper's successive goals and the duration. World frame as
in ``models/table.xml`` (x forward from TIAGo, y to its left, z up); the person
stands across the table facing the robot, so their left is world −y.

* ``facial`` (paper Fig. 3): TIAGo picks the box and carries it across the
  table; the face turns happy at t = 2 s and sad at t = 13 s (4 s each); the
  person's hand moves slowly on their side of the table.
* ``head_turn`` (Fig. 4): TIAGo goes to the box, then across the table; at
  t = 2.5 s the person turns their head 40° to their left and 0.4 s later sweeps
  their hand across the arm's path.
* ``pick_place`` (Figs. 5–6): TIAGo picks the stapler and places it at the
  person's right while the person looks left and moves the cup to their left,
  through the same part of the table; a happy expression at 7–9 s.
* ``replay``: the ``head_turn`` task with a real OpenFace recording as the face
  (``--face-csv``) and a real hand trajectory (``--hand-data``) as the hand.
* ``random``: a random person (:func:`~qp_psdapf.sim.person.random_person`) and a
  random task of two goals over the table (8 s), for Monte Carlo runs.
* ``strike``: the adversarial case (:mod:`~qp_psdapf.sim.strike`): the hand comes
  straight at the parked gripper, or at the arm's path, from ``--direction``, at a
  peak speed of ``--hand-speed`` (default 1.0 m/s).

``--hand-speed`` [m/s] sets the peak speed of every scripted reach (movement time
:math:`T = 1.875\,A / v_{peak}` for amplitude :math:`A`).

Modules (under ``qp_psdapf.sim.scenarios``): ``options`` (:class:`ScenarioOptions`,
the hand speeds), ``scene`` (the table scene, scenery that follows), ``building``
(a reach at a peak speed, the face stream, the spec), ``paper`` (``facial``,
``head_turn``, ``pick_place``), ``replay``, ``random_task`` (``random``),
``adversarial`` (``strike``, :func:`random_strike_options`) and ``registry``
(:data:`BUILDERS`, :func:`build_scenario`).
"""

from __future__ import annotations

from .adversarial import RANDOM_STRIKE_SPEEDS, random_strike_options, strike
from .options import DEFAULT_HAND_SPEED, DEFAULT_STRIKE_SPEED, MAX_HAND_SPEED, ScenarioOptions
from .paper import facial, head_turn, pick_place
from .random_task import random
from .registry import BUILDERS, SCENARIO_NAMES, build_scenario
from .replay import replay
from .scene import scenario_model

__all__ = [
    "BUILDERS",
    "DEFAULT_HAND_SPEED",
    "DEFAULT_STRIKE_SPEED",
    "MAX_HAND_SPEED",
    "RANDOM_STRIKE_SPEEDS",
    "SCENARIO_NAMES",
    "ScenarioOptions",
    "build_scenario",
    "facial",
    "head_turn",
    "pick_place",
    "random",
    "random_strike_options",
    "replay",
    "scenario_model",
    "strike",
]
