"""Measure the human-state code on the real data of ../shared/data (see docs/human_state.md).

    python experiments/human_state_eval.py [--data DIR] [--out results/human_state_eval.json]

1. the OpenFace reader on every file under openface/ and labelled_au/;
2. the expression classifier on the labelled stills (per-class recall), with the
   default thresholds and with a per-person calibration fitted on the long video
   of subject 01 (session 1); plus, as a same-person check, that calibration on
   the subject's session-2 windows;
3. the head-turn detector on facsvatar/head_test_openface2_full.csv;
4. ArmMotionModel against constant velocity at a 0.5 s horizon on the ICL Kinect
   wrist trajectories (test split; no head pose there, so only the motion
   extrapolation is measured).

The data folder is ``$QP_PSDAPF_DATA`` or ``<repo>/../shared/data``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import (
    ArmMotionModel,
    AttentionCalibration,
    AttentionEstimator,
    ConstantVelocityPredictor,
    Expression,
    ExpressionClassifier,
    HumanStateEstimator,
    backward_velocity,
    calibration_samples,
    read_openface,
    summarise,
)

REPO = Path(__file__).resolve().parents[1]

# Subject 01's emotion order per session (OrdemSessoes.txt) and the windows used for
# calibration: [onset + 3 s, onset + 15 s) for each posed expression, and 25-65 s (before
# the first prompt at 85 s, after the first 25 s of settling in) for the neutral face.
SESSION_ORDER = {
    "s1": ["happiness", "disgust", "sadness", "deboche", "anger", "surprise", "fear"],
    "s2": ["anger", "deboche", "sadness", "happiness", "surprise", "disgust", "fear"],
}
WINDOW = (3.0, 15.0)
NEUTRAL_WINDOW = (25.0, 65.0)
LABEL_TO_EXPRESSION = {
    "happiness": Expression.HAPPY,
    "sadness": Expression.SAD,
    "surprise": Expression.SURPRISE,
    "neutral": Expression.NEUTRAL,
}

HORIZON_S = 0.5
ICL_RATE_HZ = 20.0  # README: "~20 Hz"; the data has no timestamps
CV_WINDOW = 2  # backward difference over 2 samples (0.1 s)
MOVING_SPEED = 0.05  # [m/s] below this the hand has no direction to extrapolate along


def data_dir(override: str | None) -> Path:
    if override:
        return Path(override)
    env = os.environ.get("QP_PSDAPF_DATA")
    return Path(env) if env else REPO / ".." / "shared" / "data"


def parse_onset(text: str) -> float:
    """'m,ss' with a trailing zero dropped ('2,3' = 2:30, '3,02' = 3:02) -> seconds."""
    minutes, seconds = text.strip().split(",")
    if len(seconds) == 1:
        seconds += "0"
    return 60.0 * int(minutes) + int(seconds)


def onsets(folder: Path, session: str) -> dict[str, float]:
    times = [
        parse_onset(ln)
        for ln in (folder / f"Tempos01br_{session}.csv").read_text().split("\n")
        if ln.strip()
    ]
    return dict(zip(SESSION_ORDER[session], times, strict=True))


# ---------------------------------------------------------------------------- 1. reader


def eval_reader(root: Path) -> list[dict[str, Any]]:
    rows = []
    for path in sorted(
        [*(root / "openface").rglob("*.csv"), *(root / "labelled_au").rglob("*.csv")]
    ):
        rel = str(path.relative_to(root))
        try:
            tr = read_openface(path)
        except InputFileError as error:
            rows.append({"file": rel, "error": error.reason})
            continue
        groups = [
            name
            for name, present in (
                ("AU", tr.au_intensity is not None),
                ("gaze" + ("*" if tr.gaze_angle_derived else ""), tr.gaze_angle is not None),
                ("R", tr.head_rotation is not None),
                ("T", tr.head_translation is not None),
            )
            if present
        ]
        rows.append(
            {
                "file": rel,
                "frames": len(tr),
                "valid": int(tr.valid.sum()),
                "lost_fraction": tr.lost_fraction,
                "columns": "+".join(groups),
                "face_id": tr.face_id,
                "stills": tr.is_image_sequence,
            }
        )
    return rows


# ---------------------------------------------------------------------------- 2. expression


def recall_table(classifier: ExpressionClassifier, stills: Path) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for csv in sorted(stills.glob("*.csv")):
        label = csv.stem
        tr = read_openface(csv)
        r = classifier.classify(tr.au_intensity[tr.valid])
        n = int(r.valid.sum())
        row: dict[str, float] = {"n": n, "abnormal_rate": float(np.mean(r.e_x[r.valid]))}
        for e in Expression:
            row[e.name.lower()] = int(np.count_nonzero(r.expression[r.valid] == e))
        if label in LABEL_TO_EXPRESSION:
            target = LABEL_TO_EXPRESSION[label]
            hits = row["neutral"] if target == Expression.NEUTRAL else row[target.name.lower()]
            row["recall"] = hits / n
        out[label] = row
    return out


def eval_expression(root: Path) -> dict[str, Any]:
    folder = root / "labelled_au" / "tejada_long_video_subject01"
    video = read_openface(folder / "01nathalia18.csv")
    s1 = onsets(folder, "s1")
    windows = {
        LABEL_TO_EXPRESSION[label]: [(s1[label] + WINDOW[0], s1[label] + WINDOW[1])]
        for label in ("happiness", "sadness", "surprise")
    }
    windows[Expression.NEUTRAL] = [NEUTRAL_WINDOW]
    samples = calibration_samples(video, windows)
    calibrated = ExpressionClassifier.calibrate(samples)
    stills = root / "labelled_au" / "tejada_emotion_frames"
    result: dict[str, Any] = {
        "calibration_windows_s": {e.name.lower(): w for e, w in windows.items()},
        "calibration_frames": {e.name.lower(): len(x) for e, x in samples.items()},
        "calibrated_rules": [
            {
                "expression": r.expression.name.lower(),
                "action_units": list(r.action_units),
                "neutral": r.neutral,
                "expressed": r.expressed,
                "threshold": r.threshold,
            }
            for r in calibrated.rules
        ],
        "default": recall_table(ExpressionClassifier(), stills),
        "calibrated": recall_table(calibrated, stills),
    }
    # Same person, session 2 (README: the session-2 onsets fit less well; an interpretation).
    s2 = onsets(folder, "s2")
    same: dict[str, dict[str, float]] = {}
    for name, classifier in (("default", ExpressionClassifier()), ("calibrated", calibrated)):
        smoothed = classifier.classify_track(video)
        for label in ("happiness", "sadness", "surprise"):
            t0 = s2[label]
            mask = (
                (video.timestamp >= t0 + WINDOW[0])
                & (video.timestamp < t0 + WINDOW[1])
                & smoothed.valid
            )
            target = LABEL_TO_EXPRESSION[label]
            same.setdefault(label, {"onset_s": t0, "frames": int(mask.sum())})[name] = float(
                np.mean(smoothed.expression[mask] == target)
            )
    result["same_person_session2"] = same
    return result


# ---------------------------------------------------------------------------- 3. head turns


def eval_head_turns(root: Path) -> dict[str, Any]:
    path = root / "openface" / "facsvatar" / "head_test_openface2_full.csv"
    track = read_openface(path)
    t = track.timestamp
    out: dict[str, Any] = {"file": str(path.relative_to(root)), "frames": len(track)}
    for name, calibration in (
        ("default centre (0)", AttentionCalibration()),
        ("centre = median of 0-2 s", AttentionCalibration.from_track(track, 0.0, 2.0)),
    ):
        summary = summarise(track, HumanStateEstimator(attention=AttentionEstimator(calibration)))
        events = []
        for e in summary.attention_events:
            m = (t >= e.start) & (t <= e.end)
            yaw = np.degrees(track.head_rotation[m, 1])
            pitch = np.degrees(track.head_rotation[m, 0])
            events.append(
                {
                    "start_s": e.start,
                    "end_s": e.end,
                    "cause": e.cause,
                    "direction": e.direction,
                    "peak_A_h_deg": math.degrees(e.peak_angle),
                    "yaw_range_deg": [float(yaw.min()), float(yaw.max())],
                    "pitch_range_deg": [float(pitch.min()), float(pitch.max())],
                }
            )
        out[name] = events
    # What the file shows: 0.5 s means of yaw and pitch where either exceeds 15 degrees.
    visible = []
    for s in np.arange(0.0, t[-1], 0.5):
        m = (t >= s) & (t < s + 0.5)
        yaw = float(np.degrees(track.head_rotation[m, 1].mean()))
        pitch = float(np.degrees(track.head_rotation[m, 0].mean()))
        if abs(yaw) > 15 or abs(pitch) > 15:
            visible.append({"t_s": float(s), "yaw_deg": yaw, "pitch_deg": pitch})
    out["visible_turns_0.5s_means"] = visible
    return out


# ---------------------------------------------------------------------------- 4. prediction


def load_icl(root: Path) -> dict[str, list[np.ndarray]]:
    path = root / "hand_motion" / "icl_intent_traj_kinect" / "DERIVED_human_kinect_traj.csv"
    d = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    out: dict[str, list[np.ndarray]] = {}
    for split in ("train", "valid", "test"):
        m = d["split"] == split
        idx = d["traj_index"][m]
        xyz = np.stack([d["x"][m], d["y"][m], d["z"][m]], axis=1) / 100.0  # cm -> m
        step = d["step"][m]
        trajs = []
        for k in np.unique(idx):
            sel = idx == k
            order = np.argsort(step[sel])
            trajs.append(xyz[sel][order])
        out[split] = trajs
    return out


def prediction_cases(
    trajs: list[np.ndarray], window: int = CV_WINDOW, start: int = CV_WINDOW
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (P_t, v_t, P_{t+h}) with t >= start and t + h inside the trajectory."""
    h = round(HORIZON_S * ICL_RATE_HZ)
    p_now, v_now, p_future = [], [], []
    for traj in trajs:
        if len(traj) <= start + h:
            continue
        times = np.arange(len(traj)) / ICL_RATE_HZ
        v = backward_velocity(traj, times, window)
        ks = np.arange(start, len(traj) - h)
        p_now.append(traj[ks])
        v_now.append(v[ks])
        p_future.append(traj[ks + h])
    return np.concatenate(p_now), np.concatenate(v_now), np.concatenate(p_future)


