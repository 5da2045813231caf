r"""The simulated person: a scripted hand, head and face, sampled on the simulation clock.

A :class:`Person` is a pure function of time: :meth:`Person.sample` returns the
true state at ``t`` as a :class:`PersonSample` (hand, elbow, head pose, the true
expression and attention, and the gaze and head angles a face synthesiser turns
into OpenFace readings, :mod:`qp_psdapf.sim.face`).

**Frames and signs.** World frame of ``models/table.xml``: x forward from the
robot, y to the robot's left, z up [m]. The person stands at x = 1.48 facing the
robot (world :math:`-x`), so *their* left is world :math:`-y`
(:data:`~qp_psdapf.human.DEFAULT_HUMAN_FRAME`). Turning angles are the person's,
as in :mod:`qp_psdapf.human.attention`: horizontal :math:`h` positive to the
person's left, vertical :math:`v` positive up [rad]. In OpenFace's camera
convention (unmirrored camera facing the person) the same turn reads

.. math::

    (\text{gaze\_angle\_x}, \text{gaze\_angle\_y}) = (h_{gaze}, -v_{gaze}), \qquad
    (\text{pose\_Rx}, \text{pose\_Ry}, \text{pose\_Rz}) = (-v_{head}, -h_{head}, 0),

where the gaze is the eyes' direction in the camera frame (head turn plus eye
turn) and the head angles the head's alone. The ``human_head`` mocap body's
local +x is the face direction:
:math:`q = R_z(\pi + h_{head})\,R_y(-v_{head})`, so the face points along
:math:`(-\cos h \cos v, -\sin h \cos v, \sin v)`.

**Reaches** (:class:`MinimumJerkReach`): the hand follows the minimum-jerk
profile :math:`s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5`,
:math:`\tau = (t - t_0)/T`, whose peak speed is :math:`1.875\,A/T` at
:math:`\tau = 1/2`. Reaches that overlap in time *superpose* (Flash and Henis,
1991): each adds its displacement from the previous reach's target, so the hand
always ends at the latest target and its velocity stays continuous; reaches that
do not overlap simply move the hand from where it is to the target.

**Head turns** (:class:`HeadTurn`): out over ``duration``, held for ``hold``, back
over ``back``, each leg with the same minimum-jerk profile. ``gaze_only`` turns
move the eyes and leave the head still (the paper's sub-22° turns).

**Random episodes** (:func:`random_person`): see its docstring and
``docs/simulation.md`` for the ranges.

Modules (under ``qp_psdapf.sim.person``): ``sample`` (:class:`PersonSample`,
:class:`Person`), ``geometry`` (the scene's default hand, head and forearm),
``reaches`` (:func:`min_jerk`, :class:`MinimumJerkReach`), ``turns``
(:class:`HeadTurn`, :func:`reach_after_turn`), ``scripted``
(:class:`ScriptedPerson`), ``two_handed`` (:class:`TwoHandedPerson`) and
``random_script`` (:func:`random_person`).
"""

from __future__ import annotations

from ...core.vectors import Vec3Like
from .geometry import (
    DEFAULT_ELBOW_OFFSET,
    DEFAULT_HAND,
    DEFAULT_HEAD,
    FACING_QUAT,
    FOREARM_LENGTH,
    REACH_BOX,
)
from .random_script import MIN_MOVE_TIME, random_person
from .reaches import MIN_JERK_PEAK, MinimumJerkReach, min_jerk
from .sample import Person, PersonSample
from .scripted import ScriptedPerson
from .turns import HeadTurn, reach_after_turn
from .two_handed import TwoHandedPerson

__all__ = [
    "DEFAULT_ELBOW_OFFSET",
    "DEFAULT_HAND",
    "DEFAULT_HEAD",
    "FACING_QUAT",
    "FOREARM_LENGTH",
    "MIN_JERK_PEAK",
    "MIN_MOVE_TIME",
    "REACH_BOX",
    "HeadTurn",
    "MinimumJerkReach",
    "Person",
    "PersonSample",
    "ScriptedPerson",
    "TwoHandedPerson",
    "Vec3Like",
    "min_jerk",
    "random_person",
    "reach_after_turn",
]
