"""dak: the data-driven approximation kinematic (DAK) model of PneuNets bending actuators.

Reproduces and extends Actuators 2022, 11(2), 58 (doi:10.3390/act11020058).

The package is grouped by job, in the order data flows: :mod:`dak.io` (inputs and outputs),
:mod:`dak.stats` (fits, order selection, uncertainty, metrics), :mod:`dak.core` (the model and
its Eq. 4-7 kernel, numpy only), :mod:`dak.baselines`, :mod:`dak.gripper` and :mod:`dak.export`
(uses of the model: other shapes, two fingers, C for a controller), :mod:`dak.vision` (markers in
photographs), :mod:`dak.paper` (this paper's printed numbers and claims), :mod:`dak.viz` (figures
and the explorer), :mod:`dak.report` and :mod:`dak.gallery` (the notebooks run and indexed),
:mod:`dak.workflows` (the work behind every front door), and the front doors on top:
:mod:`dak.cli`, :mod:`dak.app`, :mod:`dak.notebook`, :mod:`dak.teaching`.

The public API is imported lazily, so ``import dak`` and :class:`dak.DAKModel` need only
numpy; pandas and statsmodels load on first use of the functions that need them. ``__all__``
(what ``from dak import *`` gives) holds the numpy-only names; :data:`LAZY` the names that load
pandas, statsmodels or scipy when first used (``dak.fit``), and :data:`SUBPACKAGES` every
subpackage and module ``dak.<name>`` gives.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: names that need numpy only: what ``from dak import *`` gives
_CORE = {
    "DAKModel": "dak.core.model",
    "Geometry": "dak.core.geometry",
    "DataError": "dak.core.exceptions",
    "UsageError": "dak.core.exceptions",
    "OpeningError": "dak.core.exceptions",
    "ReportError": "dak.core.exceptions",
    "ExtrapolationWarning": "dak.core.exceptions",
    "NamedBytes": "dak.core",
    "joint_positions": "dak.core.kinematics",
    "joint_jacobian": "dak.core.kinematics",
    "relative_angles": "dak.core.kinematics",
    "base_from_joints": "dak.core.kinematics",
    "load_model": "dak.core.modelfile",
    "save_model": "dak.core.modelfile",
}

#: names that load pandas, statsmodels or scipy on first use: ``dak.fit`` works, ``from dak import *`` leaves them out
LAZY = {
    "load_geometry": "dak.io.inputs",
    "load_angles": "dak.io.inputs",
    "load_validation": "dak.io.inputs",
    "load_inputs": "dak.workflows.inputs",
    "fit": "dak.stats.fitting",
    "fit_models": "dak.stats.regression",
    "coefficient_table": "dak.stats.regression",
    "with_shape_error": "dak.stats.calibration",
    "validation_table": "dak.stats.metrics",
    "validation_summary": "dak.stats.metrics",
    "load_paper_reported": "dak.paper.printed",
    "Gripper": "dak.gripper",
    "export_c": "dak.export",
    "shape_table": "dak.io.outputs",
}

_EXPORTS = _CORE | LAZY

#: every subpackage and module ``dak.<name>`` gives after a plain ``import dak`` (a test checks it against the files)
SUBPACKAGES = (
    "app",
    "baselines",
    "cli",
    "core",
    "examples",
    "export",
    "gallery",
    "gripper",
    "io",
    "notebook",
    "paper",
    "report",
    "stats",
    "synthetic",
    "teaching",
    "vision",
    "viz",
    "workflows",
)

__all__ = sorted(_CORE)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    if name in SUBPACKAGES:
        return importlib.import_module(f"dak.{name}")
    raise AttributeError(f"module 'dak' has no attribute {name!r}")


def __dir__() -> list[str]:
    own = {"LAZY", "SUBPACKAGES", "__version__"}  # not what the imports above leave (annotations, Any, importlib)
    return sorted(own | set(_EXPORTS) | set(SUBPACKAGES))