def arm_model_prediction(
    model: ArmMotionModel, p: np.ndarray, v: np.ndarray, a_h: float
) -> np.ndarray:
    """P_pre with the hand's direction of motion standing in for the head-turn direction."""
    speed = np.linalg.norm(v, axis=1, keepdims=True)
    moving = speed[:, 0] >= MOVING_SPEED
    direction = np.where(moving[:, None], v / np.maximum(speed, 1e-12), 0.0)
    pred = model.predicted_hand_position(p, direction, np.full(len(p), a_h))
    return np.where(moving[:, None], pred, p)


def eval_prediction(root: Path) -> dict[str, Any]:
    data = load_icl(root)
    p, v, future = prediction_cases(data["test"])
    moving = np.linalg.norm(v, axis=1) >= MOVING_SPEED
    # Fit the one coefficient that can be fitted without head data on the train split:
    # alpha (beta = 0) by least squares along the direction of motion.
    tp, tv, tf = prediction_cases(data["train"])
    tm = np.linalg.norm(tv, axis=1) >= MOVING_SPEED
    u = tv[tm] / np.linalg.norm(tv[tm], axis=1, keepdims=True)
    alpha_fit = float(np.mean(np.sum(u * (tf[tm] - tp[tm]), axis=1)))
    cv = ConstantVelocityPredictor(horizon=HORIZON_S)
    default = ArmMotionModel()
    fitted = ArmMotionModel(alpha=alpha_fit, beta=0.0)
    predictors: dict[str, np.ndarray] = {
        "hold (P_t)": p,
        "constant velocity": cv.predicted_hand_position(p, v),
    }
    for deg in (22.0, 45.0, 90.0):
        d = (
            default.displacement(math.radians(deg))
            if default.form == "fitted"
            else default.p_max * deg / 90.0
        )
        predictors[f"ArmMotionModel default, A_h={deg:.0f} deg ({100 * float(d):.0f} cm)"] = (
            arm_model_prediction(default, p, v, math.radians(deg))
        )
    predictors[f"ArmMotionModel alpha fitted on train ({100 * alpha_fit:.1f} cm, beta=0)"] = (
        arm_model_prediction(fitted, p, v, math.pi / 2)
    )
    rows = {}
    for name, pred in predictors.items():
        err = np.linalg.norm(pred - future, axis=1)
        rows[name] = {
            "mean_error_cm": 100 * float(err.mean()),
            "median_error_cm": 100 * float(np.median(err)),
            "mean_error_moving_cm": 100 * float(err[moving].mean()),
        }
    travel = np.linalg.norm(future - p, axis=1)
    # Sensitivity of the baseline to its velocity window (same cases: t >= 5 everywhere).
    sensitivity = {}
    for window in (1, 2, 3, 5):
        sp, sv, sf = prediction_cases(data["test"], window=window, start=5)
        sensitivity[f"{window} samples ({1000 * window / ICL_RATE_HZ:.0f} ms)"] = 100 * float(
            np.linalg.norm(cv.predicted_hand_position(sp, sv) - sf, axis=1).mean()
        )
    sensitivity["hold, same cases"] = 100 * float(np.linalg.norm(sp - sf, axis=1).mean())
    return {
        "cv_window_sensitivity_mean_error_cm": sensitivity,
        "split": "test (actor B)",
        "trajectories": len(data["test"]),
        "cases": len(p),
        "moving_cases": int(moving.sum()),
        "horizon_s": HORIZON_S,
        "assumed_rate_hz": ICL_RATE_HZ,
        "mean_travel_in_horizon_cm": 100 * float(travel.mean()),
        "alpha_fit_m": alpha_fit,
        "predictors": rows,
    }


