"""MuJoCo's kinematics from compiled code: the bindings' numbers, and the assembly's call."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
from _qp_helpers import gripper, run

from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.mujoco_c import addresses, c_kinematics, kinematics

_FRAMES = ("xpos", "xmat", "xquat", "xanchor", "xaxis", "geom_xpos", "geom_xmat", "site_xpos")


def test_the_compiled_call_gives_minks_update_and_the_jacobian_to_the_bit(scene):
    site = scene.site(GRIPPER_SITE).id
    assert c_kinematics(scene, site) == ""
    configuration = mink.Configuration(scene)
    mine = mujoco.MjData(scene)
    rng = np.random.default_rng(3)
    low = np.where(scene.jnt_limited, scene.jnt_range[:, 0], -np.pi)
    high = np.where(scene.jnt_limited, scene.jnt_range[:, 1], np.pi)
    for _ in range(20):
        q = rng.uniform(low, high)
        configuration.update(q)
        theirs = np.zeros((3, scene.nv))
        mujoco.mj_jacSite(scene, configuration.data, theirs, None, site)
        jac = np.full((3, scene.nv), np.nan)
        kinematics(*addresses(scene, mine), mine.qpos, q, jac, site)
        assert np.array_equal(mine.qpos, q)
        for name in _FRAMES:
            assert np.array_equal(getattr(mine, name), getattr(configuration.data, name)), name
        assert np.array_equal(mine.subtree_com, configuration.data.subtree_com)
        assert np.array_equal(mine.cdof, configuration.data.cdof)
        assert np.array_equal(jac, theirs)


def test_a_model_with_equality_constraints_keeps_minks_update():
    model = mujoco.MjModel.from_xml_string(
        """<mujoco><worldbody>
          <body name="a"><joint name="j1"/><geom size="0.1"/><site name="s"/></body>
          <body name="b"><joint name="j2"/><geom size="0.1"/></body>
        </worldbody><equality><joint joint1="j1" joint2="j2"/></equality></mujoco>"""
    )
    assert "equality constraints" in c_kinematics(model, 0)


def test_the_assemblys_call_runs_the_kinematics_with_the_same_motion(scene, ready):
    """The kinematics in the assembly's call, through mink in it, or before the blocks.

    The same bits a tick: the motion, the rows, the forces (the fields take the gripper
    where this tick's kinematics put it, as the blocks' path, which updates the
    configuration before the fields run, does).
    """
    inside, outside, blocks = (PsdapfController(scene) for _ in range(3))
    assert inside.qp.assembly.kinematics_unavailable == ""
    outside.qp.assembly.kinematics_unavailable = "mink's update (this test)"
    blocks.qp.assembly = None
    for controller in (inside, outside, blocks):
        controller.reset(ready)
    x0 = gripper(scene, ready)

    def hand_at(t: float) -> np.ndarray:
        return x0 + np.array([max(0.3 - 0.8 * t, -0.05), 0.25 - 0.4 * t, 0.05])

    streams = [run(c, ready, hand_at, 120) for c in (inside, outside, blocks)]
    for (_, q_in, mine), *others in zip(*streams, strict=True):
        for (_, q_other, theirs), other in zip(others, (outside, blocks), strict=True):
            assert np.array_equal(mine.dq, theirs.dq) and np.array_equal(q_in, q_other)
            assert np.array_equal(mine.net_force, theirs.net_force)
            assert mine.min_separation == theirs.min_separation
            data, data_other = inside.configuration.data, other.configuration.data
            assert np.array_equal(data.site_xpos, data_other.site_xpos)
            assert np.array_equal(inside.qp.A, other.qp.A)
            assert np.array_equal(inside.qp.P, other.qp.P)
    # The configuration holds the last tick's joints, as mink's update leaves it.
    assert np.array_equal(inside.configuration.q, blocks.configuration.q)
