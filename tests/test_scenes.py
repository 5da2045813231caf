"""Every scene compiles with TIAGo in it and steps cleanly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import qp_psdapf
from qp_psdapf import SceneError
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.robot import CONTROLLED_JOINTS, READY_QPOS
from qp_psdapf.robot.scenes import available_scenes, load_scene


def test_table_scene_has_the_contract_names(table_model):
    model = table_model
    for name in CONTROLLED_JOINTS:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0
    assert model.site(GRIPPER_SITE).id >= 0
    for body in ("human_hand", "human_head"):
        assert model.body_mocapid[model.body(body).id] >= 0
    # the robot's joints are the first eight qpos entries, in contract order
    assert [model.joint(i).name for i in range(8)] == list(CONTROLLED_JOINTS)
    assert model.nq == model.nv == 8


def test_top_level_load_scene_is_the_same():
    model = qp_psdapf.load_scene("table")
    assert model.nu == 8


def test_unknown_scene_lists_available():
    with pytest.raises(SceneError, match="table"):
        load_scene("no_such_scene")


@pytest.mark.parametrize("name", available_scenes())
def test_scene_steps_one_second_under_random_targets_without_warnings(name):
    model = load_scene(name)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rng = np.random.default_rng(7)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    steps = round(1.0 / model.opt.timestep)
    for step in range(steps):
        if step % 50 == 0:  # a new random target every 0.1 s
            data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    warnings = {
        mujoco.mjtWarning(i).name: int(data.warning[i].number) for i in range(len(data.warning))
    }
    assert not any(warnings.values()), warnings
    # joints stay inside their limits (up to the soft-constraint give)
    rng_lo, rng_hi = model.jnt_range[:, 0], model.jnt_range[:, 1]
    assert np.all(data.qpos >= rng_lo - 0.05) and np.all(data.qpos <= rng_hi + 0.05)


def test_position_servos_track_a_held_target(table_model):
    """With gravity compensation, a held target is reached to within a few mrad."""
    model = table_model
    data = mujoco.MjData(model)
    target = np.array(READY_QPOS)
    data.qpos[:] = target + 0.05
    data.ctrl[:] = target
    for _ in range(int(1.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert np.abs(data.qpos - target).max() < 5e-3


def test_ready_pose_is_clear_of_everything(table_model):
    data = mujoco.MjData(table_model)
    data.qpos[:] = READY_QPOS
    mujoco.mj_forward(table_model, data)
    assert data.ncon == 0
    lo, hi = table_model.jnt_range.T
    assert np.all((data.qpos > lo) & (data.qpos < hi))


def test_public_names_of_the_contract_load_lazily():
    import subprocess
    import sys

    code = (
        "import sys, qp_psdapf\n"
        "assert 'mujoco' not in sys.modules, 'import qp_psdapf must stay light'\n"
        "from qp_psdapf import PsdapfController, ControllerConfig, load_scene, fields, human\n"
        "assert PsdapfController.__module__ == 'qp_psdapf.qp.controller'\n"
        "assert callable(qp_psdapf.fields.distance_factor)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
