"""Per-person expression calibration (the paper's protocol): templates and rules from frames.

Record frames of each expression and of the neutral face (:func:`calibration_samples`
picks them out of a track by time window), drop each AU's maximum and minimum and
average the rest (:func:`trimmed_mean`), and keep for each expression the AUs that
respond most relative to neutral (:func:`calibrated_rules`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, DataError
from ..openface import AU_INTENSITY_MAX, AU_NAMES, OpenFaceTrack
from ..state import Expression
from .rules import ExpressionRule

FloatArray = npt.NDArray[np.float64]

CALIBRATION_CANDIDATES: tuple[str, ...] = tuple(a for a in AU_NAMES if a != "AU45_r")
"""AUs calibration may pick: all of OpenFace's but AU45 (blink), which is not a display."""


@dataclass(frozen=True)
class ExpressionCalibration:
    """The per-person templates a calibration was built from.

    Attributes:
        templates: Trimmed-mean AU intensities per expression (neutral included),
            each shape (17,) in :data:`AU_NAMES` order [0–5].
        frames: Frames each template was computed from.
        trim: Frames dropped at each end of each AU's sorted values.
    """

    templates: Mapping[Expression, FloatArray]
    frames: Mapping[Expression, int]
    trim: int = 1

    def response(self, expression: Expression) -> FloatArray:
        """Each AU's response to ``expression`` relative to neutral, shape (17,) [0–5]."""
        return np.asarray(self.templates[expression] - self.templates[Expression.NEUTRAL])


