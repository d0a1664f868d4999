"""Propulsion description of a variable-mass spacecraft (scenarioCompareVariableMass).

A dry hub, one constant-volume spherical tank whose propellant is split into a
non-sloshing load, an optional spherical pendulum and linear spring-mass-dampers (all
hung at the tank centre), and an optional thruster drawing from the tank. Every dataclass
is frozen and validated on construction: bad input raises ``ValueError`` naming the
parameter, its value and the accepted range. The dynamics live in
:mod:`dyncompare.engines.bsm.varmass`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import direction, positive, vec3

#: standard gravity [m/s^2] (Basilisk's EARTH_GRAV), mass flow = F / (G0 Isp)
G0 = 9.80665


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only (the dataclasses are frozen, their vectors too)."""
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class FuelTank:
    """Constant-volume spherical tank (Basilisk ``FuelTankModelConstantVolume``).

    Parameters
    ----------
    radius : float
        Tank radius R [m]; the load's inertia about the tank centre is (2/5) m_T R^2 I3
        at its current mass m_T.
    r_TB_B : (3,) array
        Tank centre from B in the body frame [m] (pivot of every slosh model).
    propellant_mass : float
        All propellant initially in the tank [kg]: load + pendulum + spring-mass-dampers.
    capacity : float, optional
        Largest propellant mass the tank holds [kg]; default ``propellant_mass``.
    """

    radius: float
    r_TB_B: np.ndarray
    propellant_mass: float
    capacity: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
        object.__setattr__(self, "r_TB_B", _frozen(vec3("r_TB_B", self.r_TB_B)))
        object.__setattr__(self, "propellant_mass", positive("propellant_mass", self.propellant_mass, "kg"))
        cap = self.propellant_mass if self.capacity is None else positive("capacity", self.capacity, "kg")
        if self.propellant_mass > cap:
            raise ValueError(f"capacity: the tank holds {cap!r} kg, less than its propellant_mass "
                             f"{self.propellant_mass!r} kg; accepted: capacity >= propellant_mass")
        object.__setattr__(self, "capacity", cap)


@dataclass(frozen=True)
class SphericalPendulum:
    """Spherical-pendulum slosh mass (Basilisk ``sphericalPendulum``), pivot at the tank centre.

    Bob position from the pivot ``l = L (cos phi cos theta, sin phi cos theta, -sin theta)``
    in the P0 frame whose axes ``p01, p02, p03`` are given in B; damping force on the bob
    ``-d l'`` (Basilisk's matrix D = d I3).

    Parameters
    ----------
    mass : float  [kg];  length : float  L [m];  damping : float  d [N s/m]
    p01, p02, p03 : (3,) arrays, an orthonormal right-handed triad in B
    phi0, theta0 : float [rad];  phi_dot0, theta_dot0 : float [rad/s]
    """

    mass: float
    length: float
    damping: float = 0.0
    p01: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))
    p02: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    p03: np.ndarray = field(default_factory=lambda: np.array([0.0, -1.0, 0.0]))
    phi0: float = 0.0
    theta0: float = 0.0
    phi_dot0: float = 0.0
    theta_dot0: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass", positive("mass", self.mass, "kg"))
        object.__setattr__(self, "length", positive("length", self.length, "m"))
        object.__setattr__(self, "damping", positive("damping", self.damping, "N s/m", allow_zero=True))
        for n in ("p01", "p02", "p03"):
            object.__setattr__(self, n, _frozen(direction(n, getattr(self, n))))
        P = np.column_stack([self.p01, self.p02, self.p03])
        if not np.allclose(P.T @ P, np.eye(3), atol=1e-12) or np.linalg.det(P) < 0.0:
            raise ValueError(f"p01, p02, p03 must be an orthonormal right-handed triad, got {P.T.tolist()!r}")
        for n in ("phi0", "theta0", "phi_dot0", "theta_dot0"):
            x = float(getattr(self, n))
            if not math.isfinite(x):
                raise ValueError(f"{n} must be finite, got {x!r}")
            object.__setattr__(self, n, x)
        if abs(math.cos(self.theta0)) < 1e-6:
            raise ValueError(f"theta0 must keep cos(theta0) away from 0 (pendulum singularity), got {self.theta0!r}")

    @property
    def dcm_B_P0(self) -> np.ndarray:
        """Columns p01, p02, p03: maps P0 components to B."""
        return np.column_stack([self.p01, self.p02, self.p03])


@dataclass(frozen=True)
class SpringMassDamper:
    """Linear spring-mass-damper slosh mass (Basilisk ``linearSpringMassDamper``) on a line
    through the tank centre: ``r_Pc = r_T + rho p_hat``, spring force ``-k rho`` (rest at the
    tank centre), damper ``-c rho_dot``.

    Parameters
    ----------
    mass : float [kg];  axis : (3,) direction in B;  k : float [N/m];  c : float [N s/m]
    rho0 : float [m];  rho_dot0 : float [m/s]
    """

    mass: float
    axis: np.ndarray
    k: float
    c: float = 0.0
    rho0: float = 0.0
    rho_dot0: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass", positive("mass", self.mass, "kg"))
        object.__setattr__(self, "axis", _frozen(direction("axis", self.axis)))
        object.__setattr__(self, "k", positive("k", self.k, "N/m", allow_zero=True))
        object.__setattr__(self, "c", positive("c", self.c, "N s/m", allow_zero=True))
        for n in ("rho0", "rho_dot0"):
            x = float(getattr(self, n))
            if not math.isfinite(x):
                raise ValueError(f"{n} must be finite, got {x!r}")
            object.__setattr__(self, n, x)


