"""Real hand trajectories: readers, bad files, the table transform, the replayed person.

The real recordings are read from ``<repo>/../shared/data/hand_motion`` (or
``$QP_PSDAPF_DATA/hand_motion``) and never copied; those tests skip when the folder
is absent. Malformed files are generated in ``tmp_path``.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest
from _sim_synth import write_openface

from qp_psdapf.core.exceptions import ConfigError, InputFileError
from qp_psdapf.human import Expression, read_openface
from qp_psdapf.sim.data import (
    DYNAMIC_HANDOVER_ZED,
    ICL_HUMAN_ASSEMBLY,
    ICL_INTENT_TRAJ_KINECT,
    KTH_HANDOVERS,
    MIN_HAND_HEIGHT,
    PLAIN_CSV,
    TABLE_POINT,
    HandTrajectory,
    ReplayedPerson,
    TableTransform,
    detect_kind,
    read_hand_data,
    to_table_frame,
)
from qp_psdapf.sim.face import face_truth
from qp_psdapf.sim.person import DEFAULT_ELBOW_OFFSET, DEFAULT_HEAD, FACING_QUAT

REPO = Path(__file__).resolve().parents[2]


def _data_root() -> Path:
    override = os.environ.get("QP_PSDAPF_DATA")
    return Path(override) if override else REPO.parent / "shared" / "data"


@pytest.fixture(scope="module")
def hand_motion() -> Path:
    path = _data_root() / "hand_motion"
    if not path.is_dir():
        pytest.skip(
            f"real hand-motion folder {path} is absent (set QP_PSDAPF_DATA to the shared data)"
        )
    return path


def _check_table_frame(traj: HandTrajectory) -> None:
    """Over the table in front of the person, above the top, forearm pointing back."""
    moved = to_table_frame(traj)
    hand = moved.hand
    assert hand[:, 2].min() >= MIN_HAND_HEIGHT - 1e-9
    centre = 0.5 * (hand.min(axis=0) + hand.max(axis=0))
    assert centre[:2] == pytest.approx(TABLE_POINT[:2])
    assert np.all(hand[:, 0] > 0.6) and np.all(hand[:, 0] < 1.30)
    assert np.all(np.abs(hand[:, 1]) < 0.6)
    extent = float(np.ptp(hand[:, 2]))  # rigid: a tall motion stays tall
    assert hand[:, 2].max() <= max(1.1, MIN_HAND_HEIGHT + extent) + 1e-9
    # the main horizontal motion runs along world y
    spread = hand[:, :2] - hand[:, :2].mean(axis=0)
    assert np.var(spread[:, 1]) >= np.var(spread[:, 0]) - 1e-12
    if moved.elbow is not None:
        assert float(np.mean(moved.elbow[:, 0] - hand[:, 0])) > 0.0
    # rigid: distances between samples are preserved
    d0 = np.linalg.norm(traj.hand[1:] - traj.hand[:-1], axis=1)
    d1 = np.linalg.norm(hand[1:] - hand[:-1], axis=1)
    assert np.allclose(d0, d1)
    assert np.array_equal(moved.t, traj.t)


def _check_basic(traj: HandTrajectory, rate: float, elbow: bool) -> None:
    assert traj.t[0] == 0.0 and np.all(np.diff(traj.t) > 0)
    assert np.allclose(np.diff(traj.t), 1.0 / rate)
    assert traj.hand.shape == (len(traj), 3) and np.all(np.isfinite(traj.hand))
    assert np.all(np.abs(traj.hand) < 3.0)  # metres, not millimetres or centimetres
    assert (traj.elbow is not None) == elbow
    if traj.elbow is not None:
        forearm = np.median(np.linalg.norm(traj.elbow - traj.hand, axis=1))
        assert 0.15 < forearm < 0.35
    assert not traj.hand.flags.writeable


# ------------------------------------------------------------------ real recordings


def test_kth_handover(hand_motion: Path) -> None:
    folder = hand_motion / "kth_handovers"
    assert detect_kind(folder) == KTH_HANDOVERS
    traj = read_hand_data(folder)
    _check_basic(traj, 120.0, elbow=True)
    assert len(traj) == 801 and traj.duration == pytest.approx(800 / 120)
    assert "giver_RHand" in traj.source
    same = read_hand_data(folder / "giver_head_pose_saved.csv")  # any file: the giver's right
    assert np.array_equal(same.hand, traj.hand)
    assert traj.hand[:, 2].min() > 0.7  # z up, hand at table height
    taker = read_hand_data(folder / "taker_LHand_pose_saved.csv")
    assert "taker_LHand" in taker.source and not np.array_equal(taker.hand, traj.hand)
    left = read_hand_data(folder, side="left")
    assert "giver_LHand" in left.source
    _check_table_frame(traj)


def test_icl_human_assembly(hand_motion: Path) -> None:
    files = sorted((hand_motion / "icl_human_assembly").glob("Task*.txt"))
    assert files
    for path in files:
        assert detect_kind(path) == ICL_HUMAN_ASSEMBLY
        traj = read_hand_data(path)
        _check_basic(traj, 30.0, elbow=True)
        # camera optical frame to z-up: the elbow is above the wrist, the person far (+X)
        assert np.median(traj.elbow[:, 2] - traj.hand[:, 2]) > 0.0  # type: ignore[index]
        assert np.median(traj.hand[:, 0]) > 0.5
        _check_table_frame(traj)
    slow = read_hand_data(files[0], rate=15.0)
    assert slow.duration == pytest.approx(2 * read_hand_data(files[0]).duration)
    left = read_hand_data(files[0], side="left")
    assert np.median(left.hand[:, 1]) < np.median(read_hand_data(files[0]).hand[:, 1])


def test_icl_intent_traj_kinect(hand_motion: Path) -> None:
    path = hand_motion / "icl_intent_traj_kinect" / "DERIVED_human_kinect_traj.csv"
    assert detect_kind(path) == ICL_INTENT_TRAJ_KINECT
    first = read_hand_data(path, index=0)
    last = read_hand_data(path, index=724)
    for traj in (first, last):
        _check_basic(traj, 20.0, elbow=False)
        assert np.all(np.abs(traj.hand) < 1.1)  # centimetres converted
        assert 10 <= len(traj) <= 267
        _check_table_frame(traj)
    assert "split train" in first.source and "split test" in last.source
    with pytest.raises(InputFileError, match="index 725 out of range"):
        read_hand_data(path, index=725)
    with pytest.raises(ConfigError):
        read_hand_data(path, side="left")


def test_dynamic_handover_zed(hand_motion: Path) -> None:
    path = hand_motion / "dynamic_handover_zed" / "DERIVED_motions_subset_float32.npz"
    assert detect_kind(path) == DYNAMIC_HANDOVER_ZED
    for index in range(10):
        traj = read_hand_data(path, index=index)
        _check_basic(traj, 30.0, elbow=True)
        assert 85 <= len(traj) <= 246
        _check_table_frame(traj)
    assert "motion_variation_1" in read_hand_data(path, index=9).source
    with pytest.raises(InputFileError, match="out of range"):
        read_hand_data(path, index=10)


# ------------------------------------------------------------------ bad files


def _kth(folder: Path, rows: list[str], header: str = "x,y,z,q0,q1,q2,q3") -> Path:
    folder.mkdir(exist_ok=True)
    path = folder / "giver_RHand_pose_saved.csv"
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


def test_malformed_kth_files(tmp_path: Path) -> None:
    good = "0.1,0.2,0.9,1,0,0,0"
    with pytest.raises(InputFileError) as err:
        read_hand_data(_kth(tmp_path / "a", [good], header="x,y,z"))
    assert err.value.line == 1 and "header" in err.value.reason
    with pytest.raises(InputFileError) as err:
        read_hand_data(_kth(tmp_path / "b", [good, "0.1,abc,0.9,1,0,0,0"]))
    assert (err.value.line, err.value.column) == (3, "2 (y)")
    assert "giver_RHand_pose_saved.csv:3:2 (y)" in str(err.value)
    with pytest.raises(InputFileError) as err:
        read_hand_data(_kth(tmp_path / "c", [good, "0.1,0.2"]))
    assert err.value.line == 3 and err.value.column == "3 (z)"
    folder = tmp_path / "d"
    _kth(folder, [good, good, good])
    (folder / "giver_RFArm_pose_saved.csv").write_text("x,y,z,q0,q1,q2,q3\n" + good + "\n")
    with pytest.raises(InputFileError, match="samples, but the hand file"):
        read_hand_data(folder)
    with pytest.raises(InputFileError, match="not a KTH"):
        read_hand_data(tmp_path / "c" / "..")


def test_malformed_icl_and_kinect_files(tmp_path: Path) -> None:
    row = " ".join(["0.1"] * 18)
    path = tmp_path / "trial.txt"
    path.write_text("\n".join([row, row, " ".join(["0.1"] * 17)]) + "\n")
    with pytest.raises(InputFileError) as err:
        read_hand_data(path, kind=ICL_HUMAN_ASSEMBLY)
    assert err.value.line == 3 and "expected 18 fields" in err.value.reason
    path.write_text("\n".join([row, row.replace("0.1", "x", 4)]) + "\n")
    with pytest.raises(InputFileError) as err:
        read_hand_data(path, kind=ICL_HUMAN_ASSEMBLY)
    assert err.value.line == 2 and err.value.column == "4 (R wrist x)"

    header = "split,traj_index,traj_id,action,step,x,y,z"
    kin = tmp_path / "kinect.csv"
    kin.write_text(f"{header}\ntrain,0,a,1,0,1,2,50\ntrain,0,a,1,2,1,2,50\n")
    with pytest.raises(InputFileError) as err:
        read_hand_data(kin)
    assert err.value.line == 3 and err.value.column == "5 (step)"
    kin.write_text(f"{header}\ntrain,0,a,1,0,1,2,50\ntrain,0,a,1,1,1,2\n")
    with pytest.raises(InputFileError) as err:
        read_hand_data(kin)
    assert err.value.line == 3 and err.value.column == "8 (z)"
    kin.write_text(f"{header}\ntrain,0,a,1,0,1,2,50\ntrain,0,a,1,1,1,2,51\ntrain,1,b,2,0,1,2,3\n")
    traj = read_hand_data(kin)
    assert len(traj) == 2 and traj.hand[1] == pytest.approx((0.51, 0.01, 0.02))
    with pytest.raises(InputFileError, match="2 trajectories"):
        read_hand_data(kin, index=2)


def test_malformed_npz_plain_and_unknown_files(tmp_path: Path) -> None:
    fake = tmp_path / "motions.npz"
    fake.write_text("not a zip")
    with pytest.raises(InputFileError, match="npz"):
        read_hand_data(fake)
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(InputFileError, match="names"):
        read_hand_data(tmp_path / "other.npz")
    np.savez(tmp_path / "bad.npz", names=np.array(["m"]), m__pose_giver=np.zeros((5, 3)))
    with pytest.raises(InputFileError, match="shape"):
        read_hand_data(tmp_path / "bad.npz")

    plain = tmp_path / "hand.csv"
    plain.write_text("t,hand_x,hand_y,hand_z\n0,1,0,0.9\n0.1,1,0.1,0.9\n0.1,1,0.2,0.9\n")
    with pytest.raises(InputFileError) as err:
        read_hand_data(plain)
    assert err.value.line == 4 and err.value.column == "1 (t)"
    plain.write_text("t,hand_x,hand_z\n0,1,0.9\n0.1,1,0.9\n")
    with pytest.raises(InputFileError, match="hand_y"):
        read_hand_data(plain, kind=PLAIN_CSV)

    unknown = tmp_path / "data.txt"
    unknown.write_text("hello world\n")
    with pytest.raises(InputFileError, match="unknown hand-data format"):
        read_hand_data(unknown)
    binary = tmp_path / "trial2.txt"
    binary.write_bytes(" ".join(["0.1"] * 18).encode() + b"\n\xff\xfe\n")
    with pytest.raises(InputFileError, match="UTF-8") as err:
        read_hand_data(binary)
    assert err.value.line == 2
    with pytest.raises(InputFileError, match="no such file"):
        read_hand_data(tmp_path / "missing.csv")
    with pytest.raises(ConfigError):
        read_hand_data(plain, kind="nope")


def test_missing_samples_are_trimmed_or_interpolated(tmp_path: Path) -> None:
    plain = tmp_path / "hand.csv"
    rows = [
        "t,hand_x,hand_y,hand_z,elbow_x,elbow_y,elbow_z",
        "0.0,nan,0,0.9,1.2,0,1.0",
        "0.1,1.0,0.0,0.9,1.2,0,1.0",
        "0.2,1.0,,0.9,nan,0,1.0",
        "0.3,1.0,0.2,0.9,1.2,0.2,1.0",
        "0.4,1.0,0.3,inf,1.2,0.3,1.0",
    ]
    plain.write_text("\n".join(rows) + "\n")
    traj = read_hand_data(plain)
    assert traj.t == pytest.approx([0.0, 0.1, 0.2])  # ends trimmed, time from 0
    assert traj.hand[1] == pytest.approx((1.0, 0.1, 0.9))  # interior gap interpolated
    assert traj.filled == 1 and "interpolated" in traj.source
    assert traj.elbow is not None and traj.elbow[1] == pytest.approx((1.2, 0.1, 1.0))
    plain.write_text("t,hand_x,hand_y,hand_z\n0,nan,0,1\n0.1,1,0,1\n0.2,nan,0,1\n")
    with pytest.raises(InputFileError, match="fewer than two finite"):
        read_hand_data(plain)


# ------------------------------------------------------------------ transform and replay


def _line(n: int = 50) -> HandTrajectory:
    """A hand sweeping 0.4 m along recording x at 0.5 m height, elbow behind it (-x... -y)."""
    s = np.linspace(0.0, 0.4, n)
    hand = np.stack([s, 0.05 * np.sin(8 * s), np.full(n, 0.5)], axis=1)
    elbow = hand + np.array([0.0, -0.25, 0.05])
    return HandTrajectory(np.arange(n) / 10.0, hand, elbow, "synthetic")


def test_table_transform_fit_rule() -> None:
    traj = _line()
    tf = TableTransform.fit(traj)
    moved = to_table_frame(traj, tf)
    span = moved.hand.max(axis=0) - moved.hand.min(axis=0)
    assert span[1] == pytest.approx(0.4, abs=0.01) and span[0] < 0.11  # x sweep -> world y
    assert moved.hand[:, 2] == pytest.approx(TABLE_POINT[2])  # flat: centred at 0.95 m
    assert moved.elbow is not None  # the forearm (recording -y) now points back, +x
    assert float(np.mean(moved.elbow[:, 0] - moved.hand[:, 0])) == pytest.approx(0.25, abs=1e-3)
    # without an elbow: the smaller of the two rotations
    bare = HandTrajectory(traj.t, traj.hand, None, "bare")
    assert abs(TableTransform.fit(bare).yaw) <= math.pi / 2 + 1e-9
    # a tall motion (0.5 m) centred at 0.95 m would dip to 0.70 m: lifted to 0.80 m
    tall = traj.hand.copy()
    tall[:, 2] = np.linspace(0.0, 0.5, len(tall))
    lifted = to_table_frame(HandTrajectory(traj.t, tall, None, "tall")).hand
    assert lifted[:, 2].min() == pytest.approx(MIN_HAND_HEIGHT)
    assert lifted[:, 2].max() == pytest.approx(MIN_HAND_HEIGHT + 0.5)
    slow = to_table_frame(traj, TableTransform(tf.yaw, tf.translation, time_scale=2.0))
    assert slow.duration == pytest.approx(2 * traj.duration)
    assert np.allclose(slow.hand, moved.hand)
    custom = TableTransform(yaw=math.pi / 2, translation=(1.0, 0.0, 0.0))
    assert custom.apply((1.0, 0.0, 0.0)) == pytest.approx((1.0, 1.0, 0.0))
    with pytest.raises(ConfigError):
        TableTransform(time_scale=0.0)


def test_hand_trajectory_validation() -> None:
    with pytest.raises(ConfigError):
        HandTrajectory(np.array([0.0, 0.0]), np.zeros((2, 3)), None, "x")
    with pytest.raises(ConfigError):
        HandTrajectory(np.array([0.0]), np.zeros((1, 3)), None, "x")
    with pytest.raises(ConfigError):
        HandTrajectory(np.array([0.0, 1.0]), np.zeros((2, 3)), np.zeros((3, 3)), "x")
    traj = HandTrajectory([0.0, 1.0], [[0, 0, 0], [0.3, 0.4, 0]], None, "x")
    assert traj.path_length == pytest.approx(0.5) and traj.mean_speed == pytest.approx(0.5)


def test_replayed_person_interpolates_and_holds() -> None:
    t = np.array([0.0, 1.0, 2.0])
    hand = np.array([[1.0, 0.0, 0.9], [1.0, 0.2, 0.9], [1.0, 0.2, 1.1]])
    person = ReplayedPerson(HandTrajectory(t, hand, None, "x"), offset=5.0)
    assert person.duration == pytest.approx(7.0)
    assert person.sample(0.0).hand == pytest.approx(hand[0])  # before: first sample
    mid = person.sample(5.5)
    assert mid.hand == pytest.approx((1.0, 0.1, 0.9))
    assert mid.hand_velocity == pytest.approx((0.0, 0.2, 0.0))
    assert mid.elbow - mid.hand == pytest.approx(DEFAULT_ELBOW_OFFSET)
    end = person.sample(100.0)
    assert end.hand == pytest.approx(hand[-1]) and end.hand_velocity == pytest.approx(0.0)
    assert end.expression == Expression.NEUTRAL and end.attentive
    assert end.head == pytest.approx(DEFAULT_HEAD) and end.head_quat == pytest.approx(FACING_QUAT)
    with_elbow = ReplayedPerson(HandTrajectory(t, hand, hand + np.array([0.2, 0.0, 0.1]), "x"))
    assert with_elbow.sample(0.5).elbow == pytest.approx((1.2, 0.1, 1.0))
    times = np.linspace(0.0, 7.0, 10_000).tolist()
    start = time.perf_counter()
    for x in times:
        person.sample(x)
    assert time.perf_counter() - start < 1.0  # smoke bound


def test_replayed_person_with_face_truth(tmp_path: Path) -> None:
    n = 60
    au = np.full((n, 17), 0.1)
    au[20:, [4, 5, 8]] = 2.5  # AU06, AU07, AU12: happy
    yaw = np.where(np.arange(n) >= 40, -0.6, 0.0)
    ts = [k / 30 for k in range(n)]
    track = read_openface(write_openface(tmp_path / "f.csv", ts, au=au, yaw=yaw))
    traj = _line()
    person = ReplayedPerson(to_table_frame(traj), truth=face_truth(track))
    late = person.sample(1.9)
    assert late.expression == Expression.HAPPY and not late.attentive
    assert late.turn_angle == pytest.approx(0.6, abs=0.05)
    face_dir = np.zeros(3)
    mujoco.mju_rotVecQuat(face_dir, np.array([1.0, 0.0, 0.0]), late.head_quat)
    assert face_dir[1] < -0.4  # turned to the person's left, world -y
    assert person.sample(0.1).expression == Expression.NEUTRAL
