r"""Hand-motion prediction from head and gaze turns (paper, Sec. III-C and IV-B).

**Calibration** (:meth:`ArmMotionModel.calibrate`, the paper's protocol): each
person turns left or right at various angles and the arm displacement is
measured. Per person, turns are binned at 5, 15, …, 85° (10° wide) and each
bin's median displacement kept; the bins are averaged across people; an
ordinary least-squares line is fitted through the bin values at the bin centres,

.. math::

    D_{arm} = \alpha + \beta A .

**Prediction** (:func:`qp_psdapf.fields.predicted_hand_position`,
:func:`qp_psdapf.fields.predicted_hand_velocity`):

.. math::

    P_{pre} = P_{ot} + (P_t - P_{t-1})\,P_{max} A_h / \tfrac{\pi}{2}, \qquad
    V_{pre} = \frac{P_{pre} - P_{ot}}{\Delta t},

with :math:`P_t - P_{t-1}` the unit direction of the head/gaze turn mapped into
the world by a :class:`~qp_psdapf.human.frame.HumanFrame`.

**How** :math:`P_{max}` **relates to the fit**: the paper defines :math:`P_{max}`
as the arm's displacement for a quarter turn, so :math:`P_{max} = D_{arm}(\pi/2)
= \alpha + \beta\pi/2` (:attr:`ArmMotionModel.p_max`). The literal equation
(``form="literal"``, the default) then scales linearly through the origin: a
chord of the fitted line that meets it at :math:`\pi/2`. ``form="fitted"`` uses
the fitted line itself at the current angle, :math:`\lVert P_{pre} - P_{ot}\rVert =
\max(0, \alpha + \beta A_h)`, passed through the same function with the
equivalent angle :math:`D_{arm}(A_h)/P_{max} \cdot \pi/2`.

:math:`\Delta t`: the paper calls it "the cycle of program execution"; with a
10 ms tick that turns decimetres into tens of metres per second, so
:math:`V_{pre}` uses the expected duration of the hand's move
(``move_duration``, 0.5 s: human reaching movements last about 0.5–1 s) unless
``dt`` is passed explicitly.

**Default model** (:data:`DEFAULT_ALPHA`, :data:`DEFAULT_BETA`): the paper's fitted
coefficients are not given in the text (its Fig. 7 is not reproduced), so the
defaults are an anthropometric placeholder, not a measurement: a quarter turn
moves the hand about one forearm-and-hand length (0.05 + 0.30·π/2 ≈ 0.52 m; adult
forearm plus hand ≈ 0.146 + 0.108 of body height, ≈ 0.44 m at 1.75 m), and a
just-noticeable turn about 5 cm. Calibrate per setting with the protocol above.

A prediction is made only for a valid face with the attention flag H set and a
non-zero turn direction (``require_attention``); otherwise the
``HandState.predicted_*`` fields stay ``None`` (no prediction), and a controller
treats a lost face with its own cautious margin.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from ..core.atomic import write_text
from ..core.exceptions import ConfigError, InputFileError
from ..fields import predicted_hand_position, predicted_hand_velocity
from .frame import DEFAULT_HUMAN_FRAME, HumanFrame
from .state import FaceState, HandState

FloatArray = npt.NDArray[np.float64]

HALF_PI = math.pi / 2.0
BIN_CENTERS_DEG: tuple[float, ...] = (5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0)
"""The paper's nine turn-angle bins (centres, 10° wide) [deg]."""
BIN_WIDTH_DEG = 10.0

DEFAULT_ALPHA = 0.05
"""Default intercept :math:`\\alpha` [m] (anthropometric placeholder, see the module docstring)."""
DEFAULT_BETA = 0.30
"""Default slope :math:`\\beta` [m/rad] (anthropometric placeholder)."""
DEFAULT_MOVE_DURATION = 0.5
"""Default :math:`\\Delta t` of :math:`V_{pre}`, the expected duration of the hand's move [s]."""

FILE_FORMAT = "qp-psdapf/arm-motion-model"
FILE_VERSION = 1

Form = Literal["literal", "fitted"]
DirectionSource = Literal["turn", "angle"]


