"""State effectors of the back-substitution engine, reference (numpy) implementation.

Each effector owns a slice of the state vector and implements the three parts of the
back-substitution method (:doc:`equations </book/equations>`):

1. ``mass_properties``: its mass, CoM, inertia about B and their B-frame rates;
2. ``contributions``: its blocks ``[A_j], [B_j], [C_j], [D_j], v_tr_j, v_rot_j`` after
   eliminating its own second derivative (written as an affine function of the hub
   accelerations);
3. ``derivatives``: once the hub accelerations are solved, its own state derivatives
   by back-substitution.
"""

from __future__ import annotations

import numpy as np

from ...attitude import skew
from ...spacecraft import HingedPanel, ReactionWheel, panel_dcm_SB

_Z33 = np.zeros((3, 3))
_Z3 = np.zeros(3)


def sum_mass_properties(effectors, y: np.ndarray, m: float, mc: np.ndarray, inertia: np.ndarray):
    """The hub's mass properties plus every effector's ``mass_properties`` (in order).

    Parameters
    ----------
    effectors : sequence
        Objects with ``mass_properties(y, omega)`` (this module's and the variable-mass ones).
    y : ndarray (n,)
        State (``omega_BN_B`` at ``y[9:12]``).
    m : float
        Hub mass [kg].
    mc : ndarray (3,)
        Hub mass times its CoM from B [kg m], B axes.
    inertia : ndarray (3, 3)
        Hub inertia about B [kg m^2] (not modified when there are effectors; returned as given
        when there are none).

    Returns
    -------
    tuple
        System mass [kg], ``sum m_j r_j`` [kg m], ``sum m_j r'_j`` [kg m/s], inertia about B
        [kg m^2] and the effectors' inertia rate [kg m^2/s], all B axes.
    """
    omega = y[9:12]
    mc_prime = np.zeros(3)
    inertia_prime = np.zeros((3, 3))
    for e in effectors:
        m_j, r_j, r_prime_j, I_j, I_prime_j = e.mass_properties(y, omega)
        m += m_j
        mc = mc + m_j * r_j
        mc_prime = mc_prime + m_j * r_prime_j
        inertia = inertia + I_j
        inertia_prime = inertia_prime + I_prime_j
    return m, mc, mc_prime, inertia, inertia_prime


def add_contributions(effectors, y: np.ndarray, sigma: np.ndarray, omega: np.ndarray, g_N: np.ndarray,
                      BN: np.ndarray, blocks: tuple) -> None:
    """Add every effector's ``contributions(y, sigma, omega, g_N, BN)`` (in order) into ``blocks``.

    Parameters
    ----------
    effectors : sequence
        Objects with ``contributions`` (this module's and the variable-mass ones).
    y, sigma, omega, g_N, BN
        State, hub MRP, hub rate [rad/s] (B), gravity at the system CoM [m/s^2] (N), ``[BN]``.
    blocks : tuple of ndarray
        ``(A, B, C, D, v_tr, v_rot)``, (3, 3) and (3,), accumulated in place (their units those
        of the hub equations, :doc:`equations </book/equations>`).
    """
    A, B, C, D, v_tr, v_rot = blocks
    for e in effectors:
        A_j, B_j, C_j, D_j, v_tr_j, v_rot_j = e.contributions(y, sigma, omega, g_N, BN)
        A += A_j
        B += B_j
        C += C_j
        D += D_j
        v_tr += v_tr_j
        v_rot += v_rot_j


class ReactionWheelEffector:
    """Balanced reaction wheel: state ``Omega`` (speed relative to B about ``g_hat``).

    No mass properties (the hub inertia already contains the locked wheel tensor).
    """

    n_states = 1

    def __init__(self, wheel: ReactionWheel, offset: int, omega0: float = 0.0):
        self.wheel = wheel
        self.offset = offset
        self.g_hat = wheel.spin_axis_B
        self.js = wheel.js
        self.omega0 = float(omega0)
        #: motor torque held over the current step [N m] (set by the engine's pre-step)
        self.u = 0.0

    def state_names(self) -> list[str]:
        return [f"Omega_{self.wheel.name}"]

    def initial_states(self) -> list[float]:
        return [self.omega0]

    def mass_properties(self, y, omega):
        return 0.0, _Z3, _Z3, _Z33, _Z33

    def contributions(self, y, sigma, omega, g_N, BN):
        Omega = y[self.offset]
        g = self.g_hat
        D = -self.js * np.outer(g, g)
        v_rot = -g * self.u - self.js * Omega * np.cross(omega, g)
        return _Z33, _Z33, _Z33, D, _Z3, v_rot

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        ydot[self.offset] = self.u / self.js - self.g_hat @ omega_dot


