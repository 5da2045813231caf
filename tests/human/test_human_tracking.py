"""HandTracker: the Kalman filter, its outlier gate, latency and the reachable set on loss."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf import ConfigError
from qp_psdapf.human.tracking import HandTracker, TrackerConfig

RATE = 30.0  # camera frames per second


def _stream(tracker, velocity, seconds, noise=0.003, latency=0.033, seed=0, start=None):
    """Feed a constant-velocity hand; returns the last query time."""
    rng = np.random.default_rng(seed)
    p0 = np.array([1.0, 0.0, 0.9]) if start is None else start
    now = 0.0
    for k in range(round(seconds * RATE)):
        capture = k / RATE
        now = capture + latency
        tracker.update(capture, p0 + velocity * capture + rng.normal(0, noise, 3), now)
    return now, p0


def test_the_filter_recovers_a_constant_velocity_and_extrapolates_to_now():
    tracker = HandTracker()
    v = np.array([-0.6, 0.2, 0.0])
    now, p0 = _stream(tracker, v, 1.0)
    estimate = tracker.estimate(now)
    assert estimate.state == "tracking"
    assert np.linalg.norm(estimate.velocity - v) < 0.2  # 3 mm noise at 30 Hz
    # Where the hand is *now*, not where it was captured 33 ms ago.
    truth_now = p0 + v * now
    assert np.linalg.norm(estimate.position - truth_now) < 0.01
    assert np.linalg.norm(estimate.position - (truth_now - v * 0.033)) > 0.015
    assert estimate.radius == 0.0  # the usual latency: nothing unseen


def test_a_phantom_frame_is_gated_and_a_real_jump_is_believed_after_three():
    tracker = HandTracker()
    now, p0 = _stream(tracker, np.zeros(3), 0.5, noise=0.002)
    before = tracker.estimate(now).position
    phantom = p0 + np.array([-0.4, 0.0, 0.1])  # on the gripper, say
    assert not tracker.update(now, phantom, now + 0.033)
    after = tracker.estimate(now + 0.033).position
    assert np.linalg.norm(after - before) < 0.01
    assert tracker.rejected == 1
    # The same far position three frames in a row: the hand really is there.
    t = now
    accepted = []
    for _ in range(TrackerConfig().max_rejections - 1):
        t += 1 / RATE
        accepted.append(tracker.update(t, phantom, t + 0.033))
    assert accepted[-1] is True
    assert np.linalg.norm(tracker.estimate(t + 0.033).position - phantom) < 0.02


def test_phantoms_scattered_about_never_restart_the_track():
    """Three outliers in a row that no hand could have gone through one after another
    (each farther from the last than 2 m/s allows) are phantoms, not a hand that moved:
    the track stays on the hand."""
    tracker = HandTracker()
    now, p0 = _stream(tracker, np.zeros(3), 0.5, noise=0.002)
    t = now
    for offset in ([0.3, 0.0, 0.0], [-0.3, 0.1, 0.0], [0.0, -0.3, 0.2], [0.25, 0.25, 0.0]):
        t += 1 / RATE
        assert not tracker.update(t, p0 + np.array(offset), t + 0.033)
    estimate = tracker.estimate(t + 0.033)
    assert np.linalg.norm(estimate.position - p0) < 0.01
    t += 1 / RATE
    assert tracker.update(t, p0, t + 0.033)  # the hand again: believed at once


def test_a_frame_no_hand_could_have_reached_is_an_outlier_whatever_the_covariance():
    """A new track's covariance grows fast (1 m/s of velocity doubt), so after a few
    gated frames the filter's gate alone would take a frame 0.4 m off; 2 m/s for the
    0.1 s since the last accepted frame reaches 0.23 m at most: it is gated."""
    tracker = HandTracker()
    p0 = np.array([0.6, 0.0, 0.8])
    assert tracker.update(0.0, p0)
    assert not tracker.update(0.1, p0 + np.array([0.4, 0.0, 0.0]))
    assert tracker.update(0.2, p0 + np.array([0.3, 0.0, 0.0]))  # 1.5 m/s: a hand can


def test_a_track_on_one_frame_keeps_room_for_the_outlier_that_contradicts_it():
    """The first frame may itself be the phantom: when the next is an outlier, the
    hand's room reaches it, however far (a track on two or more frames bounds that by
    a hand's reach), and three frames of the hand restart the track there."""
    tracker = HandTracker()
    phantom, hand = np.array([0.6, 0.0, 0.8]), np.array([0.6, 0.45, 0.8])
    assert tracker.update(0.0, phantom, 0.033)
    t = 0.0
    for k in range(1, 4):
        t = k / RATE
        accepted = tracker.update(t, hand, t + 0.033)
        estimate = tracker.estimate(t + 0.033)
        assert np.linalg.norm(estimate.position - hand) <= estimate.radius + 0.01
    assert accepted and np.linalg.norm(tracker.estimate(t + 0.033).position - hand) < 0.01


