"""The DAK model itself: geometry, the Eq. 4-7 kernel, :class:`DAKModel`, the model file, exceptions.

Imports numpy and the standard library only: this is what a control loop loads
(``dak.load_model(path).shape(pressure_bar)``). Every other part of ``dak`` may import it; it imports
nothing else of ``dak``.
"""

from dak.core._files import NamedBytes
from dak.core.exceptions import DataError, ExtrapolationWarning, OpeningError, UsageError
from dak.core.geometry import Geometry, geometry_from_dict
from dak.core.kinematics import base_from_joints, joint_jacobian, joint_positions, relative_angles
from dak.core.model import DAKModel
from dak.core.modelfile import load_model, save_model

__all__ = [
    "DAKModel",
    "DataError",
    "ExtrapolationWarning",
    "Geometry",
    "NamedBytes",
    "OpeningError",
    "UsageError",
    "base_from_joints",
    "geometry_from_dict",
    "joint_jacobian",
    "joint_positions",
    "load_model",
    "relative_angles",
    "save_model",
]

from dak.core._lazy import attach  # noqa: E402 - after the names it lists

__getattr__, __dir__ = attach(__name__, module_globals=globals())  # every submodule, on first access
