"""qp.geometry: the compiled distances and point Jacobians, against MuJoCo's own."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from _qp_helpers import one_part_pairs

from qp_psdapf.qp.box_distance import box_pair, box_signed_distance
from qp_psdapf.qp.geometry import pair_buffers, pair_distances
from qp_psdapf.qp.gradients import JointChains, distance_gradients
from qp_psdapf.qp.shapes import RobotShapes

SHAPES = """
<mujoco>
  <worldbody>
    <body name="robot" pos="0 0 0">
      <joint name="free" type="free"/>
      <geom name="sphere" type="sphere" size="0.05" pos="0.3 0 0"/>
      <geom name="capsule" type="capsule" size="0.04 0.12" pos="0 0.3 0" euler="0.4 0.2 0"/>
      <geom name="box" type="box" size="0.06 0.1 0.03" pos="0 0 0.3" euler="0.3 -0.5 0.9"/>
      <geom name="cylinder" type="cylinder" size="0.03 0.08" pos="-0.3 0 0" euler="1 0 0"/>
      <body name="link" pos="0 0 0.5">
        <joint name="ball" type="ball"/>
        <geom name="link_capsule" type="capsule" size="0.03 0.1" pos="0.1 0 0"/>
        <body name="tip" pos="0.2 0 0">
          <joint name="hinge" type="hinge" axis="0 1 1"/>
          <joint name="slide" type="slide" axis="1 0 0"/>
          <geom name="tip_box" type="box" size="0.02 0.03 0.04"/>
        </body>
      </body>
    </body>
    <body name="part" mocap="true">
      <geom name="part" type="capsule" size="0.045 0.1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""

EXACT = ("sphere", "capsule", "box", "link_capsule", "tip_box")


def _model():
    model = mujoco.MjModel.from_xml_string(SHAPES)
    return model, mujoco.MjData(model)


def _part_segment(model, data):
    g = model.geom("part").id
    axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g, 1]
    return data.geom_xpos[g] - axis, data.geom_xpos[g] + axis, float(model.geom_size[g, 0])


def _distances(model, data, names):
    start, end, radius = _part_segment(model, data)
    count, distance, point, normal = one_part_pairs(
        model, data, [model.geom(n).id for n in names], start, end, radius
    )
    assert count == len(names)
    return distance, point, normal


def _random_state(model, data, rng):
    data.qpos[:] = 0.0
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    data.qpos[7:11] = rng.normal(size=4)
    data.qpos[7:11] /= np.linalg.norm(data.qpos[7:11])
    data.qpos[11] = rng.uniform(-2, 2)
    data.qpos[12] = rng.uniform(-0.05, 0.05)
    data.mocap_pos[0] = rng.uniform(-0.45, 0.45, 3) + np.array((0.0, 0.0, 0.25))
    quat = rng.normal(size=4)
    data.mocap_quat[0] = quat / np.linalg.norm(quat)
    mujoco.mj_kinematics(model, data)


def test_distances_and_witnesses_match_mujoco_for_every_shape():
    model, data = _model()
    rng = np.random.default_rng(0)
    part = model.geom("part").id
    fromto = np.zeros(6)
    inside = 0
    for _ in range(300):
        _random_state(model, data, rng)
        distance, point, normal = _distances(model, data, EXACT)
        for i, name in enumerate(EXACT):
            g = model.geom(name).id
            expected = mujoco.mj_geomDistance(model, data, g, part, 10.0, fromto)
            inside += expected < 0
            if expected < -0.02:
                # Deep inside, penetration depths differ by definition (MuJoCo's is its
                # own collider's); both must say "inside".
                assert distance[i] < 0.0, name
                continue
            assert distance[i] == pytest.approx(expected, abs=2e-6), name
            if expected > 1e-4:  # the witness points are unique apart
                assert np.allclose(point[i], fromto[:3], atol=1e-4), name
                assert np.allclose(normal[i], (fromto[3:] - fromto[:3]) / expected, atol=1e-3)
    assert inside > 10  # penetrating pairs were tried too


def test_bounding_shapes_never_overestimate_the_distance():
    model, data = _model()
    rng = np.random.default_rng(1)
    part = model.geom("part").id
    fromto = np.zeros(6)
    for _ in range(200):
        _random_state(model, data, rng)
        distance = _distances(model, data, ["cylinder"])[0][0]
        assert (
            distance
            <= mujoco.mj_geomDistance(model, data, model.geom("cylinder").id, part, 10.0, fromto)
            + 1e-9
        )


