"""dak: the data-driven approximation kinematic (DAK) model of PneuNets bending actuators.

Reproduces and extends Actuators 2022, 11(2), 58 (doi:10.3390/act11020058).

The public API is imported lazily, so ``import dak`` and :class:`dak.DAKModel`
need only numpy; pandas and statsmodels load on first use of the functions
that need them.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "DAKModel": "dak.model",
    "ExtrapolationWarning": "dak.model",
    "Geometry": "dak.geometry",
    "load_geometry": "dak.geometry",
    "DataError": "dak.errors",
    "load_angles": "dak.data",
    "load_validation": "dak.data",
    "load_inputs": "dak.data",
    "load_paper_reported": "dak.data",
    "fit": "dak.regression",
    "Gripper": "dak.gripper",
    "load_model": "dak.modelfile",
    "save_model": "dak.modelfile",
    "coefficient_table": "dak.regression",
    "joint_positions": "dak.kinematics",
    "relative_angles": "dak.kinematics",
    "base_from_joints": "dak.kinematics",
    "validation_table": "dak.metrics",
    "validation_summary": "dak.metrics",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'dak' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