class HingedPanelEffector:
    """Hinged rigid body on a spring-damper hinge: states ``theta``, ``theta_dot``."""

    n_states = 2

    def __init__(self, panel: HingedPanel, offset: int, theta0: float = 0.0, theta_dot0: float = 0.0):
        self.panel = panel
        self.offset = offset
        self.theta0 = float(theta0)
        self.theta_dot0 = float(theta_dot0)
        #: hinge motor torque held over the current step [N m] (set by the engine's pre-step)
        self.u = 0.0
        self.m = panel.mass
        self.I_S = np.diag(panel.inertia_S)
        self.Is1, self.Is2, self.Is3 = panel.inertia_S
        self.d = panel.d
        self.k = panel.k
        self.c = panel.c
        self.r_H = panel.r_HB_B
        self.HB = panel.dcm_HB
        self.I_hinge = self.Is2 + self.m * self.d**2
        self._cache = None

    def state_names(self) -> list[str]:
        return [f"theta_{self.panel.name}", f"theta_dot_{self.panel.name}"]

    def initial_states(self) -> list[float]:
        return [self.theta0, self.theta_dot0]

    def _frames(self, y):
        theta, theta_dot = y[self.offset], y[self.offset + 1]
        SB = panel_dcm_SB(theta, self.HB)
        s1, s2, s3 = SB[0], SB[1], SB[2]
        r_S = self.r_H - self.d * s1
        return theta, theta_dot, SB, s1, s2, s3, r_S

    def mass_properties(self, y, omega):
        theta, theta_dot, SB, s1, s2, s3, r_S = self._frames(y)
        m = self.m
        r_S_prime = self.d * theta_dot * s3
        rt = skew(r_S)
        rpt = skew(r_S_prime)
        I_j = SB.T @ self.I_S @ SB + m * rt @ rt.T
        I_prime = theta_dot * (self.Is3 - self.Is1) * (np.outer(s1, s3) + np.outer(s3, s1)) - m * (rpt @ rt + rt @ rpt)
        return m, r_S, r_S_prime, I_j, I_prime

    def contributions(self, y, sigma, omega, g_N, BN):
        theta, theta_dot, SB, s1, s2, s3, r_S = self._frames(y)
        m, d, Ih = self.m, self.d, self.I_hinge
        g_B = BN @ g_N
        w_s1 = s1 @ omega
        w_s3 = s3 @ omega
        a_theta = -(m * d / Ih) * s3
        b_theta = -s2 - (m * d / Ih) * np.cross(self.r_H, s3)
        rhs = (
            -self.k * theta
            - self.c * theta_dot
            + (self.Is3 - self.Is1 + m * d * d) * w_s3 * w_s1
            - m * d * (s3 @ np.cross(omega, np.cross(omega, self.r_H)))
            + s2 @ np.cross(-d * s1, m * g_B)
        )
        if self.u != 0.0:
            rhs += self.u
        c_theta = rhs / Ih
        f = self.Is2 * s2 + m * d * np.cross(r_S, s3)
        A = m * d * np.outer(s3, a_theta)
        B = m * d * np.outer(s3, b_theta)
        v_tr = -m * d * (theta_dot**2 * s1 + c_theta * s3)
        C = np.outer(f, a_theta)
        D = np.outer(f, b_theta)
        v_rot = -(c_theta * f + theta_dot * np.cross(omega, f) + m * d * theta_dot**2 * np.cross(r_S, s1))
        self._cache = (a_theta, b_theta, c_theta)
        return A, B, C, D, v_tr, v_rot

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        a_theta, b_theta, c_theta = self._cache
        ydot[self.offset] = y[self.offset + 1]
        ydot[self.offset + 1] = a_theta @ rddot_B + b_theta @ omega_dot + c_theta
