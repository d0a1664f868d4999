"""Classical orbit elements, Kepler's equation and the analytic two-body truth.

Element-to-state follows Basilisk's Python form (:ref:`conventions <conventions-orbit>`): perifocal radius
``r = p / (1 + e cos f)`` rotated to the inertial frame by the 3-1-3 sequence
(RAAN, inclination, argument of periapsis). Angles are radians unless a name says deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MU_EARTH = 3.98600436e14  # [m^3/s^2] Earth, Basilisk's 398600.436 km^3/s^2


@dataclass(frozen=True)
class ClassicalElements:
    """Classical elements of an elliptic orbit.

    Attributes
    ----------
    a : float
        Semi-major axis [m].
    e : float
        Eccentricity [-], ``0 <= e < 1``.
    i, raan, argp, f : float
        Inclination, right ascension of the ascending node, argument of periapsis and
        true anomaly [rad].
    """

    a: float
    e: float
    i: float
    raan: float
    argp: float
    f: float

    @classmethod
    def from_degrees(cls, a: float, e: float, i_deg: float, raan_deg: float, argp_deg: float, f_deg: float):
        """Elements from angles in degrees (converted by ``pi / 180``, as Basilisk does)."""
        d2r = math.pi / 180.0
        return cls(a, e, i_deg * d2r, raan_deg * d2r, argp_deg * d2r, f_deg * d2r)


def _check_elliptic(mu: float, oe: ClassicalElements) -> None:
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"mu must be a finite positive number [m^3/s^2], got {mu!r}")
    if not (math.isfinite(oe.e) and 0.0 <= oe.e < 1.0):
        raise ValueError(f"eccentricity must be in [0, 1), got {oe.e!r}")
    if not (math.isfinite(oe.a) and oe.a > 0):
        raise ValueError(f"semi_major_axis_m must be a finite positive number [m], got {oe.a!r}")
    for name in ("i", "raan", "argp", "f"):
        if not math.isfinite(getattr(oe, name)):
            raise ValueError(f"orbit angle {name} must be finite, got {getattr(oe, name)!r}")


def elements_to_rv(mu: float, oe: ClassicalElements) -> tuple[np.ndarray, np.ndarray]:
    """Inertial position [m] and velocity [m/s] of an elliptic orbit.

    Parameters
    ----------
    mu : float
        Gravitational parameter [m^3/s^2].
    oe : ClassicalElements
        Elements, ``0 <= e < 1``.
    """
    _check_elliptic(mu, oe)
    e, i, raan, argp, f = oe.e, oe.i, oe.raan, oe.argp, oe.f
    p = oe.a * (1.0 - e * e)
    r = p / (1.0 + e * math.cos(f))
    u = argp + f
    h_m = math.sqrt(mu * p)
    cu, su = math.cos(u), math.sin(u)
    cO, sO = math.cos(raan), math.sin(raan)
    ci, si = math.cos(i), math.sin(i)
    r_N = r * np.array([cu * cO - ci * su * sO, cu * sO + ci * su * cO, su * si])
    ew = e * math.cos(argp) + cu
    es = e * math.sin(argp) + su
    v_N = -(mu / h_m) * np.array([cO * es + ci * ew * sO, sO * es - ci * ew * cO, -ew * si])
    return r_N, v_N


def rv_to_elements(mu: float, r_N: np.ndarray, v_N: np.ndarray) -> ClassicalElements:
    """Classical elements of the elliptic orbit through ``r_N`` [m], ``v_N`` [m/s].

    Circular or equatorial orbits take the conventional zero for the undefined angle
    (argument of periapsis, respectively RAAN), keeping the true longitude right.
    """
    r_N = np.asarray(r_N, float)
    v_N = np.asarray(v_N, float)
    r = np.linalg.norm(r_N)
    v2 = float(v_N @ v_N)
    h_N = np.cross(r_N, v_N)
    h = np.linalg.norm(h_N)
    e_N = np.cross(v_N, h_N) / mu - r_N / r
    e = float(np.linalg.norm(e_N))
    energy = 0.5 * v2 - mu / r
    if energy >= 0:
        raise ValueError("rv_to_elements: the state is not on an elliptic orbit (energy >= 0)")
    a = -mu / (2.0 * energy)
    i = math.acos(max(-1.0, min(1.0, h_N[2] / h)))
    n_N = np.array([-h_N[1], h_N[0], 0.0])
    n = np.linalg.norm(n_N)
    tol = 1e-11
    if n > tol * h:
        raan = math.atan2(n_N[1], n_N[0]) % (2 * math.pi)
        node = n_N / n
    else:
        raan = 0.0
        node = np.array([1.0, 0.0, 0.0])
    w_N = np.cross(h_N / h, node)  # in-plane, 90 deg ahead of the node
    if e > tol:
        argp = math.atan2(e_N @ w_N, e_N @ node) % (2 * math.pi)
        p_N = e_N / e
        q_N = np.cross(h_N / h, p_N)
        f = math.atan2(r_N @ q_N, r_N @ p_N) % (2 * math.pi)
    else:
        argp = 0.0
        f = math.atan2(r_N @ w_N, r_N @ node) % (2 * math.pi)
    return ClassicalElements(a, e, i, raan, argp, f)


def solve_kepler(mean_anomaly: np.ndarray | float, e: float, tol: float = 1e-15, max_iter: int = 50):
    """Eccentric anomaly ``E`` [rad] with ``E - e sin E = M``, by Newton's method.

    Parameters
    ----------
    mean_anomaly : float or ndarray
        Mean anomaly ``M`` [rad].
    e : float
        Eccentricity, ``0 <= e < 1``.
    tol : float
        Convergence on the Newton correction [rad].
    max_iter : int
        Iteration limit; exceeding it raises ``RuntimeError``.
    """
    if not (0.0 <= e < 1.0):
        raise ValueError(f"eccentricity must be in [0, 1), got {e!r}")
    M = np.asarray(mean_anomaly, dtype=float)
    Mw = np.mod(M + np.pi, 2 * np.pi) - np.pi  # wrapped to [-pi, pi)
    # standard starting guess; pi for high e, where M + e sin M can overshoot
    E = np.where(Mw < 0, -np.pi, np.pi) if e > 0.8 else Mw + e * np.sin(Mw)
    for _ in range(max_iter):
        residual = E - e * np.sin(E) - Mw
        dE = residual / (1.0 - e * np.cos(E))
        E = E - dE
        # converged when the step is negligible or the residual is at round-off (for e -> 1
        # near periapsis 1 - e cos E is tiny and the step never drops below tol)
        if np.all((np.abs(dE) <= tol * np.maximum(1.0, np.abs(E))) | (np.abs(residual) <= 4e-16 * np.pi)):
            break
    else:
        raise RuntimeError("solve_kepler did not converge")
    E = E + (M - Mw)  # restore the revolutions
    return float(E) if np.ndim(mean_anomaly) == 0 else E


def specific_energy(mu: float, r_N: np.ndarray, v_N: np.ndarray) -> np.ndarray:
    """Specific orbital energy ``|v|^2/2 - mu/|r|`` [J/kg] for arrays of shape (..., 3)."""
    r_N = np.asarray(r_N, float)
    v_N = np.asarray(v_N, float)
    return 0.5 * np.sum(v_N * v_N, axis=-1) - mu / np.linalg.norm(r_N, axis=-1)


@dataclass(frozen=True)
class KeplerOrbit:
    """The analytic two-body truth of an elliptic orbit."""

    mu: float
    elements: ClassicalElements

    @classmethod
    def from_classical(cls, mu: float, a: float, e: float, i: float, raan: float, argp: float, f: float):
        """Orbit from elements in radians, checked (elliptic, finite, ``a > 0``)."""
        oe = ClassicalElements(a, e, i, raan, argp, f)
        _check_elliptic(mu, oe)
        return cls(mu, oe)

    @property
    def period(self) -> float:
        """Orbit period ``2 pi sqrt(a^3/mu)`` [s]."""
        return 2.0 * math.pi * math.sqrt(self.elements.a**3 / self.mu)

    @property
    def mean_motion(self) -> float:
        """Mean motion ``sqrt(mu/a^3)`` [rad/s]."""
        return math.sqrt(self.mu / self.elements.a**3)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and velocity [m/s] at t = 0."""
        return elements_to_rv(self.mu, self.elements)

    def states(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity at ``times`` [s] since epoch, arrays of shape (N, 3)."""
        oe = self.elements
        e = oe.e
        f0 = oe.f
        E0 = 2.0 * math.atan2(math.sqrt(1 - e) * math.sin(f0 / 2), math.sqrt(1 + e) * math.cos(f0 / 2))
        M0 = E0 - e * math.sin(E0)
        times = np.asarray(times, float)
        E = np.atleast_1d(solve_kepler(M0 + self.mean_motion * times, e))
        f = 2.0 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))
        r = np.empty((times.size, 3))
        v = np.empty((times.size, 3))
        for k, fk in enumerate(f):
            r[k], v[k] = elements_to_rv(self.mu, ClassicalElements(oe.a, e, oe.i, oe.raan, oe.argp, float(fk)))
        return r, v
