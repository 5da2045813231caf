r"""What reading one OpenFace frame costs: ``HumanStateEstimator.update``, timed per frame.

The frames are those the closed loop hands the controller: the synthetic face of the
``head_turn`` and ``facial`` scenarios (three seeds each, their whole duration at
30 Hz). Each repetition feeds every episode's frames to a fresh estimator, as the
controller reads them (``now`` one frame's latency after the capture), and takes the
median time per frame; the least of the repetitions' medians is the cost on a quiet
machine. The face states are hashed, so two versions can be checked to give the same
states while their costs are compared.

Usage::

    python experiments/face_frame_cost.py --repeats 15     # about 5 s
"""

from __future__ import annotations

import argparse
import hashlib
import time

import numpy as np

from qp_psdapf.human import HumanStateEstimator, OpenFaceFrame
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario

LATENCY = 0.033  # [s] the synthetic camera's


def episodes(seeds: int = 3) -> list[list[OpenFaceFrame]]:
    """The face frames of ``seeds`` ``head_turn`` and ``facial`` episodes."""
    out = []
    for scenario in ("head_turn", "facial"):
        for seed in range(seeds):
            spec = build_scenario(scenario, seed, ScenarioOptions())
            out.append(list(spec.face.frames(-1.0, spec.duration)))  # type: ignore[attr-defined]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=15, help="repetitions (>= 1)")
    parser.add_argument("--seeds", type=int, default=3, help="episodes per scenario (>= 1)")
    args = parser.parse_args()
    if args.repeats < 1 or args.seeds < 1:
        parser.error("--repeats and --seeds must be >= 1")
    frames = episodes(args.seeds)
    digest = hashlib.sha1()
    medians = []
    for repeat in range(args.repeats):
        times = []
        for episode in frames:
            estimator = HumanStateEstimator()
            for frame in episode:
                start = time.perf_counter()
                s = estimator.update(frame, now=frame.t + LATENCY)
                times.append(time.perf_counter() - start)
                if repeat == 0:
                    digest.update(
                        repr(
                            (s.t, s.valid, int(s.expression), s.e_x, s.expression_confidence,
                             s.attention, s.a_h, s.turn_angles.tolist(),
                             s.turn_direction.tolist(), s.turn_rate, s.lost_reason)
                        ).encode()
                    )  # fmt: skip
        medians.append(float(np.median(times)) * 1e6)
    count = sum(len(e) for e in frames)
    print(
        f"{count} frames; a frame's read: {min(medians):.1f} µs (least of {args.repeats} "
        f"medians; median of them {np.median(medians):.1f} µs); states sha1 "
        f"{digest.hexdigest()[:16]}"
    )


if __name__ == "__main__":
    main()