def test_a_pair_beyond_its_reach_is_skipped():
    model, data = _model()
    _random_state(model, data, np.random.default_rng(2))
    data.mocap_pos[0] = (3.0, 0.0, 0.0)
    mujoco.mj_kinematics(model, data)
    geoms = [model.geom(n).id for n in EXACT]
    start, end, radius = _part_segment(model, data)
    assert one_part_pairs(model, data, geoms, start, end, radius, reach=0.5)[0] == 0
    assert one_part_pairs(model, data, geoms, start, end, radius, allowed=False)[0] == 0


def test_point_jacobians_match_mj_jac_for_free_ball_hinge_and_slide_joints():
    """With the world axes as normals, the gradients are minus the points' Jacobians."""
    model, data = _model()
    chains = JointChains.from_model(model)
    rng = np.random.default_rng(3)
    bodies = np.repeat(
        np.array([model.body(n).id for n in ("robot", "link", "tip")], dtype=np.intp), 3
    )
    axes = np.tile(np.eye(3), (3, 1))
    expected = np.zeros((3, model.nv))
    for _ in range(20):
        _random_state(model, data, rng)
        data.qpos[:3] = rng.normal(size=3)
        data.qpos[3:7] = rng.normal(size=4)
        data.qpos[3:7] /= np.linalg.norm(data.qpos[3:7])
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        points = np.repeat(rng.normal(size=(3, 3)), 3, axis=0)
        out = np.zeros((9, model.nv))
        distance_gradients(points, axes, bodies, chains.chain, chains.joints(data), out)
        for i in range(3):
            mujoco.mj_jac(model, data, expected, None, points[3 * i], int(bodies[3 * i]))
            assert np.allclose(-out[3 * i : 3 * i + 3], expected, atol=1e-12)


def test_the_distance_gradient_matches_finite_differences_on_tiago(table_model):
    """d(q) for the gripper's capsule and a hand near it: -n^T J against central differences."""
    from qp_psdapf.qp.limits import robot_collision_geoms

    model = table_model
    data = mujoco.MjData(model)
    geoms = robot_collision_geoms(model)
    shapes = RobotShapes.from_model(model, geoms)
    chains = JointChains.from_model(model)
    rng = np.random.default_rng(4)
    r = len(geoms)

    def distances(q):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        found = one_part_pairs(model, data, geoms, hand, hand + np.array([0.1, 0, 0]), 0.045)
        assert found[0] == r
        return found[1:]

    q0 = model.key_qpos[0].copy() if model.nkey else np.zeros(model.nq)
    limited = model.jnt_range[:, 1] > model.jnt_range[:, 0]
    checked = 0
    for _ in range(10):
        q = q0 + rng.normal(0, 0.2, model.nq) * limited
        q = np.where(limited, np.clip(q, model.jnt_range[:, 0], model.jnt_range[:, 1]), q)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        hand = data.site("gripper").xpos + rng.normal(0, 0.15, 3)
        _, point, normal = distances(q)
        gradient = np.zeros((r, model.nv))
        distance_gradients(
            point[:r], normal[:r], shapes.bodies, chains.chain, chains.joints(data), gradient
        )
        eps = 1e-6
        for dof in range(model.nv):
            plus, minus = q.copy(), q.copy()
            plus[dof] += eps
            minus[dof] -= eps
            numeric = (distances(plus)[0] - distances(minus)[0]) / (2 * eps)
            assert np.allclose(gradient[:, dof], numeric, atol=2e-5), dof
            checked += 1
    assert checked == 10 * model.nv


PLANE_SCENE = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 0.1" euler="0.2 -0.1 0"/>
    <geom name="table" type="box" size="0.4 0.3 0.02" pos="0.5 0 0.7"/>
    <body name="arm" pos="0.4 0 0.9">
      <joint name="free" type="free"/>
      <geom name="link" type="capsule" size="0.04 0.12"/>
      <geom name="block" type="box" size="0.05 0.08 0.03" pos="0 0.1 0"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_planes_and_bounding_capsules_for_the_environment():
    """The robot's geoms as the capsules that hold them, kept from a plane and a box:
    a capsule's distance is MuJoCo's, a box's never more."""
    from qp_psdapf.qp.bounding_capsules import BoundingCapsules, capsule_segments

    model = mujoco.MjModel.from_xml_string(PLANE_SCENE)
    data = mujoco.MjData(model)
    env = [model.geom("floor").id, model.geom("table").id]
    robot = [model.geom("link").id, model.geom("block").id]
    shapes = RobotShapes.from_model(model, env, planes=True)
    capsules = BoundingCapsules.from_model(model, robot)
    rng = np.random.default_rng(5)
    fromto = np.zeros(6)
    for _ in range(100):
        data.qpos[:3] = rng.uniform((0.0, -0.3, 0.2), (0.9, 0.3, 1.0))
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        mujoco.mj_kinematics(model, data)
        start, end = np.zeros((2, 3)), np.zeros((2, 3))
        capsule_segments(capsules.geoms, capsules.local_start, capsules.local_end,
                         data.geom_xpos, data.geom_xmat, start, end)  # fmt: skip
        out = pair_buffers(4)
        found = pair_distances(
            shapes.geometry, data.geom_xpos, data.geom_xmat, start, end, capsules.radius,
            np.ones((2, 2), bool), np.full(2, 10.0), out,
        )  # fmt: skip
        assert found == 4
        for distance, shape, part in zip(out[0], out[3], out[4], strict=True):
            expected = mujoco.mj_geomDistance(model, data, robot[part], env[shape], 10.0, fromto)
            if distance + capsules.radius[part] < 0.0:  # the core itself is inside:
                assert expected < 0.0  # penetration depths differ by definition
                continue
            if part == 0:  # the capsule is itself
                assert distance == pytest.approx(expected, abs=2e-6)
            else:  # the box's bounding capsule
                assert distance <= expected + 1e-9


