"""qp-psdapf: P-SDAPF recast as a differential-IK QP controller.

The robot arm slows down when the person beside it looks surprised, sad or
distracted, predicts where their hand is about to go from a head or gaze turn,
and keeps a hard separation from the hand now and at its predicted position.
"""

from __future__ import annotations

from importlib import import_module
from pathlib import Path
from typing import Any

from .core.exceptions import (
    ConfigError,
    DataError,
    InputFileError,
    MissingDependencyError,
    NotSerialisableError,
    ObservationError,
    QpPsdapfError,
    RobotDataNotFound,
    RobotModelError,
    SceneError,
    SolverError,
    UnknownNameError,
)
from .core.kernel_cache import clear_stale_kernels

__version__ = "0.1.0"

clear_stale_kernels(Path(__file__).parent)

# Heavy submodules (MuJoCo, Pinocchio, the QP stack) load on first use, so that
# ``import qp_psdapf`` and ``qp-psdapf --help`` stay fast.
_LAZY = {
    "load_scene": ("qp_psdapf.robot.scenes", "load_scene"),
    "load_tiago": ("qp_psdapf.robot", "load_tiago"),
    "fields": ("qp_psdapf.fields", None),
    "human": ("qp_psdapf.human", None),
    "PsdapfController": ("qp_psdapf.qp.controller", "PsdapfController"),
    "ControllerConfig": ("qp_psdapf.qp.controller", "ControllerConfig"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module_name, attribute = _LAZY[name]
        module = import_module(module_name)
        value = module if attribute is None else getattr(module, attribute)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'qp_psdapf' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "ConfigError",
    "ControllerConfig",
    "DataError",
    "InputFileError",
    "MissingDependencyError",
    "NotSerialisableError",
    "ObservationError",
    "PsdapfController",
    "QpPsdapfError",
    "RobotDataNotFound",
    "RobotModelError",
    "SceneError",
    "SolverError",
    "UnknownNameError",
    "__version__",
    "fields",
    "human",
    "load_scene",
    "load_tiago",
]
