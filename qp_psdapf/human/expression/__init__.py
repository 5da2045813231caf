r"""Facial expression from OpenFace action units (paper, Sec. III-B, Table I).

The paper recognises three expressions from the sum of three characteristic
action units (AUs) each, and calls every other face neutral:

===========  ======================
Happy        AU06 + AU07 + AU12
Sad          AU04 + AU15 + AU17
Surprise     AU01 + AU02 + AU25
===========  ======================

It gives no thresholds. Here each expression :math:`k` has a rule
(:class:`ExpressionRule`): its AU set :math:`S_k`, the mean intensity
:math:`n_k` those AUs show on the person's neutral face and the mean
:math:`e_k` they show when the expression is posed. A frame's score is the
mean intensity of the set, normalised between the two,

.. math::

    s_k = \frac{1}{|S_k|} \sum_{i \in S_k} \frac{5}{\sigma}\, \mathrm{AU}_i, \qquad
    z_k = \frac{s_k - n_k}{e_k - n_k},

(:math:`\sigma` the AU scale of the source, 5 for OpenFace, 1 for rescaled
files). Expression :math:`k` *fires* when :math:`z_k \ge 1/2` (its AUs are
closer to the posed template than to neutral); the frame shows the firing
expression with the largest excess intensity over its threshold,

.. math::

    E = \arg\max_{k:\, z_k \ge 1/2} \; (z_k - \tfrac12)(e_k - n_k),

and is neutral when none fires. (With the default rules all spans
:math:`e_k - n_k` are equal and this is :math:`\arg\max_k z_k`; after a
calibration in which one expression barely differs from neutral, comparing
normalised scores would let that expression win on any face.)

**Default thresholds** (:data:`PAPER_RULES`): the paper's AU sets with
:math:`n_k = 0` and :math:`e_k = 2`, so an expression is detected when its three
AUs average at least 1.0. OpenFace's 0–5 intensities follow the FACS A–E scale
(1 = A "trace", 2 = B "slight"); the default thus asks for "slight" evidence
as the template and decides at "trace". This comes from the FACS scale, not
from data: no labelled faces were used to choose it.

**Per-person calibration** (:meth:`ExpressionClassifier.calibrate`) follows the
paper: record frames of each expression and of the neutral face, drop each AU's
maximum and minimum, average the rest (:func:`trimmed_mean`), and keep for each
expression the three AUs that respond most relative to neutral; :math:`n_k` and
:math:`e_k` are then the neutral and expression templates' means over those AUs.

**Smoothing** (streaming :meth:`ExpressionClassifier.update`, whole-track
:meth:`ExpressionClassifier.classify_track`): the scores are median-filtered over
the last three valid frames (one outlier frame cannot move a median of three),
then pass a hysteresis band (enter an expression at
:math:`z \ge 1/2 + h`, leave it below :math:`1/2 - h`) and a dwell time (a new
expression must be proposed for ``onset_time`` before it is adopted, a return to
neutral for ``release_time``). Entering an abnormal expression is quicker than
leaving it: the abnormal state slows the robot, which is the cautious side.

Output: the expression, the paper's :math:`E_x` (0 for neutral, 1 otherwise, and 1
for a lost face), and a confidence :math:`\mathrm{clip}(1/2 + m, 0, 1)` where
:math:`m` is how far the deciding score lies beyond the decision point in
template units (:math:`z_E - 1/2` for an expression :math:`E`,
:math:`1/2 - \max_k z_k` for neutral): 0.5 on the boundary, 1 at the template.

Modules: :mod:`~.rules` (:class:`ExpressionRule`, :data:`PAPER_RULES`),
:mod:`~.results` (:class:`ExpressionResult`, :class:`ExpressionTrack`),
:mod:`~.scale` (:func:`detect_au_scale`), :mod:`~.calibration` (templates and
calibrated rules), :mod:`~.smoothing` (the streaming filter) and
:mod:`~.classifier` (:class:`ExpressionClassifier`).
"""

from __future__ import annotations

from .calibration import (
    CALIBRATION_CANDIDATES,
    ExpressionCalibration,
    calibrated_rules,
    calibration_samples,
    trimmed_mean,
)
from .classifier import ExpressionClassifier
from .results import ExpressionResult, ExpressionTrack
from .rules import DECISION_POINT, PAPER_RULES, ExpressionRule
from .scale import detect_au_scale
from .smoothing import ExpressionSmoother

__all__ = [
    "CALIBRATION_CANDIDATES",
    "DECISION_POINT",
    "PAPER_RULES",
    "ExpressionCalibration",
    "ExpressionClassifier",
    "ExpressionResult",
    "ExpressionRule",
    "ExpressionSmoother",
    "ExpressionTrack",
    "calibrated_rules",
    "calibration_samples",
    "detect_au_scale",
    "trimmed_mean",
]
