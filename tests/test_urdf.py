"""The URDF reader: rotations agree with Pinocchio, errors name the file."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qp_psdapf import RobotModelError
from qp_psdapf.robot import find_tiago_urdf
from qp_psdapf.robot.pose import matrix_to_quat, rpy_to_matrix
from qp_psdapf.robot.urdf import read_urdf

angles = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(angles, angles, angles)
def test_rpy_matches_pinocchio(r, p, y):
    assert np.allclose(rpy_to_matrix([r, p, y]), pin.rpy.rpyToMatrix(r, p, y), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(angles, angles, angles)
def test_quaternion_round_trip(r, p, y):
    rot = rpy_to_matrix([r, p, y])
    w, x, yq, z = matrix_to_quat(rot)
    back = pin.Quaternion(w, x, yq, z).toRotationMatrix()
    assert np.allclose(back, rot, atol=1e-9)
    assert w >= 0.0


def test_tiago_urdf_reads():
    urdf = read_urdf(find_tiago_urdf())
    assert urdf.root_link() == "base_footprint"
    chain = [j.name for j in urdf.chain("arm_7_link") if j.type != "fixed"]
    assert chain == ["torso_lift_joint"] + [f"arm_{i}_joint" for i in range(1, 8)]
    arm1 = urdf.joints["arm_1_joint"]
    assert arm1.lower == 0.0 and arm1.upper == pytest.approx(2.74889357189)
    assert arm1.velocity == pytest.approx(2.7)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("not xml", "not valid XML"),
        (
            "<robot><link name='a'/><joint name='j' type='planar'><parent link='a'/>"
            "<child link='a'/></joint></robot>",
            "unsupported type",
        ),
        (
            "<robot><link name='a'/><joint name='j' type='fixed'><parent link='a'/>"
            "<child link='b'/></joint></robot>",
            "unknown link 'b'",
        ),
        (
            "<robot><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
            "<parent link='a'/><child link='b'/></joint></robot>",
            "needs <limit>",
        ),
        (
            "<robot><link name='a'/><link name='b'/><joint name='j' type='fixed'><parent link='a'/>"
            "<child link='b'/><origin xyz='1 2'/></joint></robot>",
            "expected 3 numbers",
        ),
        ("<model/>", "expected <robot>"),
    ],
)
def test_bad_urdf_errors_name_file_and_element(tmp_path, text, match):
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(RobotModelError, match=match) as info:
        read_urdf(path)
    assert "broken.urdf" in str(info.value)


def test_missing_urdf_file(tmp_path):
    with pytest.raises(RobotModelError, match="URDF not found"):
        read_urdf(tmp_path / "missing.urdf")


def test_a_number_that_is_not_one_names_the_element(tmp_path) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(
        '<robot name="r"><link name="a"><inertial><mass value="heavy"/></inertial></link></robot>'
    )
    with pytest.raises(RobotModelError, match="mass value='heavy'"):
        read_urdf(path)
