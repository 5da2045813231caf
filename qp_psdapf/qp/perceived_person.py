r"""The person as the controller perceives them, tick by tick, as a :class:`HumanBodies`.

From the observation's hand (through the :class:`~qp_psdapf.human.tracking.HandTracker`,
or believed as given without one), elbow and head, and from the scene's fixed parts of
the person (a torso standing across the table), it builds the parts the separation
limit keeps from:

* the hand, a sphere at the tracked position, with the tracked velocity and the
  tracker's uncertainty (the reachable set of a lost track, the room a late frame
  leaves, what a noisier camera adds beyond :math:`Z_d`);
* the forearm, a capsule from the hand towards the elbow, moving with the hand; the
  elbow is tracked like the hand (:class:`~.perceived_point.PerceivedPoint`), and its
  uncertainty, up to the forearm's room (all of it for an elbow never seen), widens it;
* the head, a sphere, tracked like the hand (at first the scene's head, widened by
  ``unseen_head_room``); the fixed parts, where the scene puts them;
* the predicted hand (:math:`P_{pre}`), a still sphere whose rows may yield;
* the hand's path, a capsule from the hand as far as it may go over
  ``path_horizon`` (speeding up at ``path_acceleration``), kept from by the arm; while
  the track is lost, on from where the hand was last seen, the way it was going, at
  the largest hand speed.

With the tracker, the person's arrays (trackers, points, parts, the held prediction) are
one value (:class:`~.person_state.PersonState`): :func:`~.person_tick.perceive_tick` steps it.
"""

from __future__ import annotations

import math
import struct

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.vectors import finite_three_floats
from ..human import FaceState, hand_filter
from ..human.bodies import HumanBodies
from ..human.tracker_bank import TrackerBank
from ..human.tracking import TRACK_STATES, HandTracker
from . import hand_perception as hp
from . import person_parts as pp
from . import person_perception as ppc
from .config import ControllerConfig
from .hand_prediction import (
    HELD_SIZE,
    NO_PREDICTION,
    face_turn,
    predict_hand,
    prediction_constants,
)
from .perceived_point import PerceivedPoint, believed_velocity, measurement_row
from .person_perception import forearm_direction, forearm_room, kernel_constants
from .person_state import person_state
from .person_tick import perceive_tick
from .scene_person import scene_person
from .tick_lateness import TickLateness
from .values import TrackedPoint

FloatArray = npt.NDArray[np.float64]

_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)
#: The entries of person_parts' sizes the tracking writes (the rest are the scene's).
_TRACKED_SIZES = (
    pp.HAND_UNCERTAINTY, pp.PATH_UNCERTAINTY, pp.PATH_HORIZON, pp.LOST, pp.HEAD_UNCERTAINTY,
    pp.ELBOW_UNCERTAINTY,
)  # fmt: skip
#: The names of the parts :func:`~.person_parts.person_parts` adds, by its bits.
_PART_NAMES = (
    (pp.HEAD, "head"),
    (pp.HAND, "hand"),
    (pp.FOREARM, "forearm"),
    (pp.HAND_PATH, "path"),
    (pp.PREDICTED_HAND, "predicted"),
)
#: The hand's entries in the trackers' output rows (``hand_filter.OUT_*``, ``hp``'s).
_POSITION = slice(hand_filter.OUT_POSITION, hand_filter.OUT_POSITION + 3)
_VELOCITY = slice(hand_filter.OUT_VELOCITY, hand_filter.OUT_VELOCITY + 3)
_UNCERTAINTIES_AND_LATE = slice(hp.HAND_UNCERTAINTY, hp.LATE + 1)


