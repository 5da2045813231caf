"""Site lookup shared by the tasks."""

from __future__ import annotations

import mujoco

from ...core.exceptions import ConfigError


def site_id(model: mujoco.MjModel, site: str) -> int:
    """The id of ``site``; :class:`~qp_psdapf.core.exceptions.ConfigError` if the model lacks it."""
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    if sid < 0:
        raise ConfigError(f"model has no site {site!r}")
    return int(sid)


__all__ = ["site_id"]
