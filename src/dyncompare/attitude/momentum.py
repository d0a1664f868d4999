"""Angular momentum of a rigid body under a body-fixed torque, and its analytic truth.

``H_N(t) = H_N(0) + integral_0^t [NB(s)] L_B ds`` along an attitude history: the truth the
torque scenario checks each engine against (gravity exerts no torque about the CoM).
"""

from __future__ import annotations

import numpy as np

from .mrp import mrp_to_dcm


def _dcms_NB(sigma_BN: np.ndarray) -> np.ndarray:
    return np.array([mrp_to_dcm(s).T for s in np.atleast_2d(sigma_BN)])


def inertial_angular_momentum(sigma_BN: np.ndarray, omega_BN_B: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """``H_N = [NB] [I] omega`` of a rigid body about its CoM [kg m^2/s], shape (N, 3).

    Parameters
    ----------
    sigma_BN : ndarray, shape (N, 3)
        Attitude MRPs.
    omega_BN_B : ndarray, shape (N, 3)
        Body rates [rad/s].
    inertia : ndarray, shape (3, 3)
        Inertia about the CoM, body axes [kg m^2].
    """
    return np.einsum("nij,jk,nk->ni", _dcms_NB(sigma_BN), np.asarray(inertia, float), np.asarray(omega_BN_B, float))


def cumulative_integral(f: np.ndarray, dx: float) -> np.ndarray:
    """``F_k = integral_0^{t_k} f dt`` on a uniform grid, fourth order at every sample.

    Each interval ``[t_i, t_i+1]`` is integrated exactly for the cubic through four
    neighbouring samples: ``dx/24 (-f_i-1 + 13 f_i + 13 f_i+1 - f_i+2)`` inside, the
    one-sided ``dx/24 (9 f_0 + 19 f_1 - 5 f_2 + f_3)`` (and its mirror) at the ends; local
    error ``O(dx^5)``. (``scipy.integrate.cumulative_simpson`` is only third order locally
    at odd samples.) Fewer than four samples fall back to the trapezoidal rule.

    Parameters
    ----------
    f : ndarray, shape (N, ...)
        Samples along axis 0.
    dx : float
        Sample spacing.
    """
    f = np.asarray(f, float)
    n = f.shape[0]
    if n < 4:
        pieces = 0.5 * dx * (f[1:] + f[:-1])
    else:
        pieces = np.empty((n - 1,) + f.shape[1:])
        pieces[0] = dx / 24.0 * (9.0 * f[0] + 19.0 * f[1] - 5.0 * f[2] + f[3])
        pieces[1:-1] = dx / 24.0 * (-f[:-3] + 13.0 * f[1:-2] + 13.0 * f[2:-1] - f[3:])
        pieces[-1] = dx / 24.0 * (f[-4] - 5.0 * f[-3] + 19.0 * f[-2] + 9.0 * f[-1])
    return np.concatenate([np.zeros((1,) + f.shape[1:]), np.cumsum(pieces, axis=0)])


def analytic_momentum(t_s: np.ndarray, sigma_BN: np.ndarray, H0_N: np.ndarray, torque_B) -> np.ndarray:
    """``H(t) = H0 + integral_0^t [NB(s)] L_B ds`` along an attitude history [kg m^2/s].

    The integral is :func:`cumulative_integral` on the samples ``t_s`` (uniform),
    fourth order in the sample spacing.
    """
    t_s = np.asarray(t_s, float)
    torque_N = _dcms_NB(sigma_BN) @ np.asarray(torque_B, float)
    return np.asarray(H0_N, float) + cumulative_integral(torque_N, float(t_s[1] - t_s[0]))


def momentum_error(traj, inertia: np.ndarray, torque_B) -> np.ndarray:
    """``|H - H_analytic| / |H_analytic|`` per sample [-] (the engine's H against the
    integral of its own attitude history)."""
    H = inertial_angular_momentum(traj.sigma_BN, traj.omega_BN_B, inertia)
    H_ref = analytic_momentum(traj.t_s, traj.sigma_BN, H[0], torque_B)
    return np.linalg.norm(H - H_ref, axis=1) / np.linalg.norm(H_ref, axis=1)


def sampled_momentum_errors(runs: dict, inertia: np.ndarray, torque_B, every: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{engine: (t_s, momentum_error)}`` of runs recorded at every step (the quadrature of
    :func:`analytic_momentum` then far below the engines' own error), kept at every
    ``every``-th sample (the sampling grid)."""
    return {e: (traj.t_s[::every], momentum_error(traj, inertia, torque_B)[::every]) for e, traj in runs.items()}
