"""TIAGo's position servos in simulation, driven by an integrated reference.

Each control tick moves the servos' reference by the commanded joint
displacement, so the arm moves at the commanded speed despite the servo lag (a
target of "measured q + dq" would only ever be dq ahead). The reference stays in
the actuators' control range and at most ``max_lag`` ahead of the measured
joints (pulled back when the arm is held back, by contact). The closed-loop
runner and the evasion oracle's escape motions drive the arm through the same
servos, so both move the same physical arm.
"""

from __future__ import annotations

import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError, DataError

FloatArray = npt.NDArray[np.float64]


class ServoReference:
    """The integrated reference of the first ``n`` position actuators.

    Args:
        model: The scene, whose first ``n`` actuators are TIAGo's position servos.
        max_lag: Largest distance the reference may run ahead of the joints [rad, m].
        n: Number of controlled joints (8: torso lift and arm).
    """

    def __init__(self, model: mujoco.MjModel, max_lag: float = 0.1, n: int = 8) -> None:
        if not max_lag > 0.0:
            raise ConfigError(f"max_lag must be > 0, got {max_lag!r}")
        self.model = model
        self.n = n
        self.max_lag = float(max_lag)
        self.substeps = 1
        self.lower = model.actuator_ctrlrange[:n, 0].copy()
        self.upper = model.actuator_ctrlrange[:n, 1].copy()
        self.value = np.zeros(n)
        # Compile (or load from numba's cache) the kernel now, not in the first tick.
        clipped_reference(self.lower, self.lower, self.upper, self.lower, 1.0, np.empty(n))

    def reset(self, reference: npt.ArrayLike) -> None:
        """Start from this reference [rad, m]."""
        self.value = np.clip(np.asarray(reference, dtype=float), self.lower, self.upper)

    def advance(self, dq: npt.ArrayLike, q: FloatArray) -> FloatArray:
        """Move the reference by ``dq`` (clipped, at most ``max_lag`` ahead of ``q``)."""
        return self.track(self.value + np.asarray(dq, dtype=float), q)

    def track(self, target: npt.ArrayLike, q: FloatArray) -> FloatArray:
        """Set the reference to ``target`` (clipped, at most ``max_lag`` ahead of ``q``)."""
        reference = np.empty(self.n)
        clipped_reference(
            self._per_joint(target), self.lower, self.upper, self._per_joint(q), self.max_lag,
            reference,
        )  # fmt: skip
        self.value = reference
        return reference

    def _per_joint(self, values: npt.ArrayLike) -> FloatArray:
        """``values`` as ``n`` contiguous floats, broadcast as numpy would (else DataError)."""
        array = np.asarray(values, dtype=float)
        if array.shape != (self.n,):
            try:
                array = np.broadcast_to(array, (self.n,)).copy()
            except ValueError as error:
                raise DataError(f"servo: need {self.n} values, got shape {array.shape}") from error
        return np.ascontiguousarray(array)

    def step(self, data: mujoco.MjData, control_dt: float, physics: bool = True) -> None:
        """Apply the reference for one control period: physics steps, or set the joints."""
        n = self.n
        if physics:
            data.ctrl[:n] = self.value
            steps = max(1, round(control_dt / self.model.opt.timestep))
            mujoco.mj_step(self.model, data, nstep=steps)
        else:
            data.qpos[:n] = self.value
            data.qvel[:] = 0.0
            mujoco.mj_forward(self.model, data)


@numba.njit(cache=True)
def clipped_reference(
    target: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    q: FloatArray,
    max_lag: float,
    reference: FloatArray,
) -> None:
    r"""The reference in the control range, within ``max_lag`` of ``q``.

    .. math::

        r_i = \min(\max(\min(\max(t_i, l_i), u_i), q_i - \lambda), q_i + \lambda)

    with numpy's ``maximum``/``minimum`` (NaN propagates).
    """
    for i in range(reference.shape[0]):
        r = np.minimum(np.maximum(target[i], lower[i]), upper[i])
        reference[i] = np.minimum(np.maximum(r, q[i] - max_lag), q[i] + max_lag)


__all__ = ["ServoReference", "clipped_reference"]
