"""The gravity-gradient torque on a spacecraft's bodies, evaluated from its description and a
recorded trajectory, outside any engine.

The BSM applies gravity as one uniform field at the system CoM; a per-body force model
(MuJoCo's) also exerts the torque of the field's gradient across the bodies. Two numbers
measure it: the instantaneous angular-acceleration scale of a configuration
(:func:`rate_estimate`), and the torque's history along a trajectory (:func:`torque_history`),
each sample formed by the reference functions of the engine's own option
(:mod:`dyncompare.engines.bsm.gravity_gradient`).
"""

from __future__ import annotations

import numpy as np

from .attitude import mrp_to_dcm
from .engines.bsm import gravity_gradient as gg


def _bodies_about_com(sc, theta) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lumped body masses [kg] (n,), their CoMs from B [m] (n, 3) and the system CoM from B [m] (3,)."""
    m, r = sc.body_mass_distribution(theta)
    return m, r, (m[:, None] * r).sum(axis=0) / m.sum()


def rate_estimate(sc, theta, mu: float, a: float) -> float:
    """``3 (mu/a^3) dI / (trace(I_sys)/3)`` [rad/s^2] of spacecraft ``sc`` with hinge angles
    ``theta`` [rad] on an orbit of semi-major axis ``a`` [m] (``mu`` [m^3/s^2]).

    ``dI`` is the eigenvalue spread of the point-mass inertia of the lumped body centres
    about the system CoM; ``I_sys`` is the full system inertia about the CoM.
    """
    m, r, c = _bodies_about_com(sc, theta)
    point = sum(mi * (np.dot(ri - c, ri - c) * np.eye(3) - np.outer(ri - c, ri - c)) for mi, ri in zip(m, r))
    ev = np.linalg.eigvalsh(point)
    return float(3.0 * (mu / a**3) * (ev[-1] - ev[0]) / (np.trace(sc.system_inertia_about_com(theta)) / 3.0))


def case_rate_estimate(case, a: float) -> float:
    """:func:`rate_estimate` [rad/s^2] of a case's spacecraft at t = 0 (its initial hinge
    angles, its ``mu``) on an orbit of semi-major axis ``a`` [m]."""
    return rate_estimate(case.spacecraft, case.initial.hinge_theta, case.mu, a)


def torque_history(sc, mu: float, traj) -> tuple[np.ndarray, np.ndarray]:
    """``(bodies_N, own_N)`` [N m], shape (n_samples, 3), N axes, along ``traj`` (a
    :class:`~dyncompare.engines.Trajectory` of ``sc``): the ``bodies`` torque ``sum (r_i - c) x
    m_i g(r_i)`` about the system CoM, and the ``system_inertia`` torque (Basilisk's
    GravityGradientEffector) less it, the gradient acting within each body."""
    tau_N, own_N = [], []
    for k in range(traj.n_samples):
        th = traj.panel_theta[k]
        m, r, c = _bodies_about_com(sc, th)
        BN = mrp_to_dcm(traj.sigma_BN[k])
        r_B = traj.r_CN_N[k] - BN.T @ c
        bodies = gg.bodies_torque_B(mu, r_B, BN, m, r, c)
        system = gg.system_inertia_torque_B(mu, traj.r_CN_N[k], BN, sc.system_inertia_about_com(th))
        tau_N.append(BN.T @ bodies)
        own_N.append(BN.T @ (system - bodies))
    return np.array(tau_N), np.array(own_N)
