"""The MuJoCo multibody engine: models generated from the description, two kernel paths.

* :mod:`.model`: ``MjSpec`` models built from a :class:`~dyncompare.spacecraft.Spacecraft`
  (or a point mass);
* :mod:`.kernels`: one derivative evaluation as a Python reference (``mujoco`` bindings)
  and as a numba kernel calling MuJoCo's C API (:mod:`.capi`);
* :mod:`.engine`: :class:`MujocoPointMassEngine`, :class:`MujocoMultibodyEngine`, and
  :class:`MujocoStagesEngine` (MuJoCo's stages alone, a timing instrument).
"""

from .engine import MujocoMultibodyEngine, MujocoPointMassEngine, MujocoStagesEngine, system_com
from .model import multibody_model, point_mass_model

__all__ = [
    "MujocoMultibodyEngine",
    "MujocoPointMassEngine",
    "MujocoStagesEngine",
    "multibody_model",
    "point_mass_model",
    "system_com",
]
