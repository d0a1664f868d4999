"""Engine options of a case: the physics experiments each engine can be asked to run.

The defaults are the engines as they compare with Basilisk (MuJoCo: gravity per body in
the inertial frame, as MJScene; BSM: one uniform field at the system CoM, as Basilisk's
``spacecraft`` without a ``GravityGradientEffector``). The other values switch one
modelling choice at a time, so a difference between the engines can be traced to its cause:

``mujoco_gravity``
    ``"per_body"``: ``m_i g(r_i)`` at every body's own CoM (default); ``"uniform"``: one
    field ``g(r_C)`` taken at the system CoM for every body, ``m_i g(r_C)`` (the BSM's
    model of gravity, in MuJoCo).
``mujoco_frame``
    ``"inertial"``: MuJoCo's world is the inertial frame N (default); ``"com_relative"``:
    MuJoCo's world is the non-rotating frame translating with the system CoM. Every body
    then gets ``m_i (g(r_i) - a_C)`` with ``a_C = sum_j m_j g(r_j) / M`` (the CoM's own
    acceleration, external forces included), so the forces sum to zero, and the frame
    origin ``r_C'' = a_C`` is integrated alongside by the same RK4 (six extra states). The
    physics is the same; the orbital velocity no longer enters MuJoCo's bias forces.
``bsm_gravity_gradient``
    ``"none"`` (default); ``"bodies"``: a torque about the system CoM on the hub,
    ``sum_i (r_i - c) x m_i g(r_i)`` over the bodies' CoMs (what per-body forces resolve:
    no gravity within one body); ``"system_inertia"``: Basilisk's
    ``GravityGradientEffector``, ``3 mu / |r_C|^5 (r_C x [I_C] r_C)`` with the full system
    inertia about the CoM at the current configuration (every body's own inertia included).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

#: accepted values of each option, the default first
CHOICES: dict[str, tuple[str, ...]] = {
    "mujoco_gravity": ("per_body", "uniform"),
    "mujoco_frame": ("inertial", "com_relative"),
    "bsm_gravity_gradient": ("none", "bodies", "system_inertia"),
}


def check_choice(name: str, value) -> str:
    """``value`` if it is one of ``CHOICES[name]``, else ``ValueError`` naming the option.

    Raises
    ------
    ValueError
        ``"<name> = <value> is invalid: expected one of ..."``.
    """
    accepted = CHOICES[name]
    if not isinstance(value, str) or value not in accepted:
        raise ValueError(f"{name} = {value!r} is invalid: expected one of {', '.join(map(repr, accepted))}")
    return value


@dataclass(frozen=True)
class EngineOptions:
    """Modelling options of the engines (module docstring); validated when built.

    Attributes
    ----------
    mujoco_gravity : {"per_body", "uniform"}
    mujoco_frame : {"inertial", "com_relative"}
    bsm_gravity_gradient : {"none", "bodies", "system_inertia"}
    """

    mujoco_gravity: str = "per_body"
    mujoco_frame: str = "inertial"
    bsm_gravity_gradient: str = "none"

    def __post_init__(self):
        for f in dataclasses.fields(self):
            check_choice(f.name, getattr(self, f.name))

    @property
    def is_default(self) -> bool:
        """True when every option has its default (the engines as Basilisk's)."""
        return self == EngineOptions()

    def replace(self, **changes) -> "EngineOptions":
        """New options with ``changes`` applied (checked again)."""
        return dataclasses.replace(self, **changes)

    def describe(self) -> str:
        """``"mujoco_gravity=per_body, ..."`` for labels and messages."""
        return ", ".join(f"{f.name}={getattr(self, f.name)}" for f in dataclasses.fields(self))
