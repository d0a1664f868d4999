"""Conservation diagnostics of a trajectory, the same formulas for every engine.

Everything is computed from a :class:`~dyncompare.engines.Trajectory` (system CoM state,
hub attitude and rate, wheel speeds, hinge angles and rates) and the case's spacecraft
description, so the BSM, the MuJoCo engine and Basilisk's two engines are judged by one
definition. Each engine's own mass model is used: the BSM's balanced wheels carry no mass
(their tensors are part of the locked hub), MuJoCo's wheel bodies carry theirs.

Bodies: the hub (core inertia about its CoM, angular velocity omega), each wheel (full
tensor at the hub origin, angular velocity ``omega + Omega g``), each panel (CoM at
``r_HB - d s1``, B-frame velocity ``d theta_dot s3``, angular velocity
``omega + theta_dot s2``). With ``c`` the system CoM and ``rho_i`` each body CoM relative
to it:

* ``H_C = sum_i I_i w_i + m_i rho_i x rho_i_dot`` (about the system CoM, then in N axes);
* ``H_N = M r_C x v_C + H_C`` (about the inertial origin);
* rotational energy ``sum_i w_i . I_i w_i / 2 + m_i |rho_i_dot|^2 / 2`` (everything but the
  CoM translation), elastic energy ``sum_p k theta^2 / 2``;
* orbital energy ``M |v_C|^2 / 2 - mu M / |r_C|`` (the system as a point mass at its CoM;
  MuJoCo's per-body gravity adds a gravity-gradient potential of relative order
  ``(d / r)^2`` that this definition leaves out);
* total energy = orbital + rotational + elastic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .attitude import mrp_to_dcm
from .spacecraft import panel_dcm_SB

#: engines whose wheels are bodies with mass (else balanced, massless wheels)
MASSIVE_WHEEL_ENGINES = ("mujoco", "basilisk_mjscene")


@dataclass
class Diagnostics:
    """Per-sample conservation quantities of one trajectory.

    Attributes
    ----------
    t_s : ndarray (N,)
        [s].
    total_energy_J, orbital_energy_J, rotational_energy_J, elastic_energy_J : ndarray (N,)
        [J].
    H_C_N : ndarray (N, 3)
        Angular momentum about the system CoM, N axes [kg m^2/s].
    H_N : ndarray (N, 3)
        Angular momentum about the inertial origin, N axes [kg m^2/s].
    """

    t_s: np.ndarray
    total_energy_J: np.ndarray
    orbital_energy_J: np.ndarray
    rotational_energy_J: np.ndarray
    elastic_energy_J: np.ndarray
    H_C_N: np.ndarray
    H_N: np.ndarray

    def drift(self, name: str) -> float:
        """``max |q - q0| / |q0|`` of a quantity (norm for vectors) [-]."""
        q = np.asarray(getattr(self, name), float)
        if q.ndim == 1:
            return float(np.max(np.abs(q - q[0])) / abs(q[0]))
        return float(np.max(np.linalg.norm(q - q[0], axis=1)) / np.linalg.norm(q[0]))


def _bodies(sc, omega, wheel_speeds, theta, theta_dot, wheel_mass: bool):
    """``(m, p_B, p_prime_B, I_B, w_B)`` per body at one sample."""
    out = [(sc.hub.mass, sc.hub.r_BcB_B, np.zeros(3), sc.core_inertia, omega)]
    for w, Om in zip(sc.wheels, wheel_speeds):
        out.append((w.mass if wheel_mass else 0.0, np.zeros(3), np.zeros(3), w.inertia_B, omega + Om * w.spin_axis_B))
    for p, th, thd in zip(sc.panels, theta, theta_dot):
        SB = panel_dcm_SB(th, p.dcm_HB)
        out.append((p.mass, p.r_HB_B - p.d * SB[0], p.d * thd * SB[2], SB.T @ np.diag(p.inertia_S) @ SB,
                    omega + thd * SB[1]))
    return out


def diagnostics(case, traj) -> Diagnostics:
    """:class:`Diagnostics` of ``traj`` (any engine) for the spacecraft of ``case``.

    Raises
    ------
    ValueError
        For a trajectory without attitude (a point mass: use the specific orbital energy,
        :func:`dyncompare.metrics.energy_drift`).
    """
    if traj.sigma_BN is None:
        raise ValueError(f"{traj.engine}: a trajectory without attitude has no rotational diagnostics")
    sc, mu = case.spacecraft, case.mu
    wheel_mass = traj.engine in MASSIVE_WHEEL_ENGINES
    n = traj.n_samples
    E_orb, E_rot, E_el = np.empty(n), np.empty(n), np.empty(n)
    H_C, H_N = np.empty((n, 3)), np.empty((n, 3))
    masses = [sc.hub.mass] + [w.mass if wheel_mass else 0.0 for w in sc.wheels] + [p.mass for p in sc.panels]
    M = float(sum(masses))
    for k in range(n):
        omega = traj.omega_BN_B[k]
        th = traj.panel_theta[k] if traj.panel_theta.size else ()
        thd = traj.panel_theta_dot[k] if traj.panel_theta_dot.size else ()
        ws = traj.wheel_speeds[k] if traj.wheel_speeds.size else ()
        bodies = _bodies(sc, omega, ws, th, thd, wheel_mass)
        c = sum(m * p for m, p, _, _, _ in bodies) / M
        cp = sum(m * pp for m, _, pp, _, _ in bodies) / M
        h = np.zeros(3)
        e = 0.0
        for m, p, pp, inertia, w in bodies:
            rho = p - c
            rho_dot = (pp - cp) + np.cross(omega, rho)
            h += inertia @ w + m * np.cross(rho, rho_dot)
            e += 0.5 * w @ inertia @ w + 0.5 * m * rho_dot @ rho_dot
        NB = mrp_to_dcm(traj.sigma_BN[k]).T
        H_C[k] = NB @ h
        r, v = traj.r_CN_N[k], traj.v_CN_N[k]
        H_N[k] = M * np.cross(r, v) + H_C[k]
        E_rot[k] = e
        E_el[k] = sum(0.5 * p.k * t**2 for p, t in zip(sc.panels, th))
        E_orb[k] = 0.5 * M * (v @ v) - (mu * M / np.linalg.norm(r) if mu > 0 else 0.0)
    return Diagnostics(np.asarray(traj.t_s, float), E_orb + E_rot + E_el, E_orb, E_rot, E_el, H_C, H_N)