# ---------------------------------------------------------------------------- report


def print_report(r: dict[str, Any]) -> None:
    print("== 1. OpenFace reader ==")
    for row in r["reader"]:
        if "error" in row:
            print(f"  {row['file']:<68} REJECTED: {row['error']}")
        else:
            stills = "  stills" if row["stills"] else ""
            print(
                f"  {row['file']:<68} {row['frames']:6d} frames, {row['valid']:6d} valid "
                f"({100 * row['lost_fraction']:4.1f} % lost)  {row['columns']}{stills}"
            )
    e = r["expression"]
    print("\n== 2. Expression classifier on the labelled stills (recall) ==")
    print(f"  calibration frames (subject 01, session 1): {e['calibration_frames']}")
    for rule in e["calibrated_rules"]:
        print(
            f"  calibrated {rule['expression']:<9} {'+'.join(rule['action_units']):<22} "
            f"neutral {rule['neutral']:.2f}  expressed {rule['expressed']:.2f}  "
            f"threshold {rule['threshold']:.2f}"
        )
    head = f"  {'class':<11}{'n':>4}  {'default':>8}  {'calibrated':>10}"
    print(head + "   (neutral: recall of E_x = 0)")
    for label in ("happiness", "sadness", "surprise", "neutral"):
        d, c = e["default"][label], e["calibrated"][label]
        print(f"  {label:<11}{d['n']:>4}  {d['recall']:>8.2f}  {c['recall']:>10.2f}")
    print("  other classes, fraction with E_x = 1 (default / calibrated):")
    for label in ("anger", "disgust", "fear", "deboche"):
        d, c = e["default"][label], e["calibrated"][label]
        print(f"  {label:<11}{d['n']:>4}  {d['abnormal_rate']:>8.2f}  {c['abnormal_rate']:>10.2f}")
    print("  same person, session-2 windows (smoothed, frames labelled by onset):")
    for label, row in e["same_person_session2"].items():
        print(
            f"  {label:<11}{row['frames']:>4}  {row['default']:>8.2f}  {row['calibrated']:>10.2f}"
            f"   (onset {row['onset_s']:.0f} s)"
        )
    h = r["head_turns"]
    print(f"\n== 3. Head-turn detector on {h['file']} ==")
    for name in ("default centre (0)", "centre = median of 0-2 s"):
        print(f"  {name}: {len(h[name])} events")
        for ev in h[name]:
            yaw, pitch = ev["yaw_range_deg"], ev["pitch_range_deg"]
            print(
                f"    {ev['start_s']:6.2f}-{ev['end_s']:6.2f} s  {ev['cause']:<9} "
                f"{ev['direction']:<5} peak A_h {ev['peak_A_h_deg']:5.1f} deg  "
                f"yaw {yaw[0]:6.1f}..{yaw[1]:5.1f}  pitch {pitch[0]:6.1f}..{pitch[1]:5.1f}"
            )
    print("  visible in the file (0.5 s means with |yaw| or |pitch| > 15 deg):")
    for v in h["visible_turns_0.5s_means"]:
        print(f"    t={v['t_s']:5.1f} s  yaw {v['yaw_deg']:6.1f}  pitch {v['pitch_deg']:6.1f}")
    p = r["prediction"]
    print(
        f"\n== 4. Hand prediction at {p['horizon_s']} s, ICL Kinect wrist, {p['split']}: "
        f"{p['trajectories']} trajectories, {p['cases']} cases ({p['moving_cases']} moving) =="
    )
    print(f"  mean hand travel over the horizon: {p['mean_travel_in_horizon_cm']:.1f} cm")
    print(f"  {'predictor':<62}{'mean':>7}{'median':>8}{'moving':>8}  [cm]")
    for name, row in p["predictors"].items():
        errors = (row["mean_error_cm"], row["median_error_cm"], row["mean_error_moving_cm"])
        print(f"  {name:<62}{errors[0]:7.1f}{errors[1]:8.1f}{errors[2]:8.1f}")
    print("  constant velocity, mean error by velocity window (cases with t >= 5):")
    for name, err in p["cv_window_sensitivity_mean_error_cm"].items():
        print(f"    {name:<26}{err:6.1f} cm")


def write_json(path: Path, payload: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(payload, f, indent=2, default=float)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--data", help="the shared data folder (default $QP_PSDAPF_DATA or ../shared/data)"
    )
    parser.add_argument(
        "--out", type=Path, help="also write the results as JSON here (e.g. results/...)"
    )
    args = parser.parse_args(argv)
    root = data_dir(args.data)
    if not root.is_dir():
        print(
            f"human_state_eval: data folder {root} is absent; set QP_PSDAPF_DATA", file=sys.stderr
        )
        return 2
    results = {
        "reader": eval_reader(root),
        "expression": eval_expression(root),
        "head_turns": eval_head_turns(root),
        "prediction": eval_prediction(root),
    }
    print_report(results)
    if args.out:
        write_json(args.out, results)
        print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
