r"""The paper's hand-motion model: :math:`D_{arm}`, :math:`P_{pre}` and :math:`V_{pre}`.

See :mod:`qp_psdapf.human.prediction` for the equations, the two forms and the
default coefficients.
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

from ...core.atomic import write_text
from ...core.exceptions import ConfigError, InputFileError
from ...fields import predicted_hand_position, predicted_hand_velocity
from ..frame import DEFAULT_HUMAN_FRAME, HumanFrame
from ..state import FaceState, HandState
from .calibration import BIN_CENTERS_DEG, BIN_WIDTH_DEG, ArmCalibration, fit_arm_line
from .file_format import (
    FILE_FORMAT,
    FILE_VERSION,
    calibration_to_dict,
    model_arguments,
    read_model_json,
)

FloatArray = npt.NDArray[np.float64]

HALF_PI = math.pi / 2.0

DEFAULT_ALPHA = 0.05
"""Default intercept :math:`\\alpha` [m] (anthropometric placeholder, see the package docstring)."""
DEFAULT_BETA = 0.30
"""Default slope :math:`\\beta` [m/rad] (anthropometric placeholder)."""
DEFAULT_MOVE_DURATION = 0.5
"""Default :math:`\\Delta t` of :math:`V_{pre}`, the expected duration of the hand's move [s]."""

Form = Literal["literal", "fitted"]
DirectionSource = Literal["turn", "angle"]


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
            bin_width_deg: Bin width [deg] (see
                :func:`~qp_psdapf.human.prediction.calibration.fit_arm_line`).
            move_duration: :math:`\Delta t` of the fitted model [s].
            form: The fitted model's ``form``.

        Returns:
            The fitted model, its :attr:`calibration` keeping the bin values.

        Raises:
            ConfigError: On malformed data, a turn outside every bin, or fewer than
                two bins with data.
        """
        alpha, beta, calibration = fit_arm_line(people, bin_centers_deg, bin_width_deg)
        return cls(
            alpha=alpha, beta=beta, move_duration=move_duration, form=form, calibration=calibration
        )

    # ------------------------------------------------------------------ files

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the file format of :meth:`save`)."""
        return {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "alpha_m": self.alpha,
            "beta_m_per_rad": self.beta,
            "move_duration_s": self.move_duration,
            "form": self.form,
            "direction_source": self.direction_source,
            "require_attention": self.require_attention,
            "calibration": calibration_to_dict(self.calibration),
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
        data, text = read_model_json(path)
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
        arguments = model_arguments(data, path, text)
        try:
            return cls(**arguments)
        except ConfigError as error:
            raise InputFileError(path, str(error).removeprefix("ArmMotionModel: ")) from None