def test_a_lost_track_found_again_keeps_its_room_until_a_second_frame():
    """After a dropout the first frame may be a phantom: the room still reaches where
    the hand could have gone, until a second frame confirms it; and if the next frame
    contradicts it (the hand where it was), that frame is within the room."""
    for confirmed in (True, False):
        tracker = HandTracker()
        now, p0 = _stream(tracker, np.zeros(3), 0.5, noise=0.002)
        lost = tracker.estimate(now + 0.4)
        assert lost.state == "lost"
        t = now - 0.033 + 0.4
        found = p0 + np.array([0.0, 0.3, 0.0])
        assert tracker.update(t, found, t + 0.033)
        estimate = tracker.estimate(t + 0.033)
        assert estimate.state == "tracking"
        assert estimate.radius >= np.linalg.norm(lost.position - estimate.position) + lost.radius
        if confirmed:  # the hand stays there: within three frames, the room is gone
            for _ in range(3):
                t += 1 / RATE
                tracker.update(t, found, t + 0.033)
            assert tracker.estimate(t + 0.033).radius < 0.02
        else:  # the hand is where it was: inside the room
            t += 1 / RATE
            tracker.update(t, p0, t + 0.033)
            estimate = tracker.estimate(t + 0.033)
            assert np.linalg.norm(estimate.position - p0) <= estimate.radius


def test_latency_is_not_loss_but_adds_room_for_unseen_acceleration():
    config = TrackerConfig()
    tracker = HandTracker(config)
    latency = 0.1  # three times the usual
    now, _ = _stream(tracker, np.array([0.3, 0.0, 0.0]), 1.0, latency=latency)
    estimate = tracker.estimate(now)
    assert estimate.state == "tracking"  # frames keep arriving: not lost
    age = now - (round(1.0 * RATE) - 1) / RATE
    expected = 0.5 * config.max_acceleration * (age**2 - config.nominal_age**2)
    assert estimate.radius == pytest.approx(expected)
    assert tracker.delay(now) == pytest.approx(age)


def test_a_lost_track_grows_at_the_largest_hand_speed_from_where_it_was():
    config = TrackerConfig()
    tracker = HandTracker(config)
    v = np.array([-0.8, 0.0, 0.0])
    now, _ = _stream(tracker, v, 0.5)
    last = tracker.estimate(now)
    # Nothing arrives for 0.4 s.
    later = tracker.estimate(now + 0.4)
    assert later.state == "lost"
    assert later.lost_for == pytest.approx(0.4 - config.lost_after)
    seen_age = 0.033 + config.lost_after  # the measurement's age when the track was lost
    assert later.radius == pytest.approx(
        0.5 * config.max_acceleration * (seen_age**2 - config.nominal_age**2)
        + config.max_speed * (0.4 - config.lost_after),
        rel=1e-9,
    )
    assert np.all(later.velocity == 0.0)  # the centre of the reachable set stays put
    assert np.allclose(later.heading, last.velocity)  # but the way it was going is kept
    # It stays where it was when lost (moved on for lost_after only).
    assert np.linalg.norm(later.position - (last.position + v * config.lost_after)) < 0.02


def test_bad_measurements_are_ignored_and_a_new_tracker_knows_nothing():
    tracker = HandTracker()
    assert tracker.estimate(0.0).state == "none"
    assert math.isinf(tracker.estimate(0.0).radius)
    assert not tracker.update(0.0, [np.nan, 0.0, 1.0])
    assert not tracker.update(math.inf, [0.0, 0.0, 1.0])
    assert not tracker.update(0.0, [0.0, 1.0])
    assert tracker.update(0.1, [1.0, 0.0, 0.9])
    assert not tracker.update(0.05, [1.0, 0.0, 0.9])  # older than the last one
    assert not tracker.update(0.1, [1.0, 0.0, 0.9])  # the same frame again
    assert tracker.accepted == 1


@pytest.mark.parametrize(
    "field", ["measurement_noise", "acceleration_noise", "gate", "lost_after", "max_speed"]
)
def test_config_rejects_non_positive_values(field):
    with pytest.raises(ConfigError, match=field):
        TrackerConfig(**{field: 0.0})
    with pytest.raises(ConfigError):
        TrackerConfig(max_rejections=0)


