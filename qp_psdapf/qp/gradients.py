r"""Distance gradients in the joints, from the joints' axes and anchors, compiled.

For a robot witness point :math:`p` fixed to a body and the unit normal :math:`n` of
its pair, :math:`\partial d / \partial q = -n^\top J_p`, with column :math:`j` of the
point's translational Jacobian :math:`a_j \times (p - o_j)` for a hinge (axis
:math:`a_j`, anchor :math:`o_j`), :math:`a_j` for a slide, the world axes for a free
joint's translation and the body frame's axes for its rotation and a ball's; equal
to ``mj_jac`` (tested).
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
#: The joints as the gradient kernels take them (:meth:`JointChains.joints`):
#: ``(dof_kind, dof_joint, dof_axis, joint_body, xanchor, xaxis, xmat)``.
Joints = tuple[IntArray, IntArray, IntArray, IntArray, FloatArray, FloatArray, FloatArray]


@numba.njit(cache=True, inline="always")
def distance_gradients(
    points: FloatArray,
    normals: FloatArray,
    bodies: IntArray,
    chain: npt.NDArray[np.bool_],
    joints: Joints,
    out: FloatArray,
) -> None:
    r"""Gradients :math:`\partial d / \partial q = -n^\top J_{p_r}` of pair distances, (k, nv).

    Args:
        points: Robot witness points [m], (k, 3).
        normals: Unit normals from the robot towards the other body, (k, 3).
        bodies: Robot body of each point, (k,).
        chain: Whether each degree of freedom moves each body, (nbody, nv).
        joints: ``(dof_kind, dof_joint, dof_axis, joint_body, xanchor, xaxis, xmat)``:
            each degree of freedom's joint type (MuJoCo's ``mjtJoint``), joint and index
            within its joint, (nv,); each joint's body, (njnt,); ``data.xanchor``, the
            joints' anchors [m], and ``data.xaxis``, their axes, (njnt, 3);
            ``data.xmat``, (nbody, 9). See :meth:`JointChains.joints`.
        out: Written, (k, nv).
    """
    dof_kind, dof_joint, dof_axis, joint_body, xanchor, xaxis, xmat = joints
    # The column of each degree of freedom is written out here, not in a helper: a
    # call taking the joint arrays costs their reference counts, ten times the column.
    for i in range(points.shape[0]):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        body = bodies[i]
        for dof in range(dof_kind.shape[0]):
            if not chain[body, dof]:
                out[i, dof] = 0.0
                continue
            kind, joint, k = dof_kind[dof], dof_joint[dof], dof_axis[dof]
            if kind == 2:  # slide: the axis
                cx, cy, cz = xaxis[joint, 0], xaxis[joint, 1], xaxis[joint, 2]
            elif kind == 0 and k < 3:  # free joint, translation: world axes
                cx = 1.0 if k == 0 else 0.0
                cy = 1.0 if k == 1 else 0.0
                cz = 1.0 if k == 2 else 0.0
            else:
                if kind == 3:  # hinge
                    ax, ay, az = xaxis[joint, 0], xaxis[joint, 1], xaxis[joint, 2]
                else:  # ball, or a free joint's rotation: the body frame's axes
                    frame = joint_body[joint]
                    kk = k if kind == 1 else k - 3
                    ax, ay, az = xmat[frame, kk], xmat[frame, 3 + kk], xmat[frame, 6 + kk]
                rx, ry, rz = px - xanchor[joint, 0], py - xanchor[joint, 1], pz - xanchor[joint, 2]
                cx, cy, cz = ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx
            out[i, dof] = -(nx * cx + ny * cy + nz * cz)


class JointChains(NamedTuple):
    """What :func:`distance_gradients` needs from the model, computed once."""

    chain: npt.NDArray[np.bool_]
    dof_kind: IntArray
    dof_joint: IntArray
    dof_axis: IntArray
    joint_body: IntArray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> JointChains:
        """The degrees of freedom moving each body, and each one's joint and axis."""
        nv = model.nv
        dof_joint = np.asarray(model.dof_jntid, dtype=np.intp).copy()
        dof_kind = np.array([int(model.jnt_type[j]) for j in dof_joint], dtype=np.intp)
        dof_axis = np.array(
            [dof - int(model.jnt_dofadr[dof_joint[dof]]) for dof in range(nv)], dtype=np.intp
        )
        chain = np.zeros((model.nbody, nv), dtype=bool)
        for body in range(model.nbody):
            b = body
            while b > 0:
                start, count = int(model.body_dofadr[b]), int(model.body_dofnum[b])
                if count:
                    chain[body, start : start + count] = True
                b = int(model.body_parentid[b])
        joint_body = np.asarray(model.jnt_bodyid, dtype=np.intp).copy()
        return cls(chain, dof_kind, dof_joint, dof_axis, joint_body)

    def joints(self, data: mujoco.MjData) -> Joints:
        """The joints of ``data``'s kinematics as :func:`distance_gradients` takes them (views)."""
        return (
            self.dof_kind, self.dof_joint, self.dof_axis, self.joint_body,
            data.xanchor, data.xaxis, data.xmat,
        )  # fmt: skip


__all__ = ["JointChains", "Joints", "distance_gradients"]
