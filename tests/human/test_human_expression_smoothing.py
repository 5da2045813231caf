"""The compiled expression filter against a plain-Python statement of the same rules.

The reference below is the streaming filter as the module docstring of
``qp_psdapf.human.expression.smoothing`` states it (a deque of the last valid frames,
``sorted`` medians, the hysteresis band, the dwell times), written for readability.
The compiled step must give the same expression, E_x, confidence and filtered scores,
to the bit, on every frame of long random streams: stale and lost frames, long gaps,
non-finite scores, even and odd median windows, rules of unequal spans.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from qp_psdapf.core.exceptions import DataError
from qp_psdapf.human import AU_NAMES, Expression, ExpressionClassifier, ExpressionRule
from qp_psdapf.human.expression import ExpressionSmoother
from qp_psdapf.human.expression.classifier import frame_scores

DP = 0.5
EPS = 1e-9
EXPRESSIONS = (Expression.HAPPY, Expression.SAD, Expression.SURPRISE)


class ReferenceSmoother:
    """The filter of the module docstring, in plain Python."""

    def __init__(self, spans, hysteresis, onset, release, frames, max_gap):  # type: ignore[no-untyped-def]
        self.spans, self.h, self.onset, self.release = list(spans), hysteresis, onset, release
        self.max_gap = max_gap
        self.buffer: deque[list[float]] = deque(maxlen=frames)
        self.current, self.candidate, self.since = Expression.NEUTRAL, None, 0.0
        self.last_t: float | None = None

    def propose(self, z: list[float]) -> Expression:
        best, best_excess = -1, -math.inf
        for k, zk in enumerate(z):
            if zk >= DP + self.h and (zk - DP) * self.spans[k] > best_excess:
                best, best_excess = k, (zk - DP) * self.spans[k]
        if self.current != Expression.NEUTRAL:
            c = EXPRESSIONS.index(self.current)
            if z[c] >= DP - self.h:
                if best >= 0 and best != c and best_excess > (z[c] - DP) * self.spans[c]:
                    return EXPRESSIONS[best]
                return self.current
        return EXPRESSIONS[best] if best >= 0 else Expression.NEUTRAL

    def step(self, t: float, zs: list[float] | None) -> tuple:  # type: ignore[type-arg]
        stale = self.last_t is not None and t <= self.last_t
        if zs is None or not all(math.isfinite(v) for v in zs) or stale:
            return (self.current, 1, 0.0, False, [math.nan] * len(EXPRESSIONS))
        if self.last_t is not None and t - self.last_t > self.max_gap:
            self.buffer.clear()
            self.candidate = None
        self.last_t = t
        self.buffer.append(list(zs))
        n, m = len(self.buffer), len(self.buffer) // 2
        z_med = []
        for column in zip(*self.buffer, strict=True):
            ordered = sorted(column)
            z_med.append(ordered[m] if n % 2 else 0.5 * (ordered[m - 1] + ordered[m]))
        proposal = self.propose(z_med)
        if proposal == self.current:
            self.candidate = None
        else:
            if self.candidate != proposal:
                self.candidate, self.since = proposal, t
            needed = self.release if proposal == Expression.NEUTRAL else self.onset
            if t - self.since >= needed - EPS:
                self.current, self.candidate = proposal, None
        if self.current == Expression.NEUTRAL:
            margin = DP - max(z_med)
        else:
            margin = z_med[EXPRESSIONS.index(self.current)] - DP
        confidence = min(1.0, max(0.0, 0.5 + margin))
        return (self.current, int(self.current != Expression.NEUTRAL), confidence, True, z_med)


def random_stream(rng: np.random.Generator, n: int) -> list[tuple[float, list[float] | None]]:
    """Frames at about 30 Hz with dwell-length runs of one expression, and every fault."""
    out: list[tuple[float, list[float] | None]] = []
    t = 0.0
    level = rng.uniform(-0.5, 1.5, 3)
    for _ in range(n):
        event = rng.uniform()
        if event < 0.03:
            t -= rng.uniform(0.0, 0.1)  # stale: not after the last valid frame
        elif event < 0.05:
            t += rng.uniform(0.5, 2.0)  # a gap that restarts the filter
        else:
            t += rng.choice([1 / 30, 1 / 15, 0.1])
        if rng.uniform() < 0.1:
            level = rng.uniform(-0.5, 1.5, 3)
        z = list(level + rng.normal(0.0, 0.15, 3))
        if rng.uniform() < 0.03:
            z[int(rng.integers(3))] = float(rng.choice([math.nan, math.inf]))
        out.append((t, None if rng.uniform() < 0.05 else [float(v) for v in z]))
    return out


@pytest.mark.parametrize("frames", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("hysteresis", [0.0, 0.1, 0.3])
def test_compiled_filter_equals_the_reference(frames: int, hysteresis: float) -> None:
    rng = np.random.default_rng(frames * 10 + int(hysteresis * 10))
    spans = (2.0, 1.3, 0.7)
    settings = dict(onset_time=0.1, release_time=0.3, median_frames=frames, max_gap=0.5)
    got = ExpressionSmoother(EXPRESSIONS, spans, hysteresis=hysteresis, **settings)  # type: ignore[arg-type]
    want = ReferenceSmoother(spans, hysteresis, 0.1, 0.3, frames, 0.5)
    seen = set()
    for t, zs in random_stream(rng, 1500):
        r = got.step(t, zs)
        expression, e_x, confidence, valid, z_med = want.step(t, zs)
        assert (r.expression, r.e_x, r.confidence, r.valid) == (expression, e_x, confidence, valid)
        np.testing.assert_array_equal(r.scores, np.array(z_med))
        assert got.current == want.current
        seen.add(expression)
    assert seen == {Expression.NEUTRAL, *EXPRESSIONS}  # the streams reach every expression


def test_lost_frames_and_bad_scores_leave_the_state() -> None:
    s = ExpressionSmoother(
        EXPRESSIONS, (2.0, 2.0, 2.0), hysteresis=0.1, onset_time=0.0, release_time=0.0,
        median_frames=1, max_gap=0.5,
    )  # fmt: skip
    assert s.step(0.0, [1.0, 0.0, 0.0]).expression == Expression.HAPPY
    for t, zs in ((0.0, [0.0, 1.0, 0.0]), (0.1, [math.nan, 1.0, 0.0]), (0.2, None)):
        r = s.step(t, zs)
        assert not r.valid and r.e_x == 1 and r.confidence == 0.0
        assert np.isnan(r.scores).all() and s.current == Expression.HAPPY
    with pytest.raises(DataError, match="3 scores"):
        s.step(0.3, [1.0, 0.0])
    # the refused frame did not move the clock on: a frame at 0.3 s is still taken
    assert s.step(0.3, [0.0, 1.0, 0.0]).expression == Expression.SAD


def test_frame_scores_equal_a_plain_sum_and_the_vectorised_scores() -> None:
    rules = (
        ExpressionRule(Expression.HAPPY, ("AU06_r", "AU07_r", "AU12_r"), 0.3, 2.2),
        ExpressionRule(Expression.SAD, ("AU04_r", "AU15_r"), 0.1, 1.7),
        ExpressionRule(Expression.SURPRISE, ("AU01_r", "AU02_r", "AU25_r", "AU26_r"), 0.0, 2.0),
    )
    c = ExpressionClassifier(rules, au_scale=1.0)
    rng = np.random.default_rng(3)
    out = np.zeros(3)
    for _ in range(200):
        au = rng.uniform(0.0, 1.0, len(AU_NAMES))
        frame_scores(au, c._rule_columns, c._neutral, c._span, c._to_five, out)
        values = au.tolist()
        plain = [
            (sum(values[AU_NAMES.index(a)] for a in r.action_units) / len(r.action_units) * 5.0
             - r.neutral) / (r.expressed - r.neutral)
            for r in rules
        ]  # fmt: skip
        assert out.tolist() == plain
        np.testing.assert_allclose(out, c.scores(au), rtol=0.0, atol=1e-12)
    with pytest.raises(DataError, match="17 values"):
        c._frame_scores(np.zeros(16))
