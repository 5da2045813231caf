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

Modules: :mod:`~.model` (:class:`ArmMotionModel` and its defaults),
:mod:`~.calibration` (the binned fit, :class:`ArmCalibration`,
:func:`ordinary_least_squares`) and :mod:`~.file_format` (its JSON file).
"""

from __future__ import annotations

from .calibration import (
    BIN_CENTERS_DEG,
    BIN_WIDTH_DEG,
    ArmCalibration,
    fit_arm_line,
    ordinary_least_squares,
)
from .file_format import FILE_FORMAT, FILE_VERSION
from .model import (
    DEFAULT_ALPHA,
    DEFAULT_BETA,
    DEFAULT_MOVE_DURATION,
    HALF_PI,
    ArmMotionModel,
    DirectionSource,
    Form,
)

__all__ = [
    "BIN_CENTERS_DEG",
    "BIN_WIDTH_DEG",
    "DEFAULT_ALPHA",
    "DEFAULT_BETA",
    "DEFAULT_MOVE_DURATION",
    "FILE_FORMAT",
    "FILE_VERSION",
    "HALF_PI",
    "ArmCalibration",
    "ArmMotionModel",
    "DirectionSource",
    "Form",
    "fit_arm_line",
    "ordinary_least_squares",
]