def trimmed_mean(samples: npt.ArrayLike, trim: int = 1) -> FloatArray:
    r"""Per-column mean after dropping each column's ``trim`` largest and smallest values.

    The paper's template: "remove the maximum value and minimum value for each
    AU, and average the remaining data" (``trim=1``).

    .. math::

        m_i = \frac{1}{N - 2r} \sum_{j=r+1}^{N-r} x_{(j), i}

    with :math:`x_{(j),i}` the :math:`j`-th smallest value of column :math:`i`.

    Args:
        samples: Frames by AUs, shape (N, m).
        trim: :math:`r`, values dropped at each end of each column (>= 0).

    Returns:
        Shape (m,).

    Raises:
        ConfigError: If fewer than ``2 * trim + 1`` frames are given or any is not finite.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim != 2:
        raise ConfigError(f"trimmed_mean: samples must be 2-D (frames, AUs), got shape {x.shape}")
    if trim < 0:
        raise ConfigError(f"trimmed_mean: trim must be >= 0, got {trim}")
    if x.shape[0] < 2 * trim + 1:
        raise ConfigError(
            f"trimmed_mean: need at least {2 * trim + 1} frames to drop {trim} at each end, "
            f"got {x.shape[0]}"
        )
    if not np.all(np.isfinite(x)):
        raise ConfigError("trimmed_mean: samples contain NaN or infinite values")
    ordered = np.sort(x, axis=0)
    return np.asarray(ordered[trim : x.shape[0] - trim].mean(axis=0))


def calibrated_rules(
    samples: Mapping[Expression, npt.ArrayLike],
    *,
    au_scale: float,
    trim: int,
    n_action_units: int,
    candidates: Sequence[str],
    min_response: float,
) -> tuple[list[ExpressionRule], ExpressionCalibration]:
    r"""The rules of a per-person classifier, from recorded frames.

    For each expression :math:`E` (neutral included) the template :math:`m_E` is
    the :func:`trimmed_mean` of its frames. For each abnormal expression the kept
    AUs are the ``n_action_units`` candidates with the largest positive response
    :math:`m_E - m_{neutral}`, and

    .. math::

        n_k = \operatorname{mean}_{i \in S_k} m_{neutral,i}, \qquad
        e_k = \operatorname{mean}_{i \in S_k} m_{k,i}.

    Args:
        samples: Frames per expression, each shape (N, 17) in :data:`AU_NAMES`
            order, on the ``au_scale`` scale. Must contain ``NEUTRAL`` and at least
            one other expression.
        au_scale: Scale of the samples (5.0 OpenFace, 1.0 rescaled) [-].
        trim: Values dropped at each end of each AU.
        n_action_units: AUs kept per expression.
        candidates: AUs that may be kept.
        min_response: Smallest :math:`e_k - n_k` accepted [0–5].

    Returns:
        The rules (surprise, sad, happy, those with frames) and the templates.

    Raises:
        ConfigError: On missing neutral frames, too few frames, wrong shapes,
            unknown candidates, or an expression that does not differ from neutral.
    """
    if Expression.NEUTRAL not in samples:
        raise ConfigError("calibrate: neutral frames are required (the reference face)")
    if len(samples) < 2:
        raise ConfigError("calibrate: frames of at least one expression besides neutral")
    if n_action_units < 1:
        raise ConfigError(f"calibrate: n_action_units must be >= 1, got {n_action_units}")
    unknown = [c for c in candidates if c not in AU_NAMES]
    if unknown or not candidates:
        raise ConfigError(f"calibrate: bad candidate AUs {unknown or 'none'}")
    to_five = AU_INTENSITY_MAX / au_scale
    templates: dict[Expression, FloatArray] = {}
    frames: dict[Expression, int] = {}
    for expression, frames_e in samples.items():
        x = np.asarray(frames_e, dtype=float)
        if x.ndim != 2 or x.shape[1] != len(AU_NAMES):
            raise ConfigError(
                f"calibrate: {Expression(expression).name} frames must have shape "
                f"(N, {len(AU_NAMES)}), got {x.shape}"
            )
        try:
            templates[Expression(expression)] = trimmed_mean(x * to_five, trim)
        except ConfigError as error:
            raise ConfigError(f"calibrate: {Expression(expression).name}: {error}") from None
        frames[Expression(expression)] = int(x.shape[0])
    calibration = ExpressionCalibration(templates=templates, frames=frames, trim=trim)
    cand = np.array([AU_NAMES.index(c) for c in candidates])
    neutral = templates[Expression.NEUTRAL]
    rules = []
    for expression in (Expression.SURPRISE, Expression.SAD, Expression.HAPPY):
        if expression not in templates:
            continue
        response = calibration.response(expression)[cand]
        order = cand[np.argsort(-response, kind="stable")]
        chosen = [int(i) for i in order[:n_action_units] if templates[expression][i] > neutral[i]]
        n_k = float(np.mean(neutral[chosen])) if chosen else 0.0
        e_k = float(np.mean(templates[expression][chosen])) if chosen else 0.0
        if not chosen or e_k - n_k < min_response:
            raise ConfigError(
                f"calibrate: {expression.name} frames do not differ from neutral frames "
                f"(largest mean response {e_k - n_k:.3f} < {min_response:g}); record a "
                "clearer expression"
            )
        rules.append(
            ExpressionRule(
                expression,
                tuple(AU_NAMES[i] for i in chosen),
                neutral=n_k,
                expressed=e_k,
            )
        )
    return rules, calibration


def calibration_samples(
    track: OpenFaceTrack, windows: Mapping[Expression, Iterable[tuple[float, float]]]
) -> dict[Expression, FloatArray]:
    """Collect the valid frames of a track that fall in time windows, per expression.

    Args:
        track: A track with AU columns.
        windows: Per expression, ``(start, stop)`` intervals [s] (start inclusive,
            stop exclusive).

    Returns:
        Per expression, the AU intensities of its frames, shape (N, 17).

    Raises:
        DataError: If the track has no AU columns.
    """
    if track.au_intensity is None:
        raise DataError(f"calibration_samples: {track.path} has no AU columns")
    out: dict[Expression, FloatArray] = {}
    for expression, spans in windows.items():
        mask = np.zeros(len(track), dtype=bool)
        for start, stop in spans:
            mask |= (track.timestamp >= start) & (track.timestamp < stop)
        out[Expression(expression)] = np.asarray(track.au_intensity[mask & track.valid])
    return out