def test_the_lower_bounds_skip_only_pairs_beyond_their_reach():
    """Each pair (plane and box, segments of any length and tilt) is found exactly when
    its distance, found with no reach, is within the reach: the midpoint bounds that
    spare the exact distance cull no pair that binds."""
    model = mujoco.MjModel.from_xml_string(PLANE_SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    env = [model.geom("floor").id, model.geom("table").id]
    shapes = RobotShapes.from_model(model, env, planes=True)
    rng = np.random.default_rng(8)
    parts, kept, culled = 6, 0, 0
    for _ in range(300):
        start = rng.uniform((-0.2, -0.5, 0.0), (1.2, 0.5, 1.2), (parts, 3))
        end = start + rng.normal(scale=0.15, size=(parts, 3)) * rng.integers(0, 2, (parts, 1))
        radius = rng.uniform(0.0, 0.06, parts)
        allowed = np.ones((2, parts), bool)
        everything = pair_buffers(2 * parts)
        count = pair_distances(
            shapes.geometry, data.geom_xpos, data.geom_xmat, start, end, radius, allowed,
            np.full(parts, 1e300), everything,
        )  # fmt: skip
        assert count == 2 * parts
        distance, _, _, shape, part = everything
        exact = {(int(shape[n]), int(part[n])): float(distance[n]) for n in range(count)}
        reach = rng.uniform(0.0, 0.4, parts)
        out = pair_buffers(2 * parts)
        found = pair_distances(
            shapes.geometry, data.geom_xpos, data.geom_xmat, start, end, radius, allowed,
            reach, out,
        )  # fmt: skip
        pairs = {(int(i), int(j)) for i, j in zip(out[3][:found], out[4][:found], strict=True)}
        expected = {pair for pair, d in exact.items() if d <= reach[pair[1]]}
        assert pairs == expected
        kept += len(expected)
        culled += 2 * parts - len(expected)
    assert kept > 100 and culled > 100  # both sides of the reach were tried


def test_a_segment_clear_of_a_box_gets_its_exact_distance_and_one_in_it_the_deepest():
    """The box's distance along a segment: the closed-form minimum when clear of it (no
    sample of the segment is closer, and the best sample is within the sampling's
    error), the search's deepest point when the segment enters it."""
    rng = np.random.default_rng(11)
    ts = np.linspace(0.0, 1.0, 4001)
    inside = 0
    for _ in range(500):
        half = rng.uniform(0.01, 0.3, 3)
        quat = rng.normal(size=4)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, quat / np.linalg.norm(quat))
        rot = rot.reshape(3, 3)
        centre = rng.normal(size=3) * 0.1
        h0 = centre + rng.normal(size=3) * 0.3
        h1 = h0 + rng.normal(size=3) * rng.choice((0.0, 0.05, 0.5))
        point, normal = np.zeros(3), np.zeros(3)
        d = box_pair(centre, rot, half, h0, h1, 0.0, point, normal)
        local = (h0[None] + ts[:, None] * (h1 - h0)[None] - centre) @ rot
        sampled = min(box_signed_distance(*p, *half) for p in local)
        step = np.linalg.norm(h1 - h0) / (len(ts) - 1)
        assert d <= sampled + 1e-12
        assert d >= sampled - step - 1e-12
        inside += d < 0.0
        if d > 1e-6:  # the witness is on the box, d away from the segment along the normal
            assert box_signed_distance(*((point - centre) @ rot), *half) == pytest.approx(
                0.0, abs=1e-12
            )
            assert np.linalg.norm(normal) == pytest.approx(1.0)
    assert inside > 20