class PerceivedPerson:
    """Tracks the observed person and hands the separation limit their body parts.

    Args:
        model: The scene: its fixed person geoms (names ``human_*`` on bodies that are
            not mocap) become fixed parts; its hand, forearm and head geoms give
            their sizes (defaults without them).
        config: The controller's parameters (tracker, radii, path).
    """

    def __init__(self, model: mujoco.MjModel, config: ControllerConfig) -> None:
        self.config = config
        # The hand's, the elbow's and the head's trackers, stepped in one call a tick.
        self._bank = TrackerBank(config.tracker, 3) if config.tracker is not None else None
        self.tracker: HandTracker | None = None if self._bank is None else self._bank.trackers[0]
        scene = scene_person(model)
        self.hand_radius, self.head_radius = scene.hand_radius, scene.head_radius
        forearm, fixed = scene.forearm, scene.fixed_parts
        self.fixed_parts = fixed
        # The fixed parts' rows and the forearm's segment as the compiled rows take them.
        count = len(fixed)
        self._fixed_vectors = np.array(
            [[p.start for p in fixed], [p.end for p in fixed], [p.velocity for p in fixed]],
            dtype=float,
        ).reshape(3, count, 3)
        self._fixed_scalars = np.array(
            [[p.radius for p in fixed], [p.uncertainty for p in fixed]], dtype=float
        ).reshape(2, count)
        self._rows = count + pp.MAX_TRACKED
        # person_parts' output, rewritten each tick; the layouts' views of it.
        self._out_vectors = np.zeros((3, self._rows, 3))
        self._out_scalars = np.zeros((2, self._rows))
        self._layouts: dict[int, HumanBodies] = {}
        self._forearm = forearm
        self._forearm_local = (
            np.zeros((2, 3)) if forearm is None else np.array([forearm[0], forearm[1]], dtype=float)
        )
        self._forearm_room = forearm_room(self._forearm_local)
        max_speed = 0.0 if self.tracker is None else self.tracker.config.max_speed
        radii = (self.head_radius, self.hand_radius, 0.0 if forearm is None else forearm[2])
        self._sizes, self._constants = kernel_constants(
            config, radii, max_speed, self._forearm_room
        )
        self._outs, self._measurements = (
            np.zeros((3, hp.OUT_SIZE)),
            np.zeros((3, hp.MEASUREMENT_SIZE)),
        )
        # Written in one go: numpy takes a tuple of floats element by element, twice slower.
        self._write_measurements = struct.Struct(f"{self._measurements.size}d").pack_into
        self._codes = np.zeros(3, dtype=np.intp)
        # The person's state as the compiled call keeps it: the elbow's and the head's
        # rows, and person_parts' vectors (the forearm's direction, the heading persist).
        self._points = np.zeros((2, ppc.POINT_SIZE))
        self._vectors = np.zeros((len(pp.VECTORS), 3))
        self.elbow = PerceivedPoint(self._points[ppc.ELBOW], None)
        self.head = PerceivedPoint(self._points[ppc.HEAD], scene.head, config.unseen_head_room)
        self.ticks = TickLateness(config.dt)
        self._prediction_constants = prediction_constants(config)
        self._turn_source = config.arm_motion.direction_source == "turn"
        self._held, self._predicted = np.zeros(HELD_SIZE), np.zeros((2, 3))
        self._forearm_bit = pp.FOREARM if forearm is not None else 0
        self._state = None if self._bank is None else person_state(  # perceive_tick's
            *self._bank.arrays, self._measurements, self._constants, self._outs, self._codes,
            self._points, self._vectors, self._sizes, self._fixed_vectors, self._fixed_scalars,
            self._forearm_local, self._forearm_bit, self._out_vectors, self._out_scalars,
            config.uses_prediction, self._prediction_constants, self._held, self._predicted,
        )  # fmt: skip
        self.reset()

    def reset(self) -> None:
        """Forget the person (the hand's, the elbow's and the head's tracks too)."""
        if self._bank is not None:
            for tracker in self._bank.trackers:
                tracker.reset()
        self.head.reset()
        self.elbow.reset()
        self.ticks.reset()
        self._hand_prev: tuple[float, FloatArray] | None = None
        self.hand_velocity = np.zeros(3)
        self.hand_state = "none"
        self.hand_uncertainty = 0.0
        vectors, sizes = self._vectors, self._sizes
        vectors[:] = 0.0
        vectors[ppc.DIRECTION_ROW] = (1.0, 0.0, 0.0)
        for entry in _TRACKED_SIZES:
            sizes[entry] = 0.0
        sizes[pp.ELBOW_UNCERTAINTY] = self._forearm_room  # an elbow not known: anywhere
        self.extra_delay = 0.0
        self._located: FloatArray | None = None
        self._held[:] = 0.0
        self._last_parts: tuple[int, float, HumanBodies] | None = None

    @property
    def delay(self) -> float:
        """What lengthens the reaction time: the perception's and the ticks' lateness [s]."""
        return self.extra_delay + self.ticks.lateness

    # -- the tick --------------------------------------------------------------------

    def perceive(
        self,
        hand: TrackedPoint,
        position: FloatArray,
        now: float,
        points: tuple[TrackedPoint | None, TrackedPoint | None],
        face: FaceState,
        predicted_radius: float,
    ) -> tuple[str | None, FloatArray | None, tuple[FloatArray, FloatArray] | None, HumanBodies]:
        """This tick's person from its measurements and face.

        With the tracker, a non-finite, stale or out-of-order measurement is only not
        believed (the track coasts, then its reachable set grows); the arm holds still
        only while no hand was ever seen. The trackers' estimates at ``now``, the
        forearm's direction, the prediction (:meth:`predict`) and the parts
        (:meth:`bodies`) come from one compiled call (:func:`~.person_tick.perceive_tick`).
        Without the tracker, the measurements are believed as given.

        Args:
            hand: The hand's measurement, ``position`` its position [m] (checked).
            position: See ``hand``.
            now: The tick's time [s].
            points: This tick's elbow and head measurements (``None``: none).
            face: This tick's face state.
            predicted_radius: The predicted hand's radius [m].

        Returns:
            ``(why the arm must hold still or None, the hand [m] or None when never seen,
            (P_pre, V_pre) or None, the parts)``.
        """
        elbow, head = points
        self.ticks.see(now)
        if self._bank is None:
            return self._believed(hand, position, now, points, face, predicted_radius)
        x, y, z = position.tolist()
        row = (float(hand.t), x, y, z, 1.0, *measurement_row(elbow), *measurement_row(head))
        self._write_measurements(self._measurements.data, 0, *row)
        h, v = face_turn(face, self._turn_source)
        out = self._predicted
        code, present, kind = perceive_tick(
            self._state, now, bool(face.valid), bool(face.attention), h, v, float(face.a_h),
            float(predicted_radius),
        )  # fmt: skip
        problem = self._take_track(code)
        predicted = None if kind == NO_PREDICTION else (out[0].copy(), out[1].copy())
        return problem, self._located, predicted, self._parts(present)

    def _take_track(self, code: int) -> str | None:
        """The hand's estimate of the compiled call (its track state ``code``) taken."""
        self.hand_state = TRACK_STATES[code]
        if code == hand_filter.NONE:
            self.hand_velocity = np.zeros(3)
            self.hand_uncertainty = 0.0
            self._located = None
            return "no hand measurement yet: holding still"
        out = self._outs[0]
        self._located, self.hand_velocity = out[_POSITION].copy(), out[_VELOCITY].copy()
        self.hand_uncertainty, _, late = out[_UNCERTAINTIES_AND_LATE].tolist()
        # With the track: a perception later than usual lengthens the reaction time of the
        # bound; changes under 5 ms are ignored.
        if code == hand_filter.TRACKING and abs(late - self.extra_delay) >= 0.005:
            self.extra_delay = late
        return None

    # -- without the tracker -----------------------------------------------------------

    def _believed(
        self,
        hand: TrackedPoint,
        position: FloatArray,
        now: float,
        points: tuple[TrackedPoint | None, TrackedPoint | None],
        face: FaceState,
        predicted_radius: float,
    ) -> tuple[str | None, FloatArray | None, tuple[FloatArray, FloatArray] | None, HumanBodies]:
        """:meth:`perceive` without the tracker: the measurements believed as given.

        The hand where it was measured (carried on by its velocity over the measurement's
        age with ``extrapolate_hand``), the forearm pointed at a finite elbow carried with
        the hand (widened by its room until one is given), the head's last finite position.
        """
        elbow, head = points
        problem = self._believe_hand(hand, float(hand.t), position, now)
        seen, age = None, 0.0
        if self._hand_prev is not None:
            age = now - self._hand_prev[0] if self.config.extrapolate_hand else 0.0
            seen = self._hand_prev[1]
            seen = seen + self.hand_velocity * age if age > 0.0 else seen
        elbow_at = None if elbow is None else finite_three_floats(elbow.position)
        if elbow_at is not None and seen is not None:
            ex, ey, ez = elbow_at
            if age > 0.0:  # the forearm moves with the hand
                vx, vy, vz = self.hand_velocity.tolist()
                ex, ey, ez = ex + vx * age, ey + vy * age, ez + vz * age
            forearm_direction(np.array((ex, ey, ez)), seen, self._vectors[ppc.DIRECTION_ROW])
            self._sizes[pp.ELBOW_UNCERTAINTY] = 0.0  # known now, believed as given
        self.head.believe(head, now)
        predicted = None if seen is None else self.predict(face, seen, now)
        p_pre = None if predicted is None else predicted[0]
        return problem, seen, predicted, self.bodies(seen, p_pre, predicted_radius)

    def _believe_hand(
        self, hand: TrackedPoint, t: float, position: FloatArray, now: float
    ) -> str | None:
        """Without the tracker: the hand measurement as given, or why the arm holds still."""
        if not (math.isfinite(sum(position.tolist())) and math.isfinite(t)):
            return "hand measurement is not finite: holding still"
        if now - t > self.config.max_hand_age:
            return f"hand measurement is {now - t:.3f} s old: holding still"
        previous = self._hand_prev
        if previous is not None and t < previous[0]:
            return "hand measurement is older than the previous one: holding still"
        self.hand_velocity = believed_velocity(hand, t, position, previous, self.hand_velocity)
        self._hand_prev = (t, position.copy())
        return None

    # -- the prediction ----------------------------------------------------------

    def predict(
        self, face: FaceState, hand: FloatArray, now: float
    ) -> tuple[FloatArray, FloatArray] | None:
        """:math:`(P_{pre}, V_{pre})` for this tick, or ``None`` (:mod:`.hand_prediction`).

        Fresh from a turn, held (``prediction_hold``), or the current hand widened
        when the face is lost.
        """
        if not self.config.uses_prediction:
            return None
        h, v = face_turn(face, self._turn_source)
        out = self._predicted
        kind = predict_hand(
            hand, self.hand_velocity, now, face.valid, bool(face.attention), h, v,
            float(face.a_h), self._prediction_constants, self._held, out,
        )  # fmt: skip
        return None if kind == NO_PREDICTION else (out[0].copy(), out[1].copy())

    # -- the value -------------------------------------------------------------------

    def bodies(
        self,
        hand: FloatArray | None,
        predicted: FloatArray | None,
        predicted_radius: float,
    ) -> HumanBodies:
        """Without the tracker: the parts for this tick's rows (see the module docstring).

        Args:
            hand: Where the hand is [m], ``None`` when never seen.
            predicted: :math:`P_{pre}` [m], or ``None``.
            predicted_radius: The predicted hand's radius [m].

        Returns:
            The parts; their arrays are the person's buffers, which the next call
            rewrites (copy them to keep them); their kinds and people are never written.
        """
        present = 0
        if self._points[ppc.HEAD, ppc.KNOWN] != 0.0:
            present |= pp.HEAD
        if hand is not None:
            present |= pp.HAND | (pp.FOREARM if self._forearm is not None else 0)
        if predicted is not None:
            present |= pp.PREDICTED_HAND
        vectors, sizes = self._vectors, self._sizes
        self._write_believed(hand)
        if predicted is not None:
            vectors[ppc.PREDICTED_ROW] = predicted
        sizes[pp.PREDICTED_RADIUS] = predicted_radius
        present = pp.person_parts(
            self._fixed_vectors, self._fixed_scalars, self._forearm_local, vectors, sizes,
            present, self._out_vectors, self._out_scalars,
        )  # fmt: skip
        return self._parts(present)

    def _parts(self, present: int) -> HumanBodies:
        """The parts ``person_parts`` drew (its bits ``present``), with this tick's delay."""
        if present == 0 and not self.fixed_parts:
            return HumanBodies(extra_delay=self.delay)
        delay, last = self.extra_delay + self.ticks.lateness, self._last_parts
        if last is not None and last[0] == present and last[1] == delay:
            return last[2]  # the same value: its arrays hold this tick's parts
        layout = self._layouts.get(present) or self._layout(present)
        bodies = HumanBodies(*layout[:-1], delay)
        self._last_parts = (present, delay, bodies)
        return bodies

    def _write_believed(self, hand: FloatArray | None) -> None:
        """Without the tracker: the head, the hand and their velocities into the rows.

        The compiled call writes them with the tracker; without, the uncertainties stay
        zero (but a head never measured: its room) and there is no path (no track).
        """
        vectors = self._vectors
        head = self._points[ppc.HEAD]
        vectors[ppc.HEAD_ROW] = head[ppc.POSITION : ppc.POSITION + 3]
        vectors[ppc.HEAD_VELOCITY_ROW] = head[ppc.VELOCITY : ppc.VELOCITY + 3]
        self._sizes[pp.HEAD_UNCERTAINTY] = head[ppc.UNCERTAINTY]  # a head not yet seen: its room
        if hand is not None:
            vectors[ppc.HAND_ROW] = hand
        vectors[ppc.HAND_VELOCITY_ROW] = self.hand_velocity

    def _layout(self, present: int) -> HumanBodies:
        """The parts of ``present`` (by bit), made once: views of the output, kinds, people.

        The kinds and people are never written again: the limit knows a layout it saw by
        their identity.
        """
        fixed = tuple(p.name for p in self.fixed_parts)
        names = fixed + tuple(name for bit, name in _PART_NAMES if present & bit)
        n = len(names)
        kinds, people = pp.part_kinds(len(fixed), present), np.zeros(n, dtype=np.intp)
        vectors, scalars = self._out_vectors, self._out_scalars
        layout = HumanBodies(
            vectors[pp.START, :n], vectors[pp.END, :n], scalars[pp.RADIUS, :n],
            vectors[pp.VELOCITY, :n], scalars[pp.UNCERTAINTY, :n], kinds, people, names,
        )  # fmt: skip
        self._layouts[present] = layout
        return layout


__all__ = ["PerceivedPerson"]
