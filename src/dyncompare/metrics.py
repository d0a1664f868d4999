"""Comparison metrics between trajectories (SI units).

Per-sample differences of arrays (:func:`position_difference`, :func:`attitude_difference`,
:func:`vector_difference`), the orbital-energy drift, and their maxima between two
trajectories by quantity name (:data:`DIFFERENCES`, :func:`max_difference`,
:func:`max_differences`): the numbers every scenario summary reports as
``cross_engine_<quantity>_max_<unit>`` or ``<a>_vs_<b>_max_<unit>``.
"""

from __future__ import annotations

from typing import Callable, Iterable

import numpy as np

from .attitude import relative_principal_angle
from .orbits import specific_energy


def position_difference(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Euclidean norm of the difference per sample [m], arrays of shape (N, 3)."""
    return np.linalg.norm(np.asarray(r_a) - np.asarray(r_b), axis=1)


def attitude_difference(sigma_a: np.ndarray, sigma_b: np.ndarray) -> np.ndarray:
    """Principal angle of the relative attitude per sample [rad] (never arccos)."""
    return np.atleast_1d(relative_principal_angle(np.atleast_2d(sigma_a), np.atleast_2d(sigma_b)))


def vector_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Norm of the difference of per-sample vectors (e.g. the wheel speeds), shape (N,)."""
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=1)


def energy_drift(mu: float, r_N: np.ndarray, v_N: np.ndarray) -> float:
    """``max |E - E0| / |E0|`` of the specific orbital energy over the samples [-]."""
    E = specific_energy(mu, r_N, v_N)
    return float(np.max(np.abs(E - E[0])) / abs(E[0]))


#: quantity -> (unit of its JSON key, difference of two trajectories on the same grid: an
#: array whose maximum is the reported number)
DIFFERENCES: dict[str, tuple[str, Callable]] = {
    "attitude": ("rad", lambda a, b: attitude_difference(a.sigma_BN, b.sigma_BN)),  # hub principal angle
    "rate": ("radps", lambda a, b: vector_difference(a.omega_BN_B, b.omega_BN_B)),  # norm, B axes
    "position": ("m", lambda a, b: position_difference(a.r_CN_N, b.r_CN_N)),  # system CoM
    "wheel_speed": ("radps", lambda a, b: vector_difference(a.wheel_speeds, b.wheel_speeds)),  # norm over wheels
    "panel_theta": ("rad", lambda a, b: np.abs(a.panel_theta - b.panel_theta)),  # largest of any panel
    # Basilisk's panelAngleErrorMax: the norm over the panels per sample
    "panel_angle_error": ("rad", lambda a, b: vector_difference(a.panel_theta, b.panel_theta)),
    "joint_theta": ("rad", lambda a, b: np.abs(a.extras["chain_theta"] - b.extras["chain_theta"])),  # any joint
}


def max_difference(a, b, quantity: str) -> float:
    """Largest difference of ``quantity`` (a key of :data:`DIFFERENCES`) between two
    trajectories over their samples, in the quantity's unit."""
    return float(DIFFERENCES[quantity][1](a, b).max())


def max_differences(a, b, quantities: Iterable[str], prefix: str = "cross_engine_") -> dict[str, float]:
    """``{f"{prefix}{quantity}_max_{unit}": max_difference}`` for each of ``quantities``, in order."""
    return {f"{prefix}{q}_max_{DIFFERENCES[q][0]}": max_difference(a, b, q) for q in quantities}


def tolerance_failures(label: str, differences: dict, limits: dict, t_s: np.ndarray) -> list[str]:
    """Every checked quantity that exceeds its tolerance at some sample, as text (empty: all pass).

    ``differences``: pair -> quantity -> per-sample differences; ``limits``: pair -> quantity ->
    tolerance (a number or one per sample); a quantity missing from ``differences`` is skipped.
    Each line names the sample with the worst ratio, its time [s] and how many samples fail.
    """
    failures = []
    for pair, by_quantity in limits.items():
        for quantity, limit in by_quantity.items():
            if quantity not in differences[pair]:
                continue
            values = differences[pair][quantity]
            limit = np.broadcast_to(np.asarray(limit, dtype=float), values.shape)
            bad = np.flatnonzero(~(values <= limit))
            if bad.size:
                k = int(bad[np.argmax(values[bad] / limit[bad])])
                failures.append(f"{label}: {pair} {quantity} = {values[k]:.3e} > {limit[k]:.3e} at t = {t_s[k]:g} s "
                                f"({bad.size} of {values.size} samples)")
    return failures


def tolerance_margins(differences: dict, limits: dict) -> dict[str, dict[str, float]]:
    """``max over samples of difference / tolerance`` per checked quantity (< 1 passes)."""
    return {pair: {q: float(np.max(differences[pair][q] / np.asarray(lim, dtype=float)))
                   for q, lim in by_quantity.items() if q in differences[pair]}
            for pair, by_quantity in limits.items()}