def _with_phantoms(rng: np.random.Generator, p: np.ndarray, rate: float) -> np.ndarray:
    """A 3 mm-noise frame of the hand at ``p``, or (at ``rate``) the runner's outlier
    fault: a phantom anywhere within 0.5 m of it."""
    z = p + rng.normal(0.0, 0.003, 3)
    if rng.random() < rate:
        direction = rng.normal(size=3)
        z = p + direction / np.linalg.norm(direction) * 0.5 * rng.random() ** (1 / 3)
    return z


def test_phantoms_are_not_taken_for_noise():
    """The runner's outlier fault (5 % of frames a phantom anywhere within 0.5 m): over
    ten seconds and twenty streams the measured noise stays the configured 5 mm, though
    the phantoms that land inside the gate are believed."""
    worst = 0.0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        tracker = HandTracker()
        p = np.array([0.6, 0.0, 0.8])
        for k in range(300):
            tracker.update(k / RATE, _with_phantoms(rng, p, 0.05))
            if k > 30:
                worst = max(worst, tracker.noise)
    assert worst < 0.0065


def test_with_phantoms_the_hand_stays_in_its_room_once_the_track_has_two_frames():
    """The runner's outlier fault (a phantom anywhere within 0.5 m) at 5 % and 20 % of
    frames, 60 streams of 10 s each: once the track has two frames (the very first
    may be a phantom, and nothing tells it from the hand), the true hand is never more
    than 25 cm outside the estimate's room at 5 % (17 cm measured; 1.5 m before the
    reach checks: a track restarted at a phantom with the speed of two phantoms apart)
    and more than 5 cm outside in fewer than 20 frames (8; 52), at 20 % under 0.7 m
    (0.54; 3.1 m) and in fewer than 150 frames (93; 819)."""
    for rate, bound, frames in ((0.05, 0.25, 20), (0.2, 0.7, 150)):
        worst, outside = 0.0, 0
        for seed in range(60):
            rng = np.random.default_rng(seed)
            tracker = HandTracker()
            p = np.array([0.6, 0.0, 0.8])
            for k in range(300):
                tracker.update(k / RATE, _with_phantoms(rng, p, rate), k / RATE + 0.033)
                estimate = tracker.estimate(k / RATE + 0.033)
                if k >= 2 and tracker.accepted >= 2:
                    miss = np.linalg.norm(estimate.position - p) - estimate.radius
                    worst, outside = max(worst, miss), outside + (miss > 0.05)
        assert worst < bound and outside < frames, (rate, worst, outside)


def test_a_strike_from_rest_is_followed_even_when_its_frames_are_gated():
    """A hand at rest starts at 11 m/s² (a 2 m/s minimum-jerk strike) seen by a camera
    noisier than configured (1 cm): whether the filter follows the strike or gates its
    frames and restarts, by the fifth frame it has at least half the true speed."""
    worst = math.inf
    for seed in range(20):
        rng = np.random.default_rng(seed)
        tracker = HandTracker()
        p = np.array([0.6, 0.0, 0.8])
        for k in range(30):
            tracker.update(k / RATE, p + rng.normal(0.0, 0.01, 3))
        for j in range(1, 6):
            t = j / RATE
            z = p + np.array([0.0, 0.0, 0.5 * 11.0 * t * t]) + rng.normal(0.0, 0.01, 3)
            tracker.update((29 + j) / RATE, z)
        worst = min(worst, tracker.estimate((29 + 5) / RATE).velocity[2] / (11.0 * 5 / RATE))
    assert worst > 0.5


def _strike(start: np.ndarray, direction: np.ndarray, acceleration: float, t0: float):
    """A hand at rest at ``start`` that strikes along ``direction`` from ``t0`` [s], at
    ``acceleration`` [m/s²] up to 2 m/s."""
    unit = direction / np.linalg.norm(direction)
    ramp = 2.0 / acceleration

    def at(t: float) -> np.ndarray:
        s = max(t - t0, 0.0)
        gone = 0.5 * acceleration * s * s if s < ramp else 0.5 * 2.0 * ramp + 2.0 * (s - ramp)
        return start + unit * gone

    return at


