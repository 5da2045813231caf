"""Does the head turn predict where the hand goes? The arm-motion model on real recordings.

For every recording under ``../shared/data/hand_motion`` with both a head signal and a
hand track, each hand's position ``h`` seconds ahead (0.25, 0.5, 1.0 s) is predicted by

* ``hold``: where the hand is now;
* ``constant_velocity``: now plus the velocity of the last 0.1 s times ``h``;
* ``arm_model``: the paper's model (``ArmMotionModel``, default alpha, beta): while the
  head is turned past the attention threshold (22°), the hand moves by
  :math:`D_{arm}(A_h)` towards the side the head turned to (reached over the model's
  ``move_duration``, so ``min(1, h / move_duration)`` of it by the horizon); otherwise
  it holds;
* ``arm_model_fitted``: the same with alpha, beta fitted (least squares) on the
  training split.

What each set has: ``dynamic_handover_zed`` (10 recordings, 34 ZED keypoints: the head's
facing from the nose and the ears, both wrists of both people); ``kth_handovers`` (one
recording, OptiTrack: each person's head orientation and both hands);
``icl_human_assembly`` (wrists, elbows and shoulders: no head) and
``icl_intent_traj_kinect`` (the right wrist only) have no head signal and are left out.

Held-out split: ZED, fit on ``motion_normal_0..4``, test on the other five; KTH (one
recording, two people), fit on the giver, test on the taker. The turning angle is the
head's yaw relative to its facing at the start (the first 0.3 s).

    python experiments/prediction_eval.py [--data DIR]

Writes results/prediction_eval.json and prints the error table [cm].
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from _common import RESULTS, print_rows

from qp_psdapf.human import ArmMotionModel
from qp_psdapf.human.attention import HEAD_TURN_THRESHOLD

HORIZONS = (0.25, 0.5, 1.0)
PREDICTORS = ("hold", "constant_velocity", "arm_model", "arm_model_fitted")
ZED_FIT = tuple(f"motion_normal_{i}" for i in range(5))
# ZED BODY_34: wrists 7 and 14, nose 27, ears 29 and 31.
ZED_WRISTS, ZED_NOSE, ZED_EARS = (7, 14), 27, (29, 31)


class Track(NamedTuple):
    """One hand with its person's head turn."""

    name: str
    t: np.ndarray  # [s], (N,)
    hand: np.ndarray  # [m], (N, 3)
    turn: np.ndarray  # A_h [rad], + = the person's left, (N,)
    left: np.ndarray  # the person's left at the start, horizontal unit vector, (3,)


def _yaw(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[..., 1], v[..., 0])


def _turn(yaw: np.ndarray, t: np.ndarray) -> np.ndarray:
    reference = float(np.median(yaw[t - t[0] <= 0.3]))
    return np.asarray(np.angle(np.exp(1j * (yaw - reference))))


def _left(facing_yaw: float) -> np.ndarray:
    return np.array([-math.sin(facing_yaw), math.cos(facing_yaw), 0.0])


def zed_tracks(folder: Path) -> list[tuple[str, Track]]:
    """``(recording, track)`` for both wrists of both people of every ZED recording."""
    data = np.load(folder / "DERIVED_motions_subset_float32.npz", allow_pickle=False)
    out = []
    for name in [str(n) for n in data["names"]]:
        for who in ("giver", "receiver"):
            pose = np.asarray(data[f"{name}__pose_{who}"], dtype=float)
            t = np.arange(pose.shape[0]) / 30.0
            ears = 0.5 * (pose[:, ZED_EARS[0]] + pose[:, ZED_EARS[1]])
            yaw = _yaw(pose[:, ZED_NOSE] - ears)
            turn = _turn(yaw, t)
            left = _left(float(np.median(yaw[t <= 0.3])))
            for wrist in ZED_WRISTS:
                track = Track(f"{name}/{who}/wrist{wrist}", t, pose[:, wrist], turn, left)
                out.append((name, track))
    return out


def _rotations(q: np.ndarray, scalar_first: bool) -> np.ndarray:
    w, x, y, z = q.T if scalar_first else q[:, [3, 0, 1, 2]].T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        1,
    )


def _head_yaw_change(q: np.ndarray) -> np.ndarray:
    """The head's yaw relative to its first sample [rad], in the quaternion convention
    whose relative rotations are closest to turns about the vertical."""
    best, best_residual = None, math.inf
    for scalar_first in (True, False):
        r = _rotations(q / np.linalg.norm(q, axis=1, keepdims=True), scalar_first)
        relative = r @ r[0].T
        yaw = np.arctan2(relative[:, 1, 0], relative[:, 0, 0])
        residual = float(np.mean(np.abs(relative[:, 2, 2] - 1.0)))
        if residual < best_residual:
            best, best_residual = yaw, residual
    assert best is not None
    return best


