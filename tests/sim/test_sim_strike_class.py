"""The safety model's guarantees over the whole class of strikes of seed 0.

And, for strikes slower than the suite's (0.1 m/s, every direction, aim and fault), that
none comes within ``d_min`` at all.

Every direction and aim, every peak speed of the suite (0.5-2.0 m/s), every perception
fault: 280 strikes, run as ``experiments/strike_suite.py --seeds 1 --methods qp_psdapf``
runs them, each below ``d_min`` judged by the evasion oracle. DESIGN.md's first two
guarantees, checked on all of them at once:

1. no strike the arm could have escaped (``avoidable``) goes below ``d_min``;
2. where one could not be escaped, the arm is not moving towards the hand at contact.

It fails on a controller that lets one through: with the hand tracker's
``acceleration_noise`` at 12 m/s² (5 by default) two strikes of seed 0 (``left`` and
``headon`` at the path, 2 m/s, noise) are judged avoidable (checked). Seeds 1-9 tilt and
shift these strikes; the suite's results there are in ``docs/results.md`` (a few near
misses at seeds 5-9 are judged avoidable).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from qp_psdapf.qp import ControllerConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "experiments"))
import strike_suite


def test_no_strike_of_seed_0_that_could_be_escaped_gets_through_and_none_is_met_closing():
    cases = strike_suite.cases(
        [0],
        list(strike_suite.FAULTS),
        list(strike_suite.SPEEDS),
        list(strike_suite.STRIKE_DIRECTIONS),
    )
    assert len(cases) == 280
    rows = strike_suite.run_all(cases, ("qp_psdapf",), {}, jobs=2)
    assert len(rows) == len(cases)
    d_min = ControllerConfig().separation.d_min
    below = [r for r in rows if r["min_separation_m"] < d_min]
    # Every episode below d_min was judged, and none could have been escaped.
    assert all(r["avoidable"] in ("true", "false") for r in below)
    avoidable = [
        f"{r['direction']} {r['aim']} {r['speed']} {r['fault']}: {r['min_separation_m']:.4f} m"
        for r in below
        if r["avoidable"] == "true"
    ]
    assert not avoidable, avoidable
    # Where it could not be escaped: still or leaving at the smallest separation.
    closing = [float(r["contact_closing_speed"]) for r in below]
    assert all(math.isfinite(c) and c <= 0.0 for c in closing), closing
    # The class is not trivial: some strikes do come within d_min (the hand faster than
    # the arm), so the oracle and the closing speed were exercised.
    assert below


def test_no_slow_strike_of_seed_0_comes_within_d_min():
    # A hand at 0.1 m/s never outruns the arm, however the perception fails. Without
    # the rows' carry-on (the arm measured closing faster than commanded) an escape from
    # a still hand's path ran on into its forearm: `person path 0.1` went to 4.5 cm
    # (and 4.4 with dropout), the servos carrying the arm on after the command turned.
    cases = strike_suite.cases(
        [0], list(strike_suite.FAULTS), [0.1], list(strike_suite.STRIKE_DIRECTIONS)
    )
    assert len(cases) == 70
    rows = strike_suite.run_all(cases, ("qp_psdapf",), {}, jobs=2)
    assert len(rows) == len(cases)
    d_min = ControllerConfig().separation.d_min
    below = [
        f"{r['direction']} {r['aim']} {r['fault']}: {r['min_separation_m']:.4f} m"
        for r in rows
        if not r["min_separation_m"] >= d_min
    ]
    assert not below, below