@dataclass(frozen=True)
class ArmCalibration:
    """The binned data an :class:`ArmMotionModel` was fitted to.

    Attributes:
        bin_centers_deg: Bin centres [deg].
        bin_displacement: Mean over people of each bin's median displacement [m];
            ``None`` for bins nobody's turns fell in.
        people: Number of people.
        turns: Number of turns in all.
    """

    bin_centers_deg: tuple[float, ...]
    bin_displacement: tuple[float | None, ...]
    people: int
    turns: int


@dataclass(frozen=True)
class ArmMotionModel:
    r"""The paper's hand-motion model: :math:`D_{arm}`, :math:`P_{pre}` and :math:`V_{pre}`.

    Attributes:
        alpha: Intercept :math:`\alpha` [m].
        beta: Slope :math:`\beta` [m/rad].
        move_duration: :math:`\Delta t` of :math:`V_{pre}` [s] (> 0).
        form: ``"literal"`` (the paper's :math:`P_{max} A_h/(\pi/2)`) or ``"fitted"``
            (the line :math:`\alpha + \beta A_h`).
        direction_source: ``"turn"``: the paper's :math:`P_t - P_{t-1}` (the
            direction the head and eyes are moving; zero when still); ``"angle"``:
            the side they are turned to (the sign of the turning angles).
        require_attention: Predict only while H = 1.
        calibration: The binned calibration data, when fitted.
    """

    alpha: float = DEFAULT_ALPHA
    beta: float = DEFAULT_BETA
    move_duration: float = DEFAULT_MOVE_DURATION
    form: Form = "literal"
    direction_source: DirectionSource = "turn"
    require_attention: bool = True
    calibration: ArmCalibration | None = None

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "move_duration"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
            ):
                raise ConfigError(f"ArmMotionModel: {name} must be a finite number, got {value!r}")
        if not self.move_duration > 0.0:
            raise ConfigError(
                f"ArmMotionModel: move_duration must be > 0 s, got {self.move_duration!r}"
            )
        if self.form not in ("literal", "fitted"):
            raise ConfigError(
                f"ArmMotionModel: form must be 'literal' or 'fitted', got {self.form!r}"
            )
        if self.direction_source not in ("turn", "angle"):
            raise ConfigError(
                "ArmMotionModel: direction_source must be 'turn' or 'angle', "
                f"got {self.direction_source!r}"
            )
        if not self.p_max > 0.0:
            raise ConfigError(
                f"ArmMotionModel: P_max = alpha + beta*pi/2 = {self.p_max:g} m must be > 0"
            )

    # ------------------------------------------------------------------ the model

    @property
    def p_max(self) -> float:
        r"""The displacement for a quarter turn [m].

        .. math::

            P_{max} = D_{arm}(\pi/2) = \alpha + \beta\,\pi/2
        """
        return float(self.alpha + self.beta * HALF_PI)

    def displacement(self, a_h: npt.ArrayLike) -> FloatArray:
        r"""The fitted arm displacement :math:`D_{arm} = \max(0, \alpha + \beta |A_h|)` [m].

        Args:
            a_h: Turning angle(s) [rad].

        Returns:
            Same shape as ``a_h`` [m].
        """
        a = np.abs(np.asarray(a_h, dtype=float))
        return np.asarray(np.maximum(0.0, self.alpha + self.beta * a))

    def predicted_hand_position(
        self, p_hand: npt.ArrayLike, turn_direction: npt.ArrayLike, a_h: npt.ArrayLike
    ) -> FloatArray:
        r""":math:`P_{pre}` from a world-frame turn direction, vectorised.

        Args:
            p_hand: :math:`P_{ot}`, shape (..., 3) [m].
            turn_direction: World-frame unit direction of the turn (zero for none),
                shape (..., 3) [-].
            a_h: :math:`A_h` [rad], scalar or shape (...).

        Returns:
            :math:`P_{pre}`, shape (..., 3) [m].
        """
        a = np.abs(np.asarray(a_h, dtype=float))
        if self.form == "fitted":
            a = self.displacement(a) / self.p_max * HALF_PI
        return predicted_hand_position(p_hand, turn_direction, self.p_max, a)

    def predicted_hand_velocity(
        self, p_pre: npt.ArrayLike, p_hand: npt.ArrayLike, dt: float | None = None
    ) -> FloatArray:
        r"""Predicted hand velocity [m/s]; ``dt`` defaults to ``move_duration``.

        .. math::

            V_{pre} = \frac{P_{pre} - P_{ot}}{\Delta t}
        """
        return predicted_hand_velocity(p_pre, p_hand, self.move_duration if dt is None else dt)

    def world_turn_direction(
        self, face: FaceState, frame: HumanFrame = DEFAULT_HUMAN_FRAME
    ) -> FloatArray | None:
        """The unit world direction a face's turn points the hand to, or ``None``.

        ``None`` when no prediction applies: the face is lost, H = 0 while
        ``require_attention``, or there is no direction (still head and eyes for
        ``direction_source="turn"``, a centred face for ``"angle"``).
        """
        if not face.valid or (self.require_attention and not face.attention):
            return None
        hv = np.asarray(
            face.turn_direction if self.direction_source == "turn" else face.turn_angles,
            dtype=float,
        )
        norm = float(np.hypot(hv[0], hv[1]))
        if not (norm > 0.0 and math.isfinite(norm)):
            return None
        return frame.to_world(hv / norm)

    def predict(
        self,
        hand: HandState,
        face: FaceState,
        frame: HumanFrame = DEFAULT_HUMAN_FRAME,
        dt: float | None = None,
    ) -> HandState:
        r"""``hand`` with :math:`P_{pre}` and :math:`V_{pre}` filled in from ``face``.

        Args:
            hand: The tracked hand.
            face: The person's face state at (about) the same time.
            frame: The person's left and up in the world.
            dt: :math:`\Delta t` for :math:`V_{pre}` [s]; default ``move_duration``.

        Returns:
            A copy of ``hand``; its ``predicted_*`` fields are ``None`` when no
            prediction applies (see :meth:`world_turn_direction`).
        """
        direction = self.world_turn_direction(face, frame)
        if direction is None:
            return dataclasses.replace(hand, predicted_position=None, predicted_velocity=None)
        p_pre = self.predicted_hand_position(hand.position, direction, face.a_h)
        v_pre = self.predicted_hand_velocity(p_pre, hand.position, dt)
        return dataclasses.replace(hand, predicted_position=p_pre, predicted_velocity=v_pre)

    # ------------------------------------------------------------------ calibration

    @classmethod
    def calibrate(
        cls,
        people: Sequence[tuple[npt.ArrayLike, npt.ArrayLike]],
        *,
        bin_centers_deg: Sequence[float] = BIN_CENTERS_DEG,
        bin_width_deg: float = BIN_WIDTH_DEG,
        move_duration: float = DEFAULT_MOVE_DURATION,
        form: Form = "literal",
    ) -> ArmMotionModel:
        r"""Fit :math:`D_{arm} = \alpha + \beta A` with the paper's protocol.

        Args:
            people: Per person, ``(turn_angles, arm_displacements)``: the turns'
                angles [rad] (their magnitude is used: left and right turns pool)
                and the arm displacements they led to [m] (>= 0).
            bin_centers_deg: Bin centres [deg].
            bin_width_deg: Bin width [deg]; bin :math:`c` holds the turns in
                :math:`[c - w/2, c + w/2)` (the last bin includes its top edge, 90°).
            move_duration: :math:`\Delta t` of the fitted model [s].
            form: The fitted model's ``form``.

        Returns:
            The fitted model, its :attr:`calibration` keeping the bin values.

        Raises:
            ConfigError: On malformed data, a turn outside every bin, or fewer than
                two bins with data.
        """
        centers = np.asarray(bin_centers_deg, dtype=float)
        if centers.ndim != 1 or centers.size < 2 or np.any(np.diff(centers) <= 0):
            raise ConfigError("calibrate: bin_centers_deg must be increasing, at least two")
        half = bin_width_deg / 2.0
        if not people:
            raise ConfigError("calibrate: no people")
        per_person = np.full((len(people), centers.size), np.nan)
        turns = 0
        for i, (angles, displacements) in enumerate(people):
            # [deg], rounded so that e.g. radians(30) falls in [30, 40) and not [20, 30)
            a = np.round(np.degrees(np.abs(np.asarray(angles, dtype=float))), 9).reshape(-1)
            d = np.asarray(displacements, dtype=float).reshape(-1)
            if a.shape != d.shape or a.size == 0:
                raise ConfigError(
                    f"calibrate: person {i}: angles and displacements must be equally long "
                    f"and non-empty, got {a.size} and {d.size}"
                )
            if not (np.all(np.isfinite(a)) and np.all(np.isfinite(d))):
                raise ConfigError(f"calibrate: person {i}: NaN or infinite values")
            if np.any(d < 0.0):
                raise ConfigError(f"calibrate: person {i}: displacements must be >= 0 m")
            k = np.searchsorted(centers - half, a, side="right") - 1
            inside = (k >= 0) & (
                (a < centers[np.clip(k, 0, None)] + half)
                | ((k == centers.size - 1) & (a <= centers[-1] + half + 1e-9))
            )
            if not np.all(inside):
                bad = float(a[np.argmax(~inside)])
                raise ConfigError(
                    f"calibrate: person {i}: a turn of {bad:.1f}° lies outside every bin "
                    f"({centers[0] - half:g}–{centers[-1] + half:g}°)"
                )
            for b in np.unique(k):
                per_person[i, b] = float(np.median(d[k == b]))
            turns += a.size
        has = np.any(np.isfinite(per_person), axis=0)
        if np.count_nonzero(has) < 2:
            raise ConfigError("calibrate: turns fell in fewer than two bins; cannot fit a line")
        bin_mean = np.full(centers.size, np.nan)
        bin_mean[has] = np.nanmean(per_person[:, has], axis=0)
        x = np.radians(centers[has])
        y = bin_mean[has]
        beta, alpha = ordinary_least_squares(x, y)
        calibration = ArmCalibration(
            bin_centers_deg=tuple(float(c) for c in centers),
            bin_displacement=tuple(float(v) if np.isfinite(v) else None for v in bin_mean),
            people=len(people),
            turns=turns,
        )
        return cls(
            alpha=alpha, beta=beta, move_duration=move_duration, form=form, calibration=calibration
        )

    # ------------------------------------------------------------------ files

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the file format of :meth:`save`)."""
        cal = None
        if self.calibration is not None:
            cal = {
                "bin_centers_deg": list(self.calibration.bin_centers_deg),
                "bin_displacement_m": list(self.calibration.bin_displacement),
                "people": self.calibration.people,
                "turns": self.calibration.turns,
            }
        return {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "alpha_m": self.alpha,
            "beta_m_per_rad": self.beta,
            "move_duration_s": self.move_duration,
            "form": self.form,
            "direction_source": self.direction_source,
            "require_attention": self.require_attention,
            "calibration": cal,
        }

    def save(self, path: str | Path) -> None:
        """Write the model as JSON, atomically (a temporary file renamed into place)."""
        write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> ArmMotionModel:
        """Read a model written by :meth:`save`, validating every field.

        Raises:
            InputFileError: On unreadable files, JSON syntax errors (with line and
                column), a wrong format or version, unknown, missing or mistyped
                keys, or values the model rejects.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise InputFileError(path, "no such file") from None
        except UnicodeDecodeError:
            raise InputFileError(path, "not UTF-8 text") from None
        except OSError as error:
            raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise InputFileError(
                path, f"invalid JSON: {error.msg}", line=error.lineno, column=error.colno
            ) from None
        return cls._from_dict(data, path, text)

    @classmethod
    def from_dict(cls, data: Any) -> ArmMotionModel:
        """Build a model from :meth:`to_dict` output (``ConfigError`` when invalid)."""
        try:
            return cls._from_dict(data, Path("<dict>"), "")
        except InputFileError as error:
            raise ConfigError(error.reason) from None

    @classmethod
    def _from_dict(cls, data: Any, path: Path, text: str) -> ArmMotionModel:
        def fail(reason: str, key: str | None = None) -> InputFileError:
            return InputFileError(path, reason, line=_key_line(text, key) if key else None)

        if not isinstance(data, dict):
            raise fail(f"expected a JSON object, got {type(data).__name__}")
        if data.get("format") != FILE_FORMAT:
            raise fail(f"'format' must be {FILE_FORMAT!r}, got {data.get('format')!r}", "format")
        if data.get("version") != FILE_VERSION:
            raise fail(
                f"unsupported 'version' {data.get('version')!r} (this reader knows {FILE_VERSION})",
                "version",
            )
        known = {
            "format",
            "version",
            "alpha_m",
            "beta_m_per_rad",
            "move_duration_s",
            "form",
            "direction_source",
            "require_attention",
            "calibration",
        }
        unknown = sorted(set(data) - known)
        if unknown:
            raise fail(
                f"unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})", unknown[0]
            )

        def number(key: str, default: float | None = None) -> float:
            if key not in data:
                if default is None:
                    raise fail(f"missing key {key!r}")
                return default
            value = data[key]
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
            ):
                raise fail(f"{key!r} must be a finite number, got {value!r}", key)
            return float(value)

        form = data.get("form", "literal")
        source = data.get("direction_source", "turn")
        require = data.get("require_attention", True)
        if not isinstance(require, bool):
            raise fail(
                f"'require_attention' must be true or false, got {require!r}", "require_attention"
            )
        calibration = _calibration_from(data.get("calibration"), fail)
        try:
            return cls(
                alpha=number("alpha_m"),
                beta=number("beta_m_per_rad"),
                move_duration=number("move_duration_s", DEFAULT_MOVE_DURATION),
                form=form,
                direction_source=source,
                require_attention=require,
                calibration=calibration,
            )
        except ConfigError as error:
            raise fail(str(error).removeprefix("ArmMotionModel: ")) from None