def kth_tracks(folder: Path) -> list[tuple[str, Track]]:
    """``(person, track)`` for both hands of the giver and the taker."""

    def read(name: str) -> np.ndarray:
        return np.loadtxt(folder / f"{name}_pose_saved.csv", delimiter=",", skiprows=1)

    out = []
    heads = {who: read(f"{who}_head") for who in ("giver", "taker")}
    for who, partner in (("giver", "taker"), ("taker", "giver")):
        head = heads[who]
        t = np.arange(head.shape[0]) / 120.0
        towards = heads[partner][0, :3] - head[0, :3]
        facing = math.atan2(towards[1], towards[0])
        turn = _turn(_head_yaw_change(head[:, 3:]), t)
        for hand in ("RHand", "LHand"):
            track = Track(f"kth/{who}/{hand}", t, read(f"{who}_{hand}")[:, :3], turn, _left(facing))
            out.append((who, track))
    return out


def predict(track: Track, h: float, predictor: str, model: ArmMotionModel) -> np.ndarray:
    """Predicted hand positions at ``t + h`` for every tick (NaN where not defined)."""
    t, hand = track.t, track.hand
    if predictor == "hold":
        return hand
    if predictor == "constant_velocity":
        lag = max(1, round(0.1 / float(np.median(np.diff(t)))))
        velocity = np.full_like(hand, np.nan)
        velocity[lag:] = (hand[lag:] - hand[:-lag]) / (t[lag:] - t[:-lag])[:, None]
        return hand + velocity * h
    turned = np.abs(track.turn) >= HEAD_TURN_THRESHOLD
    side = np.sign(track.turn)[:, None] * track.left[None, :]
    reach = model.displacement(track.turn) * min(1.0, h / model.move_duration)
    return hand + np.where(turned[:, None], side * reach[:, None], 0.0)


def errors(track: Track, h: float, predictor: str, model: ArmMotionModel) -> np.ndarray:
    """Prediction errors [m] at every tick whose horizon is inside the recording."""
    later = np.searchsorted(track.t, track.t + h - 1e-9)
    valid = later < track.t.size
    guess = predict(track, h, predictor, model)[valid]
    error = np.linalg.norm(guess - track.hand[later[valid]], axis=1)
    return error[np.isfinite(error)]


def fit(tracks: list[Track]) -> ArmMotionModel:
    """alpha, beta by least squares: the displacement along the turn's side over
    ``move_duration`` against |A_h|, at the ticks turned past the threshold."""
    base = ArmMotionModel()
    angles, moves = [], []
    for track in tracks:
        later = np.searchsorted(track.t, track.t + base.move_duration - 1e-9)
        ok = (later < track.t.size) & (np.abs(track.turn) >= HEAD_TURN_THRESHOLD)
        side = np.sign(track.turn[ok])[:, None] * track.left[None, :]
        moved = track.hand[later[ok]] - track.hand[ok]
        angles.append(np.abs(track.turn[ok]))
        moves.append(np.maximum(np.einsum("ij,ij->i", moved, side), 0.0))
    a, d = np.concatenate(angles), np.concatenate(moves)
    if a.size < 2 or np.ptp(a) == 0.0:
        return base
    beta, alpha = np.polyfit(a, d, 1)
    if alpha + beta * math.pi / 2 <= 0.0:
        return ArmMotionModel(alpha=float(max(d.mean(), 1e-3)), beta=0.0, form="fitted")
    return ArmMotionModel(alpha=float(alpha), beta=float(beta), form="fitted")


def evaluate(dataset: str, test: list[Track], fitted: ArmMotionModel) -> list[dict[str, Any]]:
    """One row per test track group and horizon: the mean error of each predictor [cm]."""
    paper = ArmMotionModel()
    rows = []
    for h in HORIZONS:
        row: dict[str, Any] = {"dataset": dataset, "horizon_s": h}
        turned = np.concatenate([np.abs(tr.turn) >= HEAD_TURN_THRESHOLD for tr in test])
        row["turned_share"] = round(float(turned.mean()), 3)
        for predictor in PREDICTORS:
            model = fitted if predictor == "arm_model_fitted" else paper
            e = np.concatenate([errors(tr, h, predictor, model) for tr in test])
            row[f"{predictor}_cm"] = round(100.0 * float(e.mean()), 2)
        rows.append(row)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(os.environ.get("QP_PSDAPF_DATA", RESULTS.parents[1] / "shared" / "data"))
    parser.add_argument("--data", type=Path, default=default)
    args = parser.parse_args()
    folder = args.data / "hand_motion"
    if not folder.is_dir():
        print(f"no hand_motion data under {args.data} (set QP_PSDAPF_DATA)")
        return 2
    rows, models = [], {}
    zed = zed_tracks(folder / "dynamic_handover_zed")
    zed_model = fit([tr for name, tr in zed if name in ZED_FIT])
    models["dynamic_handover_zed"] = zed_model.to_dict()
    rows += evaluate("dynamic_handover_zed", [tr for n, tr in zed if n not in ZED_FIT], zed_model)
    kth = kth_tracks(folder / "kth_handovers")
    kth_model = fit([tr for who, tr in kth if who == "giver"])
    models["kth_handovers"] = kth_model.to_dict()
    rows += evaluate("kth_handovers", [tr for who, tr in kth if who == "taker"], kth_model)
    print_rows(rows, list(rows[0]))
    out = RESULTS / "prediction_eval.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"rows": rows, "fitted": models}, indent=2) + "\n")
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
