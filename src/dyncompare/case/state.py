"""Initial state of a case, and the one conversion from the system-CoM state to the hub origin."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..attitude import mrp_to_dcm


@dataclass(frozen=True, eq=False)
class InitialState:
    """The state at t = 0, given for the SYSTEM centre of mass (as Basilisk takes it).

    Attributes
    ----------
    r_CN_N, v_CN_N : ndarray (3,)
        System CoM position [m] and velocity [m/s], inertial.
    sigma_BN : ndarray (3,)
        Hub attitude (MRP).
    omega_BN_B : ndarray (3,)
        Hub rate in B [rad/s].
    wheel_speeds : ndarray (n_wheels,)
        Wheel speeds relative to the hub [rad/s].
    hinge_theta, hinge_theta_dot : ndarray (n_panels,)
        Panel deflections [rad] and rates [rad/s].
    chain_theta, chain_theta_dot : ndarray (total segments,)
        Every hinged chain's relative joint angles [rad] and rates [rad/s], chains in order,
        root first; empty: the chains' own ``theta0``, ``theta_dot0`` (read through
        :meth:`Case.chain_initial`).
    """

    r_CN_N: np.ndarray
    v_CN_N: np.ndarray
    sigma_BN: np.ndarray = field(default_factory=lambda: np.zeros(3))
    omega_BN_B: np.ndarray = field(default_factory=lambda: np.zeros(3))
    wheel_speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hinge_theta: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hinge_theta_dot: np.ndarray = field(default_factory=lambda: np.zeros(0))
    chain_theta: np.ndarray = field(default_factory=lambda: np.zeros(0))
    chain_theta_dot: np.ndarray = field(default_factory=lambda: np.zeros(0))


def hub_origin_state(r_CN_N, v_CN_N, sigma_BN, omega_BN_B, c_B, c_prime_B) -> tuple[np.ndarray, np.ndarray]:
    """Hub-origin position [m] and velocity [m/s] of a system-CoM state (:ref:`equations <equations-bsm-initial>`):

    ``r_BN_N = r_CN_N - [NB] c``, ``v_BN_N = v_CN_N - [NB] (c' + omega x c)``,

    with ``c`` the system CoM from B and ``c'`` its B-frame rate, from the engine's own
    masses (the BSM's balanced wheels carry none, MuJoCo's wheel bodies do).
    """
    NB = mrp_to_dcm(np.asarray(sigma_BN, float)).T
    c = np.asarray(c_B, float)
    r = np.asarray(r_CN_N, float) - NB @ c
    v = np.asarray(v_CN_N, float) - NB @ (np.asarray(c_prime_B, float) + np.cross(omega_BN_B, c))
    return r, v
