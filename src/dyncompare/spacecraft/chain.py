"""Frozen description of a hinged chain: N rigid segments in series on one root hinge.

Geometry (scenarioCompareFlexPanels): the root hinge is at ``r_HB_B`` with the
hinge frame ``H`` given by ``dcm_HB`` (its 2-axis is the hinge axis of every joint). Joint
``i`` carries the angle ``theta_i`` of segment ``i`` RELATIVE to its parent (segment
``i - 1``, or the hub for ``i = 0``), about the common axis ``y_hat`` (row 1 of
``dcm_HB``). The segment frame is ``[S_i B] = M2(phi_i) [HB]`` with the absolute angle
``phi_i = theta_0 + ... + theta_i`` and ``M2`` the 2-axis rotation of the :ref:`panel equations <equations-bsm-panels>`.
Segment ``i`` has its CoM at ``h_i - d s1_i`` and the next hinge at ``h_{i+1} = h_i - 2 d
s1_i`` (``s1_i`` = row 0 of ``[S_i B]``), so with ``dcm_HB = I`` the chain extends toward
``-x`` and a positive angle swings it toward ``+z``. Every joint has a torsional spring
``k`` (rest angle 0) and damper ``c`` acting on its relative angle.

Units are SI; vectors are in hub-frame (B) components.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from ..checks import vec3 as _vec3
from .description import _dcm, check_inertia, panel_dcm_SB


def _finite(name: str, value, unit: str, lower: float | None = None, strict: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number [{unit}], got {value!r}") from None
    ok = math.isfinite(v) and (lower is None or (v > lower if strict else v >= lower))
    if not ok:
        rng = "" if lower is None else (f" and > {lower:g}" if strict else f" and >= {lower:g}")
        raise ValueError(f"{name} must be finite{rng} [{unit}], got {value!r}")
    return v


def _n_segments(value) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and not isinstance(value, bool) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"n_segments must be an integer >= 1, got {value!r}")
    if int(value) < 1:
        raise ValueError(f"n_segments must be an integer >= 1, got {value!r}")
    return int(value)


def _per_segment(name: str, value, n: int, unit: str) -> np.ndarray:
    a = np.zeros(n) if value is None else np.asarray(value, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be {n} finite numbers (one per segment) [{unit}], got {value!r}")
    return a.copy()


@dataclass(frozen=True, eq=False)
class HingedChain:
    """N identical rigid segments in series on spring-damper hinges.

    Attributes
    ----------
    name : str
    n_segments : int
        Number of segments N >= 1.
    mass : float
        Mass of one segment [kg].
    inertia_S : ndarray (3,)
        Principal inertia of one segment about its CoM in segment axes
        ``(I_ax, I_bar, I_bar)`` [kg m^2] (segment x along the chain, y the hinge axis).
    d : float
        Half-length of a segment: hinge to CoM [m]; hinge to next hinge is ``2 d``.
    k, c : float
        Stiffness [N m/rad] (> 0) and damping [N m s/rad] (>= 0) of every joint.
    r_HB_B : ndarray (3,)
        Root hinge point from B [m].
    dcm_HB : ndarray (3, 3)
        Root hinge frame relative to B; its 2-axis is the hinge axis of every joint.
    theta0, theta_dot0 : ndarray (N,)
        Initial relative angles [rad] and rates [rad/s], root first.
    """

    name: str
    n_segments: int
    mass: float
    inertia_S: np.ndarray
    d: float
    k: float
    c: float
    r_HB_B: np.ndarray = field(default_factory=lambda: np.zeros(3))
    dcm_HB: np.ndarray = field(default_factory=lambda: np.eye(3))
    theta0: np.ndarray | None = None
    theta_dot0: np.ndarray | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        n = _n_segments(self.n_segments)
        object.__setattr__(self, "n_segments", n)
        object.__setattr__(self, "mass", _finite("segment_mass", self.mass, "kg", 0.0))
        inertia = check_inertia("segment_inertia", self.inertia_S)
        if not np.array_equal(inertia, np.diag(np.diag(inertia))):
            raise ValueError(f"segment_inertia must be principal (diagonal) in the segment frame, got {self.inertia_S!r}")
        object.__setattr__(self, "inertia_S", np.diag(inertia).copy())
        object.__setattr__(self, "d", _finite("d", self.d, "m", 0.0))
        object.__setattr__(self, "k", _finite("k", self.k, "N m/rad", 0.0))
        object.__setattr__(self, "c", _finite("c", self.c, "N m s/rad", 0.0, strict=False))
        object.__setattr__(self, "r_HB_B", _vec3("r_HB_B", self.r_HB_B))
        object.__setattr__(self, "dcm_HB", _dcm("dcm_HB", self.dcm_HB))
        object.__setattr__(self, "theta0", _per_segment("theta0", self.theta0, n, "rad"))
        object.__setattr__(self, "theta_dot0", _per_segment("theta_dot0", self.theta_dot0, n, "rad/s"))
        for a in (self.inertia_S, self.r_HB_B, self.dcm_HB, self.theta0, self.theta_dot0):
            a.setflags(write=False)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_array(
        cls,
        name: str,
        n_segments: int,
        array_mass: float,
        array_length: float,
        k: float,
        c: float,
        r_HB_B=(0.0, 0.0, 0.0),
        dcm_HB=None,
        theta0=None,
        theta_dot0=None,
    ) -> "HingedChain":
        """An array of mass ``array_mass`` [kg] and length ``array_length`` [m] cut into
        ``n_segments`` equal segments (scenarioCompareFlexPanels).

        Segment mass ``M / N``, half-length ``d = L / (2 N)``, transverse inertia
        ``I_bar = m (2 d)^2 / 12`` (a slender rod about its centre), axial inertia
        ``I_ax = max(0.05 I_bar, 1e-4)``; inertia ``diag(I_ax, I_bar, I_bar)``.
        ``theta0`` / ``theta_dot0`` are per segment (N numbers, root first; default 0).
        """
        n = _n_segments(n_segments)
        array_mass = _finite("array_mass", array_mass, "kg", 0.0)
        array_length = _finite("array_length", array_length, "m", 0.0)
        m = array_mass / n
        d = array_length / (2 * n)
        i_bar = m * (2.0 * d) ** 2 / 12.0
        i_ax = max(0.05 * i_bar, 1e-4)
        return cls(
            name=name,
            n_segments=n,
            mass=m,
            inertia_S=np.array([i_ax, i_bar, i_bar]),
            d=d,
            k=k,
            c=c,
            r_HB_B=r_HB_B,
            dcm_HB=np.eye(3) if dcm_HB is None else dcm_HB,
            theta0=theta0,
            theta_dot0=theta_dot0,
        )

    # ------------------------------------------------------------------ geometry
    @property
    def total_mass(self) -> float:
        """Mass of the whole chain [kg]."""
        return self.n_segments * self.mass

    @property
    def hinge_axis_B(self) -> np.ndarray:
        """The common hinge axis ``y_hat`` in B (row 1 of ``dcm_HB``)."""
        return self.dcm_HB[1].copy()

    def absolute_angles(self, theta) -> np.ndarray:
        """``phi_i = theta_0 + ... + theta_i`` [rad], shape (N,)."""
        return np.cumsum(_per_segment("theta", theta, self.n_segments, "rad"))

    def segment_dcm_SB(self, theta) -> np.ndarray:
        """``[S_i B] = M2(phi_i) [HB]``, shape (N, 3, 3)."""
        return np.array([panel_dcm_SB(p, self.dcm_HB) for p in self.absolute_angles(theta)])

    def hinge_points_B(self, theta) -> np.ndarray:
        """Hinge points ``h_0 .. h_{N-1}`` from B [m], shape (N, 3)."""
        s1 = self.segment_dcm_SB(theta)[:, 0]
        steps = np.vstack([np.zeros(3), -2.0 * self.d * s1[:-1]])
        return self.r_HB_B + np.cumsum(steps, axis=0)

    def segment_com_B(self, theta) -> np.ndarray:
        """Segment CoMs from B [m], shape (N, 3)."""
        return self.hinge_points_B(theta) - self.d * self.segment_dcm_SB(theta)[:, 0]

    def tip_B(self, theta) -> np.ndarray:
        """Free end of the last segment from B [m]."""
        return self.hinge_points_B(theta)[-1] - 2.0 * self.d * self.segment_dcm_SB(theta)[-1, 0]

    def natural_period(self) -> float:
        """``T_n = 2 pi sqrt((I_bar + m d^2) / k)`` of one segment on one joint [s]
        (the FlexPanels step rule ``dt(N) = min(0.01, T_n / 200)``)."""
        return 2.0 * math.pi * math.sqrt((self.inertia_S[1] + self.mass * self.d**2) / self.k)
