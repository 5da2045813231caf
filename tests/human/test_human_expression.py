"""The expression classifier: the paper's table, calibration, AU scale, smoothing, hysteresis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _human_synth import Synth

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.human import (
    AU_NAMES,
    PAPER_RULES,
    Expression,
    ExpressionClassifier,
    ExpressionRule,
    OpenFaceFrame,
    calibration_samples,
    detect_au_scale,
    read_openface,
    trimmed_mean,
)

HAPPY_AUS = ("AU06_r", "AU07_r", "AU12_r")
SAD_AUS = ("AU04_r", "AU15_r", "AU17_r")
SURPRISE_AUS = ("AU01_r", "AU02_r", "AU25_r")


def au(**values: float) -> np.ndarray:
    """An AU vector with the named AUs set (``AU06=1.5``) and the rest 0."""
    v = np.zeros(len(AU_NAMES))
    for name, value in values.items():
        v[AU_NAMES.index(f"{name}_r")] = value
    return v


def with_level(names: tuple[str, ...], level: float) -> np.ndarray:
    v = np.zeros(len(AU_NAMES))
    for n in names:
        v[AU_NAMES.index(n)] = level
    return v


# ------------------------------------------------------------------ the table and defaults


def test_default_rules_are_the_papers_table() -> None:
    table = {r.expression: set(r.action_units) for r in PAPER_RULES}
    assert table == {
        Expression.HAPPY: set(HAPPY_AUS),
        Expression.SAD: set(SAD_AUS),
        Expression.SURPRISE: set(SURPRISE_AUS),
    }
    assert all(r.threshold == 1.0 for r in PAPER_RULES)


def test_scores_and_decision_hand_computed() -> None:
    c = ExpressionClassifier()
    # happy AUs (1.5, 1.5, 0.0): mean 1.0, z = (1.0 - 0) / 2 = 0.5 -> fires, confidence 0.5
    frames = np.stack(
        [
            au(AU06=1.5, AU07=1.5, AU12=0.0),
            au(AU06=0.9, AU07=0.9, AU12=0.9),
            au(AU04=3.0, AU15=3.0, AU17=0.6),
        ]
    )
    z = c.scores(frames)
    idx = {e: k for k, e in enumerate(c.expressions)}
    assert z[0, idx[Expression.HAPPY]] == pytest.approx(0.5)
    assert z[1, idx[Expression.HAPPY]] == pytest.approx(0.45)
    assert z[2, idx[Expression.SAD]] == pytest.approx(1.1)
    r = c.classify(frames)
    assert list(r.expression) == [Expression.HAPPY, Expression.NEUTRAL, Expression.SAD]
    assert list(r.e_x) == [1, 0, 1]
    np.testing.assert_allclose(r.confidence, [0.5, 0.55, 1.0])


def test_au_scale_one_gives_the_same_decisions() -> None:
    frames = np.stack([au(AU06=1.6, AU07=0.9, AU12=0.6), au(AU01=2, AU02=2, AU25=2), au(AU12=0.3)])
    five = ExpressionClassifier().classify(frames)
    one = ExpressionClassifier(au_scale=1.0).classify(frames / 5.0)
    np.testing.assert_array_equal(five.expression, one.expression)
    np.testing.assert_allclose(five.confidence, one.confidence)


def test_detect_au_scale() -> None:
    assert detect_au_scale([[0.2, 1.0], [0.0, 0.5]]) == 1.0
    assert detect_au_scale([[0.2, 1.3], [np.nan, 0.5]]) == 5.0


def test_larger_intensity_excess_wins_between_firing_expressions() -> None:
    rules = (
        ExpressionRule(Expression.SAD, ("AU04_r",), neutral=0.0, expressed=0.6),
        ExpressionRule(Expression.HAPPY, ("AU12_r",), neutral=0.0, expressed=2.4),
    )
    # z_sad = 1.0 (excess 0.5 * 0.6 = 0.3), z_happy = 0.833 (excess 0.333 * 2.4 = 0.8)
    r = ExpressionClassifier(rules).classify(au(AU04=0.6, AU12=2.0))
    assert r.expression[0] == Expression.HAPPY


def test_nan_rows_are_invalid_and_abnormal() -> None:
    r = ExpressionClassifier().classify(np.stack([au(), np.full(17, np.nan)]))
    assert list(r.valid) == [True, False]
    assert list(r.e_x) == [0, 1]
    assert r.confidence[1] == 0.0


@pytest.mark.parametrize(
    "kwargs",
    [
        {"au_scale": 0.0},
        {"hysteresis": 0.5},
        {"onset_time": -1.0},
        {"median_frames": 2},
        {"max_gap": 0.0},
    ],
)
def test_bad_settings(kwargs: dict[str, float]) -> None:
    with pytest.raises(ConfigError):
        ExpressionClassifier(**kwargs)  # type: ignore[arg-type]


def test_bad_rules() -> None:
    with pytest.raises(ConfigError, match="unknown action unit"):
        ExpressionRule(Expression.HAPPY, ("AU99_r",))
    with pytest.raises(ConfigError, match="must exceed"):
        ExpressionRule(Expression.HAPPY, ("AU12_r",), neutral=1.0, expressed=1.0)
    with pytest.raises(ConfigError, match="neutral"):
        ExpressionRule(Expression.NEUTRAL, ("AU12_r",))
    with pytest.raises(ConfigError, match="one rule per expression"):
        ExpressionClassifier((PAPER_RULES[0], PAPER_RULES[0]))


# ------------------------------------------------------------------ calibration


def test_trimmed_mean_drops_max_and_min_per_column() -> None:
    x = np.array([[1.0, 5.0], [2.0, 5.0], [3.0, 5.0], [10.0, 5.0]])
    np.testing.assert_allclose(trimmed_mean(x), [2.5, 5.0])
    np.testing.assert_allclose(trimmed_mean(x, trim=0), [4.0, 5.0])
    with pytest.raises(ConfigError, match="at least 3 frames"):
        trimmed_mean(x[:2])
    with pytest.raises(ConfigError, match="NaN"):
        trimmed_mean(np.array([[np.nan], [1.0], [2.0]]))


def calibration_set() -> dict[Expression, np.ndarray]:
    neutral = np.stack(
        [
            au(AU12=0.1, AU04=0.2),
            au(AU12=0.1, AU04=0.2),
            au(AU12=0.1, AU04=0.2),
            au(AU12=4.0, AU04=0.2),
        ]
    )
    # happy: AU12 3 (outliers 5 and 0 are dropped), AU06 2, AU25 1; AU45 (blink) is no candidate
    happy = np.stack(
        [
            au(AU12=3.0, AU06=2.0, AU25=1.0, AU45=4.0),
            au(AU12=3.0, AU06=2.0, AU25=1.0, AU45=4.0),
            au(AU12=3.0, AU06=2.0, AU25=1.0, AU45=4.0),
            au(AU12=5.0, AU06=2.0, AU25=1.0, AU45=4.0),
            au(AU12=0.0, AU06=2.0, AU25=1.0, AU45=4.0),
        ]
    )
    sad = np.stack([au(AU04=1.2, AU15=0.8, AU17=0.5, AU01=0.3)] * 3)
    return {Expression.NEUTRAL: neutral, Expression.HAPPY: happy, Expression.SAD: sad}


def test_calibration_keeps_the_three_most_responsive_aus() -> None:
    c = ExpressionClassifier.calibrate(calibration_set())
    rules = {r.expression: r for r in c.rules}
    assert set(rules) == {Expression.HAPPY, Expression.SAD}
    happy = rules[Expression.HAPPY]
    # trimmed means: neutral AU12 = 0.1 (4.0 and one 0.1 dropped), happy AU12 = 3.0
    assert happy.action_units == ("AU12_r", "AU06_r", "AU25_r")
    assert happy.neutral == pytest.approx((0.1 + 0 + 0) / 3)
    assert happy.expressed == pytest.approx((3.0 + 2.0 + 1.0) / 3)
    sad = rules[Expression.SAD]
    # responses relative to neutral: AU04 1.0, AU15 0.8, AU17 0.5, AU01 0.3 -> the first three
    assert sad.action_units == ("AU04_r", "AU15_r", "AU17_r")
    assert sad.neutral == pytest.approx(0.2 / 3)
    assert sad.expressed == pytest.approx((1.2 + 0.8 + 0.5) / 3)
    assert c.calibration is not None
    np.testing.assert_allclose(
        c.calibration.response(Expression.SAD)[AU_NAMES.index("AU04_r")], 1.0
    )
    # the calibrated classifier recognises its own templates
    r = c.classify(
        np.stack([au(AU12=3.0, AU06=2.0, AU25=1.0), au(AU04=1.2, AU15=0.8, AU17=0.5), au(AU04=0.2)])
    )
    assert list(r.expression) == [Expression.HAPPY, Expression.SAD, Expression.NEUTRAL]


def test_calibration_on_rescaled_samples_matches() -> None:
    s = calibration_set()
    five = ExpressionClassifier.calibrate(s)
    one = ExpressionClassifier.calibrate({e: x / 5.0 for e, x in s.items()}, au_scale=1.0)
    for a, b in zip(five.rules, one.rules, strict=True):
        assert a.action_units == b.action_units
        assert a.expressed == pytest.approx(b.expressed)


def test_calibration_errors() -> None:
    s = calibration_set()
    with pytest.raises(ConfigError, match="neutral frames are required"):
        ExpressionClassifier.calibrate({Expression.HAPPY: s[Expression.HAPPY]})
    with pytest.raises(ConfigError, match=r"SAD.*at least 3 frames"):
        ExpressionClassifier.calibrate({**s, Expression.SAD: s[Expression.SAD][:2]})
    with pytest.raises(ConfigError, match="SURPRISE frames do not differ"):
        ExpressionClassifier.calibrate({**s, Expression.SURPRISE: s[Expression.NEUTRAL]})
    with pytest.raises(ConfigError, match="shape"):
        ExpressionClassifier.calibrate({**s, Expression.SAD: np.zeros((4, 5))})


def test_calibration_samples_selects_windows(tmp_path: Path) -> None:
    tr = read_openface(Synth(n=30, fps=10).write(tmp_path / "f.csv"))
    got = calibration_samples(
        tr, {Expression.NEUTRAL: [(0.0, 1.0)], Expression.HAPPY: [(1.0, 1.5), (2.5, 9.0)]}
    )
    assert got[Expression.NEUTRAL].shape == (10, 17)
    assert got[Expression.HAPPY].shape == (5 + 5, 17)


# ------------------------------------------------------------------ smoothing and hysteresis


def stream(
    c: ExpressionClassifier,
    levels: list[float],
    fps: float = 30.0,
    names: tuple[str, ...] = HAPPY_AUS,
) -> list[Expression]:
    """Feed frames whose happy AUs sit at the given levels; return the smoothed expressions."""
    out = []
    for k, level in enumerate(levels):
        frame = OpenFaceFrame.from_values(k / fps, au_intensity=with_level(names, level))
        out.append(c.update(frame).expression)
    return out


def test_one_noisy_frame_does_not_flip_the_expression() -> None:
    c = ExpressionClassifier()
    got = stream(c, [0.0] * 10 + [5.0] + [0.0] * 10)
    assert set(got) == {Expression.NEUTRAL}
    c = ExpressionClassifier()
    got = stream(c, [3.0] * 20 + [0.0] + [3.0] * 10)
    assert got[19:] == [Expression.HAPPY] * 12


def test_onset_and_release_times() -> None:
    c = ExpressionClassifier(onset_time=0.1, release_time=0.3)
    got = stream(c, [0.0] * 10 + [3.0] * 30 + [0.0] * 30)
    first_happy = got.index(Expression.HAPPY)
    # frame 10 enters the median at frame 11 (two of three), proposed from t = 11/30 s,
    # adopted once 0.1 s has passed: frame 14
    assert first_happy == 14
    last_happy = len(got) - 1 - got[::-1].index(Expression.HAPPY)
    # neutral proposed from frame 41 (median), released 0.3 s later: frame 50 is neutral
    assert last_happy == 49
    assert got[50:] == [Expression.NEUTRAL] * 20


def test_hysteresis_band_prevents_chatter() -> None:
    # mean 0.9 / 1.1 -> z 0.45 / 0.55, inside the band (0.4, 0.6): never enters from neutral ...
    c = ExpressionClassifier()
    assert set(stream(c, [0.9, 1.1] * 20)) == {Expression.NEUTRAL}
    # ... and never leaves once entered
    c = ExpressionClassifier()
    got = stream(c, [3.0] * 10 + [0.9, 1.1] * 20)
    assert got[10:] == [Expression.HAPPY] * 40
    # with no band and no dwell it follows the raw decision (the median of 3 still filters)
    c = ExpressionClassifier(hysteresis=0.0, onset_time=0.0, release_time=0.0, median_frames=1)
    got = stream(c, [0.9, 1.1] * 5)
    assert got == [Expression.NEUTRAL, Expression.HAPPY] * 5


def test_lost_and_out_of_order_frames_hold_the_expression() -> None:
    c = ExpressionClassifier()
    stream(c, [3.0] * 10)
    lost = c.update(OpenFaceFrame.from_values(0.5, success=0, au_intensity=np.zeros(17)))
    assert (lost.expression, lost.e_x, lost.confidence, lost.valid) == (
        Expression.HAPPY,
        1,
        0.0,
        False,
    )
    stale = c.update(OpenFaceFrame.from_values(0.1, au_intensity=np.zeros(17)))
    assert not stale.valid and c.current == Expression.HAPPY


def test_classify_track_equals_streaming(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    levels = np.repeat(rng.choice([0.0, 0.8, 1.6, 3.0], size=12), 6) + rng.normal(0, 0.2, 72)
    au_arr = np.zeros((72, 17))
    for name in HAPPY_AUS:
        au_arr[:, AU_NAMES.index(name)] = np.clip(levels, 0, 5).round(2)
    s = Synth(n=72, au=au_arr, success=np.where(np.arange(72) % 17 == 5, 0, 1))
    tr = read_openface(s.write(tmp_path / "f.csv"))
    c = ExpressionClassifier()
    whole = c.classify_track(tr)
    c2 = ExpressionClassifier()
    one_by_one = [c2.update(frame) for frame in tr]
    assert list(whole.expression) == [int(r.expression) for r in one_by_one]
    assert list(whole.valid) == [r.valid for r in one_by_one]
    np.testing.assert_allclose(whole.confidence, [r.confidence for r in one_by_one])
    assert len(set(whole.expression.tolist())) > 1  # the sequence really changes expression
    counts = whole.counts()
    assert sum(counts.values()) == int(tr.valid.sum())


def test_image_sequence_is_classified_frame_by_frame(tmp_path: Path) -> None:
    au_arr = np.stack([with_level(HAPPY_AUS, 3.0), with_level(SAD_AUS, 3.0), np.zeros(17)])
    tr = read_openface(Synth(n=3, au=au_arr, timestamp=np.zeros(3)).write(tmp_path / "s.csv"))
    r = ExpressionClassifier().classify_track(tr)
    assert list(r.expression) == [Expression.HAPPY, Expression.SAD, Expression.NEUTRAL]