def ordinary_least_squares(x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[float, float]:
    r"""Slope and intercept of the least-squares line :math:`y = \alpha + \beta x`.

    .. math::

        \beta = \frac{\sum (x_i - \bar x)(y_i - \bar y)}{\sum (x_i - \bar x)^2}, \qquad
        \alpha = \bar y - \beta \bar x

    Args:
        x: Abscissae, shape (n,), at least two distinct values.
        y: Ordinates, shape (n,).

    Returns:
        ``(beta, alpha)``.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.shape != ya.shape or xa.ndim != 1 or xa.size < 2:
        raise ConfigError("ordinary_least_squares: x and y must be 1-D, equally long, n >= 2")
    dx = xa - xa.mean()
    sxx = float(np.dot(dx, dx))
    if sxx == 0.0:
        raise ConfigError("ordinary_least_squares: x values are all equal")
    beta = float(np.dot(dx, ya - ya.mean()) / sxx)
    return beta, float(ya.mean() - beta * xa.mean())


def _key_line(text: str, key: str | None) -> int | None:
    if not key or not text:
        return None
    needle = f'"{key}"'
    pos = text.find(needle)
    return text.count("\n", 0, pos) + 1 if pos >= 0 else None


def _calibration_from(value: Any, fail: Any) -> ArmCalibration | None:
    if value is None:
        return None
    if not isinstance(value, dict):
        raise fail("'calibration' must be an object or null", "calibration")
    try:
        centers = tuple(float(c) for c in value["bin_centers_deg"])
        disp = tuple(None if v is None else float(v) for v in value["bin_displacement_m"])
        people = value["people"]
        turns = value.get("turns", 0)
    except (KeyError, TypeError, ValueError) as error:
        raise fail(f"malformed 'calibration': {error!r}", "calibration") from None
    if len(centers) != len(disp):
        raise fail(
            "'calibration': bin_centers_deg and bin_displacement_m differ in length", "calibration"
        )
    if not all(math.isfinite(c) for c in centers) or not all(
        v is None or math.isfinite(v) for v in disp
    ):
        raise fail("'calibration': non-finite bin values", "calibration")
    if isinstance(people, bool) or not isinstance(people, int) or people < 1:
        raise fail(
            f"'calibration': people must be a positive integer, got {people!r}", "calibration"
        )
    if isinstance(turns, bool) or not isinstance(turns, int) or turns < 0:
        raise fail(
            f"'calibration': turns must be a non-negative integer, got {turns!r}", "calibration"
        )
    return ArmCalibration(centers, disp, people, turns)
