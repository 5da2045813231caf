"""TIAGo from the installed URDF: MuJoCo and Pinocchio agree, limits match, errors are clear."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from qp_psdapf import RobotDataNotFound, RobotModelError
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.robot import (
    ARM_JOINTS,
    COLLISION_GROUP,
    CONTROLLED_JOINTS,
    URDF_ENV,
    TiagoOptions,
    find_tiago_urdf,
    load_tiago,
    tiago_limits,
    tiago_pinocchio,
)
from qp_psdapf.robot.collision_fit import read_stl_vertices
from qp_psdapf.robot.urdf import read_urdf


def test_urdf_is_found_in_installed_package():
    path = find_tiago_urdf()
    assert path.name == "tiago_no_hand.urdf"
    assert path.is_file()
    assert "example-robot-data" in path.as_posix()


def test_missing_distribution_gives_clear_error():
    with pytest.raises(RobotDataNotFound, match="pip install no-such-robot-data"):
        find_tiago_urdf(distribution="no-such-robot-data")


def test_missing_variant_lists_available_ones():
    with pytest.raises(RobotDataNotFound, match=r"tiago_no_hand"):
        find_tiago_urdf(variant="tiago_with_jetpack")


def test_env_override_to_missing_file_is_clear(monkeypatch, tmp_path):
    monkeypatch.setenv(URDF_ENV, str(tmp_path / "nope.urdf"))
    with pytest.raises(RobotDataNotFound, match="no such file"):
        find_tiago_urdf()


def test_malformed_urdf_is_named(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(RobotModelError, match=r"bad\.urdf"):
        read_urdf(bad)
    with pytest.raises(RobotModelError, match=r"bad\.urdf"):
        load_tiago(TiagoOptions(urdf_path=bad))


def test_joint_names_and_order(tiago_model):
    names = tuple(tiago_model.joint(i).name for i in range(tiago_model.njnt))
    assert names == CONTROLLED_JOINTS
    assert tiago_model.nq == tiago_model.nv == tiago_model.nu == 8
    for i, name in enumerate(CONTROLLED_JOINTS):
        assert tiago_model.actuator_trnid[i, 0] == tiago_model.joint(name).id


def test_limits_equal_urdf(tiago_model):
    urdf = read_urdf(find_tiago_urdf())
    for name in CONTROLLED_JOINTS:
        joint = urdf.joints[name]
        mj = tiago_model.joint(name)
        assert mj.range[0] == pytest.approx(joint.lower, abs=1e-12)
        assert mj.range[1] == pytest.approx(joint.upper, abs=1e-12)
        assert tiago_model.jnt_user[mj.id, 0] == pytest.approx(joint.velocity, abs=1e-12)
        assert tiago_model.jnt_actfrcrange[mj.id, 1] == pytest.approx(joint.effort)
        assert bool(tiago_model.jnt_limited[mj.id])
    limits = tiago_limits()
    assert limits.velocity[0] == pytest.approx(0.07)  # torso lift [m/s]
    assert limits.upper[0] == pytest.approx(0.35)


def test_mujoco_and_pinocchio_agree_on_gripper(tiago_model):
    model = tiago_model
    data = mujoco.MjData(model)
    pmodel, frame_id = tiago_pinocchio()
    pdata = pmodel.createData()
    limits = tiago_limits()
    site = model.site(GRIPPER_SITE).id
    rng = np.random.default_rng(2026)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    worst_pos = worst_jac = worst_rot = 0.0
    for _ in range(50):
        q = rng.uniform(limits.lower, limits.upper)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        pin.forwardKinematics(pmodel, pdata, q)
        pin.updateFramePlacements(pmodel, pdata)
        pin.computeJointJacobians(pmodel, pdata, q)
        jac = pin.getFrameJacobian(pmodel, pdata, frame_id, pin.LOCAL_WORLD_ALIGNED)
        worst_pos = max(
            worst_pos, np.linalg.norm(data.site_xpos[site] - pdata.oMf[frame_id].translation)
        )
        worst_jac = max(worst_jac, np.abs(np.vstack([jacp, jacr]) - jac).max())
        worst_rot = max(
            worst_rot,
            np.abs(data.site_xmat[site].reshape(3, 3) - pdata.oMf[frame_id].rotation).max(),
        )
    assert worst_pos < 1e-6
    assert worst_jac < 1e-6
    assert worst_rot < 1e-6


def test_every_arm_link_has_a_primitive_collision_geom(tiago_model):
    primitive = {
        int(t)
        for t in (
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            mujoco.mjtGeom.mjGEOM_BOX,
            mujoco.mjtGeom.mjGEOM_CYLINDER,
            mujoco.mjtGeom.mjGEOM_SPHERE,
        )
    }
    links_with_volume = [f"arm_{i}_link" for i in range(1, 7)] + [
        "torso_lift_link",
        "wrist_ft_tool_link",
    ]
    for link in links_with_volume:
        body = tiago_model.body(link).id
        geoms = [
            g
            for g in range(tiago_model.ngeom)
            if tiago_model.geom_bodyid[g] == body and tiago_model.geom_group[g] == COLLISION_GROUP
        ]
        assert geoms, f"{link} has no collision geom"
        for g in geoms:
            assert int(tiago_model.geom_type[g]) in primitive
            assert tiago_model.geom_contype[g] and tiago_model.geom_conaffinity[g]
    for g in range(tiago_model.ngeom):
        if tiago_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            assert tiago_model.geom_contype[g] == 0 and tiago_model.geom_conaffinity[g] == 0


def test_fitted_capsules_contain_their_mesh(tiago_model):
    """Each arm link's capsule bounds every vertex of the link's STL mesh."""
    urdf = read_urdf(find_tiago_urdf())
    share = find_tiago_urdf().parents[3]
    data = mujoco.MjData(tiago_model)
    mujoco.mj_kinematics(tiago_model, data)
    for i in range(1, 7):
        link = urdf.links[f"arm_{i}_link"]
        mesh = next(v for v in link.visuals if v.kind == "mesh")
        vertices = read_stl_vertices(
            share / mesh.filename.removeprefix("package://example-robot-data/")
        )
        geom = tiago_model.geom(f"arm_{i}_link_collision")
        assert geom.type == mujoco.mjtGeom.mjGEOM_CAPSULE
        # capsule axis in the body frame: MuJoCo stores pos/quat and half length
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, geom.quat)
        axis = rot.reshape(3, 3)[:, 2]
        a, b = geom.pos - axis * geom.size[1], geom.pos + axis * geom.size[1]
        seg = b - a
        t = np.clip((vertices - a) @ seg / (seg @ seg), 0.0, 1.0)
        dist = np.linalg.norm(vertices - (a + t[:, None] * seg), axis=1)
        assert dist.max() <= geom.size[0] + 1e-6, f"arm_{i}_link vertex outside its capsule"
        # and not absurdly loose: some vertex touches the surface
        assert dist.max() >= geom.size[0] - 1e-3


def test_margin_inflates_fitted_geoms():
    plain = load_tiago(TiagoOptions(visual_meshes=False))
    padded = load_tiago(TiagoOptions(visual_meshes=False, collision_margin=0.02))
    for i in range(1, 7):
        name = f"arm_{i}_link_collision"
        assert padded.geom(name).size[0] == pytest.approx(plain.geom(name).size[0] + 0.02, abs=1e-9)


def test_gripper_is_hand_length_beyond_the_wrist(tiago_model):
    data = mujoco.MjData(tiago_model)
    mujoco.mj_kinematics(tiago_model, data)
    wrist = data.body("wrist_ft_tool_link").xpos
    assert np.linalg.norm(data.site(GRIPPER_SITE).xpos - wrist) == pytest.approx(0.13)
    assert set(ARM_JOINTS) < set(CONTROLLED_JOINTS)
    assert math.isclose(tiago_model.opt.timestep, 0.002)
