"""The assembly in one compiled call writes what the blocks write, bit for bit.

With the controller's P-SDAPF fields in the same call: the rules, the bounds and the
forces it runs first are those the fields' own call gives before the blocks.
"""

from __future__ import annotations

import mujoco
import numpy as np

from qp_psdapf.benchmark import DT, goal_at, hand_path, tracked_observation
from qp_psdapf.benchmark.stream import other_parts
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.human import Expression, FaceState
from qp_psdapf.human.bodies import HumanBodies
from qp_psdapf.qp import ControllerConfig, PsdapfController


def _images(controller: PsdapfController) -> list[np.ndarray]:
    qp = controller.qp
    return [qp.P, qp.q, qp.A, qp.lower, qp.upper]


def _state(controller: PsdapfController) -> tuple[object, ...]:
    qp = controller.qp
    return (
        qp.elastic, qp.limits_lifted, qp.joint_box.out_of_range,
        controller.separation_limit.n_active, controller.environment_limit.n_active,  # type: ignore[union-attr]
        tuple(controller.separation_limit.row_names),
    )  # fmt: skip


def test_the_compiled_assembly_writes_what_the_blocks_write(scene, ready):
    """On the benchmark's stream (a hand beside the gripper, elastic ticks among them,
    the limits lifted), with a joint read out of its range on some ticks and other
    people coming and going (the rows' budget and buffers change: the structure is
    built again), and faces that move the rules (surprise, a turn, a lost face): the
    same P, q, A, bounds, flags and rows each tick, the same rules and motion."""
    fused, blocks = PsdapfController(scene), PsdapfController(scene)
    assert fused.qp.assembly is not None
    blocks.qp.assembly = None
    data = mujoco.MjData(scene)
    data.qpos[:] = ready
    mujoco.mj_kinematics(scene, data)
    x0 = data.site(GRIPPER_SITE).xpos.copy()
    hand_at = hand_path(x0)
    lower = scene.jnt_range[:, 0]
    q = {id(c): ready.copy() for c in (fused, blocks)}
    for c in (fused, blocks):
        c.reset(ready)
    previous, elastic, lifted, outside = hand_at(-DT), 0, 0, 0
    speeds: set[float] = set()
    for k in range(900):
        t = k * DT
        hand = hand_at(t)
        velocity = (hand - previous) / DT
        previous = hand
        commands = []
        for c in (fused, blocks):
            joints = q[id(c)].copy()
            if k % 97 == 50:  # the first arm joint read past its lower limit
                joint = int(np.flatnonzero(scene.jnt_limited)[1])
                joints[joint] = lower[joint] - 0.02
            people = (k // 150) % 3  # none, a second hand, then a second person too
            others = other_parts(hand, velocity, people) if people else None
            observation = tracked_observation(t, joints, goal_at(x0, t), hand, velocity,
                                              _face(k, t), others)  # fmt: skip
            commands.append(c.step(observation))
            q[id(c)] = commands[-1].q_target
        for a, b in zip(_images(fused), _images(blocks), strict=True):
            assert np.array_equal(a, b)
        assert _state(fused) == _state(blocks)
        assert np.array_equal(commands[0].dq, commands[1].dq)
        assert commands[0].speed == commands[1].speed
        assert commands[0].step_size == commands[1].step_size
        assert commands[0].ee_bound == commands[1].ee_bound
        assert np.array_equal(commands[0].net_force, commands[1].net_force)
        speeds.add(commands[0].speed)
        elastic += fused.qp.elastic
        lifted += fused.qp.limits_lifted
        outside += fused.qp.joint_box.out_of_range
    assert elastic > 5 and lifted > 0 and outside > 3  # every branch was taken
    assert len(speeds) > 20  # the faces moved the rules


def _face(k: int, t: float) -> FaceState:
    """Neutral, then surprised, turned (a prediction), lost, in turn."""
    phase = (k // 40) % 5
    if phase == 1:
        return FaceState(t=t, expression=Expression.SURPRISE, e_x=1)
    if phase == 2:
        turn = np.array([0.6, 0.0])
        return FaceState(t=t, attention=1, a_h=0.6, turn_angles=turn, turn_direction=turn / 0.6)
    if phase == 3:
        return FaceState(t=t, valid=False, e_x=1, attention=1, expression_confidence=0.0)
    return FaceState(t=t)


def test_fields_the_compiled_call_refuses_take_the_fields_functions(scene, ready):
    """A point's velocity that is not finite: the fields' functions give the forces (NaN), the
    tasks take them through their setters, and the images are those of the blocks."""
    fused, blocks = PsdapfController(scene), PsdapfController(scene)
    blocks.qp.assembly = None
    images = []
    for c in (fused, blocks):
        c.reset(ready)
        goal = c._gripper + np.array([0.1, 0.0, 0.0])
        hand = c._gripper + np.array([0.3, 0.0, 0.0])
        c.separation_limit.update(HumanBodies.hand(hand, (0.0, 0.0, 0.0)))
        near = c._gripper + np.array([0.05, 0.0, 0.0])
        points = [(hand, np.zeros(3)), (near, np.array([np.nan, 0.0, 0.0]))]
        bodies = c.separation_limit.bodies
        c.fields.prepare(c.psychology, FaceState(t=0.0), c._gripper, goal, points, bodies)
        with np.errstate(invalid="ignore"):  # the fields' k_v of a NaN speed
            if c.qp.assembly is None:
                c.fields.run()
            c.qp.assemble(c.configuration, c.config.dt)
        assert not c.fields.pending
        images.append([*_images(c), c.fields.forces.copy(), c.attraction.row.copy()])
        images[-1] += [c.repulsion.row.copy(), c.velocity_repulsion.row.copy()]
        images[-1].append(
            np.array([c.velocity_limit.scale, c.ee_limit.speed, c.ee_limit.step_rate])
        )
    assert np.isnan(images[0][5]).any()  # the NaN reached the forces
    for a, b in zip(*images, strict=True):
        assert np.array_equal(a, b, equal_nan=True)


def test_the_blocks_assemble_a_person_with_no_parts_and_other_blocks(scene, ready):
    """A person with no parts goes block by block (their detection distance stays as
    it was); a controller without the table's block has no compiled assembly."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    controller.separation_limit.update(HumanBodies())
    assembly = controller.qp.assembly
    assert assembly is not None
    assert not assembly.write(controller.configuration, 1e4, 0.01)
    controller.qp.assemble(controller.configuration, 0.01)
    assert controller.separation_limit.n_active == 0
    without_table = PsdapfController(scene, ControllerConfig(environment_rows=0))
    assert without_table.qp.assembly is None
    person, table = controller.separation_limit, controller.environment_limit
    assert table is not None
    assert not controller.qp.compile_assembly(table, person)  # type: ignore[arg-type]
    assert controller.qp.compile_assembly(person, table)