@pytest.mark.parametrize("acceleration", [11.0, 20.0, 40.0])
def test_while_a_strike_frame_is_gated_the_hand_stays_in_its_room(acceleration):
    """A strike faster than the filter's model (at up to four times ``max_acceleration``)
    seen through 3 mm and 1 cm of noise, 33 ms late, queried at 100 Hz: while the
    newest frame was gated, the true hand is within the estimate's room, but for the
    frame's own noise (twice it, plus 5 mm: the separation's human-uncertainty term
    covers a frame's noise). The gated frame was the hand, and the hand went on from
    it: 8 to 13 cm outside when the room was only how far off the frame had been."""
    worst, gated_ticks = -math.inf, 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        direction = rng.normal(size=3)
        for noise in (0.003, 0.01):
            tracker = HandTracker()
            hand = _strike(np.array([0.6, 0.0, 0.8]), direction, acceleration, 1.0 + seed / 240)
            frame, believed = 0, True
            for tick in range(140):
                now = tick / 100
                while frame / RATE + 0.033 <= now + 1e-12:
                    capture = frame / RATE
                    believed = tracker.update(capture, hand(capture) + rng.normal(0, noise, 3), now)
                    frame += 1
                estimate = tracker.estimate(now)
                if not believed and estimate.state == "tracking":
                    gated_ticks += 1
                    miss = np.linalg.norm(estimate.position - hand(now)) - estimate.radius
                    worst = max(worst, miss - (2.0 * noise + 0.005))
    assert gated_ticks > 0
    assert worst < 0.0, worst


def test_the_delay_is_the_largest_age_over_the_window():
    """The sliding maximum against the plain one, over an irregular stream."""
    rng = np.random.default_rng(6)
    tracker = HandTracker()
    history = []
    t_capture = accepted = 0.0
    tracker.update(0.0, np.array([0.6, 0.0, 0.8]), 0.0)
    for k in range(1, 400):
        now = k * 0.01
        if rng.random() < 0.3:
            t_capture = max(t_capture, now - rng.uniform(0.0, 0.2))
            if tracker.update(t_capture, np.array([0.6, 0.0, 0.8]), now):
                accepted = t_capture
        delay = tracker.delay(now)
        history.append((now, max(now - accepted, 0.0)))
        window = [age for when, age in history if when >= now - 0.3]
        assert delay == pytest.approx(max(window))


@pytest.mark.parametrize("window", [1, 2, 7, 30])
def test_the_noise_is_the_median_of_the_last_window_of_innovations(window):
    """The measured noise variance is the median of the last ``noise_window`` accepted
    innovations (kept sorted as they come and go): it equals the median of the window
    sorted afresh at every frame, a camera that turns noisier is measured as noisier,
    and once it quietens down the noise returns to the configured one."""
    config = TrackerConfig(noise_window=window)
    tracker = HandTracker(config)
    rng = np.random.default_rng(window)
    p = np.array([0.6, 0.0, 0.8])
    noisy = 0.0
    before: list[float] = []
    for k in range(240):
        sigma = 0.012 if 60 <= k < 150 else 0.002
        accepted = tracker.update(k / RATE, p + rng.normal(0.0, sigma, 3))
        window_now = tracker.innovations
        assert len(window_now) == min(tracker.accepted - 1, window)
        if accepted and before:
            # Oldest first: the window moved by one, the newest innovation at its end.
            kept = before[1:] if len(before) == window else before
            assert window_now[:-1] == kept
        before = window_now
        if window_now:
            median = sorted(window_now)[len(window_now) // 2]
            assert tracker.measured_variance == max(median, 0.0)
        if 100 <= k < 150:
            noisy = max(noisy, tracker.noise)
    if window >= 7:
        assert noisy > 0.008
    assert tracker.noise < 0.006


@pytest.mark.parametrize("period", [0.01, 1e-4])
def test_the_delay_window_is_the_largest_age_and_never_less_when_it_is_full(period):
    """Every tick a frame whose age falls a little (each one stays in the window): at
    10 ms ticks the window holds them all and the answer is exact; at 0.1 ms it would
    need 3000 entries, more than it keeps, and the answer may only be larger."""
    tracker = HandTracker()
    history = []
    larger = 0
    for k in range(6000 if period < 1e-3 else 300):
        now = k * period
        age = 0.2 - 1e-6 * k + 0.01 * (k % 7 == 0)
        tracker.update(now - age, np.array([0.6, 0.0, 0.8]), now)
        accepted = tracker.estimate(now).age
        history.append((now, accepted))
        exact = max(a for when, a in history if when >= now - 0.3)
        delay = tracker.delay(now)
        assert delay >= exact - 1e-15
        if period >= 1e-3:
            assert delay == exact
        larger += delay > exact
    assert (larger > 0) == (period < 1e-3)
    with pytest.raises(ConfigError):
        tracker.delay(1.0, window=-0.1)


@pytest.mark.parametrize("field", ["noise_window", "max_rejections"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), 2.0, 10**9, True])
def test_the_counts_must_be_sane_integers(field, value):
    """A NaN max_rejections never restarted a track (no count reaches NaN); a float or
    huge noise window failed when the tracker allocated it."""
    with pytest.raises(ConfigError, match=field):
        TrackerConfig(**{field: value})
