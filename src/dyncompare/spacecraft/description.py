"""Frozen description of a spacecraft: a rigid hub, reaction wheels and hinged panels.

Both engines are generated from a :class:`Spacecraft`: the BSM engine folds the wheel
tensors into the hub (balanced wheels add no mass), the MuJoCo engine makes every part a
body. Units are SI; vectors are in hub-frame (B) components.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import positive as _positive
from ..checks import vec3 as _vec3


def check_inertia(name: str, inertia) -> np.ndarray:
    """Return ``inertia`` as a 3x3 array after checking it is a physical inertia tensor.

    Accepts 3 principal moments or a 3x3 matrix; requires symmetry, positive
    definiteness and the triangle inequality of the principal moments.
    """
    a = np.asarray(inertia, dtype=float)
    if a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite principal moments or a 3x3 matrix [kg m^2], got {inertia!r}")
    if not np.allclose(a, a.T, rtol=0, atol=1e-12 * max(1.0, np.abs(a).max())):
        raise ValueError(f"{name} must be symmetric, got {inertia!r}")
    ev = np.linalg.eigvalsh(a)
    if ev[0] <= 0:
        raise ValueError(f"{name} must be positive definite (all principal moments > 0), got {inertia!r}")
    tol = 1e-12 * ev[-1]
    if ev[0] + ev[1] < ev[2] - tol:
        raise ValueError(
            f"{name} violates the triangle inequality (I1 + I2 >= I3 for principal moments "
            f"{ev[0]:.6g}, {ev[1]:.6g}, {ev[2]:.6g}), got {inertia!r}"
        )
    return a


def _dcm(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got {value!r}")
    if not np.allclose(a @ a.T, np.eye(3), atol=1e-12) or np.linalg.det(a) <= 0:
        raise ValueError(f"{name} must be a proper rotation matrix (orthonormal, det +1), got {value!r}")
    return a


@dataclass(frozen=True, eq=False)
class Hub:
    """The rigid hub.

    Attributes
    ----------
    mass : float
        [kg].
    inertia_Bc_B : ndarray (3, 3)
        Inertia about the hub centre of mass, B axes [kg m^2] (the bare core; wheels not
        included).
    r_BcB_B : ndarray (3,)
        Hub centre of mass from the hub origin B [m].
    """

    mass: float
    inertia_Bc_B: np.ndarray
    r_BcB_B: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "mass", _positive("hub_mass", self.mass, "kg"))
        object.__setattr__(self, "inertia_Bc_B", check_inertia("hub_core_inertia", self.inertia_Bc_B))
        object.__setattr__(self, "r_BcB_B", _vec3("r_BcB_B", self.r_BcB_B))


@dataclass(frozen=True, eq=False)
class ReactionWheel:
    """A balanced reaction wheel at the hub origin.

    Attributes
    ----------
    name : str
    spin_axis_B : ndarray (3,)
        Unit spin axis ``g_hat`` in B.
    js, jt : float
        Axial and transverse inertia [kg m^2].
    mass : float
        Mass of the MuJoCo wheel body [kg] (the balanced BSM wheel carries none).

    Motor torques and initial speeds belong to the case (dyncompare.case.Case).
    """

    name: str
    spin_axis_B: np.ndarray
    js: float
    jt: float
    mass: float = 1.0e-6

    def __post_init__(self):
        axis = _vec3(f"{self.name} spin axis", self.spin_axis_B)
        n = np.linalg.norm(axis)
        if n == 0:
            raise ValueError(f"{self.name} spin axis must be non-zero")
        object.__setattr__(self, "spin_axis_B", axis / n)
        object.__setattr__(self, "js", _positive("rw_js", self.js, "kg m^2"))
        object.__setattr__(self, "jt", _positive("rw_jt", self.jt, "kg m^2"))
        object.__setattr__(self, "mass", _positive("rw_mass", self.mass, "kg"))
        if 2.0 * self.jt < self.js * (1.0 - 1e-12):
            raise ValueError(f"rw_js, rw_jt violate the triangle inequality (2 jt >= js), got js={self.js}, jt={self.jt}")

    @property
    def inertia_B(self) -> np.ndarray:
        """Full (locked) wheel tensor ``js g g^T + jt (I - g g^T)`` in B [kg m^2]."""
        g = self.spin_axis_B
        gg = np.outer(g, g)
        return self.js * gg + self.jt * (np.eye(3) - gg)


@dataclass(frozen=True, eq=False)
class HingedPanel:
    """A rigid panel on a single-axis spring-damper hinge (Basilisk's hingedRigidBody).

    Attributes
    ----------
    name : str
    mass : float
        [kg].
    inertia_S : ndarray (3,)
        Principal inertia about the panel CoM in the panel frame S [kg m^2].
    d : float
        Hinge axis to panel CoM [m]; the CoM is at ``r_HB_B - d s1``.
    k, c : float
        Hinge stiffness [N m/rad] and damping [N m s/rad].
    r_HB_B : ndarray (3,)
        Hinge point from B [m].
    dcm_HB : ndarray (3, 3)
        Hinge frame H relative to B; the H 2-axis is the hinge axis.

    Deflections, rates and hinge motor torques belong to the case (dyncompare.case.Case).
    """

    name: str
    mass: float
    inertia_S: np.ndarray
    d: float
    k: float
    c: float
    r_HB_B: np.ndarray
    dcm_HB: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "mass", _positive("panel_mass", self.mass, "kg"))
        inertia = check_inertia("panel_inertia", self.inertia_S)
        if not np.allclose(inertia, np.diag(np.diag(inertia))):
            raise ValueError("panel_inertia must be principal (diagonal) in the panel frame S")
        object.__setattr__(self, "inertia_S", np.diag(inertia).copy())
        object.__setattr__(self, "d", _positive("panel_d", self.d, "m"))
        object.__setattr__(self, "k", _positive("panel_k", self.k, "N m/rad", allow_zero=True))
        object.__setattr__(self, "c", _positive("panel_c", self.c, "N m s/rad", allow_zero=True))
        object.__setattr__(self, "r_HB_B", _vec3("r_HB_B", self.r_HB_B))
        object.__setattr__(self, "dcm_HB", _dcm("dcm_HB", self.dcm_HB))

    def dcm_SB(self, theta: float) -> np.ndarray:
        """``[SB] = M2(theta) [HB]``."""
        return panel_dcm_SB(theta, self.dcm_HB)

    def r_SB_B(self, theta: float) -> np.ndarray:
        """Panel CoM from B at deflection ``theta`` [m]."""
        return self.r_HB_B - self.d * self.dcm_SB(theta)[0]

    def inertia_S_B(self, theta: float) -> np.ndarray:
        """Panel inertia about its CoM in B axes, ``[SB]^T [I_S] [SB]`` [kg m^2]."""
        SB = self.dcm_SB(theta)
        return SB.T @ np.diag(self.inertia_S) @ SB


def panel_dcm_SB(theta: float, dcm_HB: np.ndarray) -> np.ndarray:
    """``[SB] = M2(theta) [HB]`` with ``M2`` the 2-axis rotation of the :ref:`panel equations <equations-bsm-panels>`."""
    ct, st = math.cos(theta), math.sin(theta)
    M2 = np.array([[ct, 0.0, -st], [0.0, 1.0, 0.0], [st, 0.0, ct]])
    return M2 @ dcm_HB


@dataclass(frozen=True, eq=False)
class Spacecraft:
    """Hub, wheels (in order), panels (in order) and hinged chains (in order).

    Attributes
    ----------
    hub : Hub
    wheels : tuple of ReactionWheel
    panels : tuple of HingedPanel
    chains : tuple
        Serial chains of hinged segments (flexible arrays).
    hub_inertia_includes_wheels : bool
        False (default): ``hub.inertia_Bc_B`` is the bare core and the BSM hub inertia is the
        core plus every wheel tensor. True: it is given as Basilisk's ``IHubPntBc_B`` for
        balanced wheels, i.e. with the wheel tensors already folded in; the MuJoCo hub body
        then carries it minus the wheel tensors.
    """

    hub: Hub
    wheels: tuple[ReactionWheel, ...] = ()
    panels: tuple[HingedPanel, ...] = ()
    chains: tuple = ()
    hub_inertia_includes_wheels: bool = False

    def __post_init__(self):
        object.__setattr__(self, "wheels", tuple(self.wheels))
        object.__setattr__(self, "panels", tuple(self.panels))
        object.__setattr__(self, "chains", tuple(self.chains))
        names = [w.name for w in self.wheels] + [p.name for p in self.panels] + [c.name for c in self.chains]
        if len(set(names)) != len(names):
            raise ValueError(f"wheel, panel and chain names must be unique, got {names}")
        if self.hub_inertia_includes_wheels:
            check_inertia("hub inertia without the wheel tensors", self.core_inertia)

    @property
    def core_inertia(self) -> np.ndarray:
        """The bare hub's inertia about its CoM (the MuJoCo hub body) [kg m^2]."""
        if not self.hub_inertia_includes_wheels:
            return self.hub.inertia_Bc_B
        inertia = self.hub.inertia_Bc_B.copy()
        for w in self.wheels:
            inertia = inertia - w.inertia_B
        return inertia

    @property
    def bsm_hub_inertia(self) -> np.ndarray:
        """Hub inertia about the hub CoM for the BSM: core plus every wheel tensor, added
        as matrices in wheel order [kg m^2] (or the given inertia when it includes them)."""
        if self.hub_inertia_includes_wheels:
            return self.hub.inertia_Bc_B.copy()
        inertia = self.hub.inertia_Bc_B.copy()
        for w in self.wheels:
            inertia = inertia + w.inertia_B
        return inertia

    def body_mass_distribution(self, theta, include_wheels: bool = False):
        """Masses [kg] and CoM positions from B [m] of the lumped bodies.

        Order: hub, (wheels,) panels at deflections ``theta`` [rad] (one per panel).
        """
        masses = [self.hub.mass]
        points = [self.hub.r_BcB_B]
        if include_wheels:
            for w in self.wheels:
                masses.append(w.mass)
                points.append(np.zeros(3))
        for p, th in zip(self.panels, theta, strict=True):
            masses.append(p.mass)
            points.append(p.r_SB_B(th))
        return np.array(masses), np.array(points)

    def system_com_B(self, theta, include_wheels: bool = False) -> np.ndarray:
        """System CoM from B [m] at deflections ``theta`` (BSM: ``include_wheels=False``; MuJoCo: True)."""
        m, r = self.body_mass_distribution(theta, include_wheels)
        return (m[:, None] * r).sum(axis=0) / m.sum()

    def system_inertia_about_com(self, theta) -> np.ndarray:
        """Full BSM system inertia about the system CoM at deflections ``theta`` [kg m^2]:
        point-mass part + BSM hub inertia + every panel tensor."""
        m, r = self.body_mass_distribution(theta)
        c = (m[:, None] * r).sum(axis=0) / m.sum()
        inertia = self.bsm_hub_inertia.copy()
        for mi, ri in zip(m, r):
            d = ri - c
            inertia += mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        for p, th in zip(self.panels, theta):
            inertia += p.inertia_S_B(th)
        return inertia