@dataclass(frozen=True)
class Thruster:
    """Constant thruster fixed to the hub (Basilisk ``thrusterDynamicEffector``, no jet damping).

    Parameters
    ----------
    force : float
        Thrust magnitude F [N], >= 0.
    isp : float
        Specific impulse [s], > 0; mass flow ``F / (G0 isp)`` [kg/s].
    r_ThB_B : (3,) array
        Thruster location from B [m] (torque about B: ``r_ThB_B x F``).
    direction_B : (3,) array
        Thrust direction in B (normalized here).
    """

    force: float
    isp: float
    r_ThB_B: np.ndarray
    direction_B: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "force", positive("force", self.force, "N", allow_zero=True))
        object.__setattr__(self, "isp", positive("isp", self.isp, "s"))
        object.__setattr__(self, "r_ThB_B", _frozen(vec3("r_ThB_B", self.r_ThB_B)))
        object.__setattr__(self, "direction_B", _frozen(direction("direction_B", self.direction_B)))

    @property
    def mass_flow(self) -> float:
        """Propellant mass flow [kg/s], ``F / (G0 isp)``."""
        return self.force / (G0 * self.isp)


@dataclass(frozen=True)
class VarMassSpacecraft:
    """Dry hub (CoM at B) plus a propulsion system.

    Parameters
    ----------
    dry_mass : float
        Dry hub mass [kg].
    dry_inertia_B : (3,) array
        Principal inertia of the dry hub about B [kg m^2], body axes.
    tank : FuelTank or None
        The tank; required when a thruster, a leak or a slosh mass is given.
    pendulum : SphericalPendulum or None
    smds : tuple of SpringMassDamper
    thruster : Thruster or None
    use_thruster : bool
        True: the thruster pushes and draws its mass flow; False: no thrust, the same mass
        flow leaves as a leak (the series' variant).
    leak_rate : float
        Extra leak [kg/s], >= 0, added to the mass flow (default 0).
    """

    dry_mass: float
    dry_inertia_B: np.ndarray
    tank: FuelTank | None
    pendulum: SphericalPendulum | None = None
    smds: tuple = ()
    thruster: Thruster | None = None
    use_thruster: bool = True
    leak_rate: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "dry_mass", positive("dry_mass", self.dry_mass, "kg"))
        I = _frozen(vec3("dry_inertia_B", self.dry_inertia_B))
        if np.any(I <= 0.0) or I[0] + I[1] < I[2] or I[1] + I[2] < I[0] or I[0] + I[2] < I[1]:
            raise ValueError(f"dry_inertia_B must be positive and satisfy the triangle inequality, got {I.tolist()!r}")
        object.__setattr__(self, "dry_inertia_B", I)
        object.__setattr__(self, "smds", tuple(self.smds))
        object.__setattr__(self, "leak_rate", positive("leak_rate", self.leak_rate, "kg/s", allow_zero=True))
        needs_tank = self.thruster is not None or self.pendulum is not None or self.smds or self.leak_rate > 0.0
        if self.tank is None and needs_tank:
            raise ValueError("tank: an engine, a leak or a slosh mass needs a tank, got tank=None")
        if self.tank is not None and self.load_mass < 0.0:
            raise ValueError(f"pendulum/smds: slosh masses {self.slosh_mass!r} kg exceed the tank's propellant_mass "
                             f"{self.tank.propellant_mass!r} kg; accepted: slosh masses <= propellant_mass")

    @property
    def slosh_mass(self) -> float:
        """Initial pendulum + spring-mass-damper masses [kg]."""
        return (self.pendulum.mass if self.pendulum else 0.0) + sum(s.mass for s in self.smds)

    @property
    def load_mass(self) -> float:
        """Initial non-sloshing tank load [kg] (propellant minus slosh masses)."""
        return (self.tank.propellant_mass if self.tank else 0.0) - self.slosh_mass

    @property
    def wet_mass(self) -> float:
        """Initial total mass [kg]."""
        return self.dry_mass + (self.tank.propellant_mass if self.tank else 0.0)

    @property
    def mass_flow(self) -> float:
        """Total propellant mass flow leaving the tank while propellant remains [kg/s] (> 0)."""
        return (self.thruster.mass_flow if self.thruster else 0.0) + self.leak_rate


def series_spacecraft(use_thruster: bool = True) -> VarMassSpacecraft:
    """The scenarioCompareVariableMass spacecraft of Basilisk's series (Basilisk's script defaults)."""
    r_T = np.array([0.0, 0.0, -0.8])
    k, c = 10.939036, 0.0859930
    return VarMassSpacecraft(
        dry_mass=1500.0,
        dry_inertia_B=np.array([1200.0, 2000.0, 1900.0]),
        tank=FuelTank(radius=0.75, r_TB_B=r_T, propellant_mass=1500.0),
        pendulum=SphericalPendulum(mass=502.5, length=0.339, damping=0.585947, phi_dot0=0.02, theta_dot0=0.02),
        smds=(SpringMassDamper(25.0, [1.0, 0.0, 0.0], k, c, rho0=0.02),
              SpringMassDamper(25.0, [0.0, 1.0, 0.0], k, c, rho0=-0.02),
              SpringMassDamper(25.0, [0.0, 0.0, 1.0], k, c, rho0=-0.339)),
        thruster=Thruster(445.0, 234.0, np.array([0.0, 0.0, -1.5]), np.array([0.0, 0.0, 1.0])),
        use_thruster=use_thruster,
    )
