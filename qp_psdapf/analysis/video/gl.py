"""Offscreen OpenGL for the videos: which context, and a renderer that owns one.

``MUJOCO_GL`` is read by MuJoCo once, when ``mujoco`` is first imported, and the
package imports ``mujoco`` nearly everywhere, so setting the variable when a video
is asked for would come too late for :class:`mujoco.Renderer`. The renderer here
therefore chooses its OpenGL context itself, each time one is made
(:func:`gl_backend`): ``MUJOCO_GL`` when it names one (``egl``, ``osmesa``,
``glfw``), otherwise a hidden GLFW window where there is a display and EGL (Mesa's
software rasteriser on a machine without a GPU) where there is none. It works
whether or not ``mujoco`` was imported before, and whatever ``MUJOCO_GL`` was then.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, MissingDependencyError

UInt8Array = npt.NDArray[np.uint8]

#: The ``MUJOCO_GL`` values that name an OpenGL context (MuJoCo's own spellings).
GL_BACKENDS = ("egl", "osmesa", "glfw")
#: The ``MUJOCO_GL`` values that leave the choice to the platform.
_DEFAULT_SPELLINGS = ("", "enable", "enabled", "on", "true", "1")
#: A text overlay: (``mjtGridPos``, left column, right column).
Overlay = tuple[int, str, str]


def has_display() -> bool:
    """Whether a window can be opened: not Linux, or ``DISPLAY``/``WAYLAND_DISPLAY`` set."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def gl_backend() -> str:
    """The OpenGL context the videos render with: ``egl``, ``osmesa`` or ``glfw``.

    ``MUJOCO_GL`` when it names one; otherwise ``glfw`` with a display and ``egl``
    without (Linux).

    Raises:
        ConfigError: ``MUJOCO_GL`` disables rendering or names no context, or asks
            for GLFW where there is no display (a hidden window needs one).
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen in _DEFAULT_SPELLINGS:
        return "glfw" if has_display() else "egl"
    if chosen not in GL_BACKENDS:
        raise ConfigError(
            f"MUJOCO_GL={chosen!r} renders nothing; unset it or set it to one of "
            f"{', '.join(GL_BACKENDS)}"
        )
    if chosen == "glfw" and not has_display():
        raise ConfigError("MUJOCO_GL=glfw needs a display (DISPLAY); unset it or use egl")
    return chosen


def gl_context(width: int, height: int) -> Any:
    """A current OpenGL context for an offscreen buffer of ``width`` x ``height`` [px].

    Raises:
        MissingDependencyError: The context's libraries are missing or unusable
            (no ``libEGL``, no EGL device).
    """
    backend = gl_backend()
    try:
        module = importlib.import_module(f"mujoco.{backend}")
        context = module.GLContext(width, height)
        context.make_current()
    except Exception as error:  # each back end fails its own way (OpenGL.error, OSError, ...)
        raise MissingDependencyError(
            f"cannot open an offscreen OpenGL context ({backend}): {error}; headless Linux "
            "needs Mesa's EGL (apt install libegl1) or OSMesa (MUJOCO_GL=osmesa)"
        ) from error
    return context


class OffscreenRenderer:
    """Draws a MuJoCo scene into RGB images, on its own OpenGL context.

    Args:
        model: The scene; its offscreen buffer is enlarged if smaller than the image
            (the model is changed: pass a copy of one you share).
        width: Image width [px].
        height: Image height [px].
        max_geom: Room in the scene for the model's geoms and the caller's markers.
        shadows: Draw the lights' shadows (about three quarters of a frame's time in
            software OpenGL).

    Raises:
        ConfigError: A size that is not positive.
        MissingDependencyError: No OpenGL context can be opened (:func:`gl_context`).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int,
        height: int,
        max_geom: int = 4000,
        shadows: bool = True,
    ) -> None:
        if width <= 0 or height <= 0:
            raise ConfigError(f"image size must be positive, got {width}x{height}")
        self.model = model
        self.width = width
        self.height = height
        self.shadows = shadows
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
        self._context = gl_context(width, height)
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        self.scene = mujoco.MjvScene(model, maxgeom=max_geom)
        self.option = mujoco.MjvOption()
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._pixels = np.empty((height, width, 3), dtype=np.uint8)

    def render(
        self,
        data: mujoco.MjData,
        camera: mujoco.MjvCamera,
        decorate: Callable[[mujoco.MjvScene], None] | None = None,
        overlays: Sequence[Overlay] = (),
    ) -> UInt8Array:
        """One image of ``data`` (kinematics already computed) seen from ``camera``.

        Args:
            data: The state drawn (``mj_forward`` or ``mj_kinematics`` done).
            camera: The view.
            decorate: Adds markers to the scene after MuJoCo has filled it
                (``mjv_initGeom`` on ``scene.geoms[scene.ngeom]``, then ``ngeom += 1``).
            overlays: Text drawn over the image.

        Returns:
            RGB image, top row first, (height, width, 3) uint8 (a new array).
        """
        self._context.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self.option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene
        )
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        if decorate is not None:
            decorate(self.scene)
        mujoco.mjr_render(self._rect, self.scene, self._mjr)
        for gridpos, left, right in overlays:
            mujoco.mjr_overlay(
                mujoco.mjtFont.mjFONT_NORMAL, gridpos, self._rect, left, right, self._mjr
            )
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._mjr)
        return np.flipud(self._pixels).copy()

    def close(self) -> None:
        """Free the OpenGL resources (the renderer cannot draw afterwards)."""
        if self._context is None:
            return
        self._context.make_current()
        self._mjr.free()
        self._context.free()
        self._context = None

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


__all__ = ["GL_BACKENDS", "OffscreenRenderer", "Overlay", "gl_backend", "gl_context", "has_display"]
