"""Hinged chain as a BSM state effector, reference (dense numpy) implementation.

The chain's own equations are formed explicitly (docs/design/chain.md section 2),

    M_thth theta_ddot = -M_th_r rddot_B - M_th_w omega_dot + f_th        (N x N, dense)

solved with numpy, so that ``theta_ddot = A_th rddot_B + B_th omega_dot + c_th``; the
contributions to the hub system follow from the coupling columns ``Q = M_th_r^T`` (linear
momentum per unit joint rate) and ``R = M_th_w^T`` (angular momentum about B per unit joint
rate). The interface is the one of :class:`.effectors.HingedPanelEffector`:
``mass_properties``, ``contributions``, ``derivatives``. The compiled O(N) path is
:mod:`.chain_kernel`; tests compare the two.

State layout of one chain (``2 N`` entries from ``offset``): ``theta_0 .. theta_{N-1}``
(relative angles, root first) then ``theta_dot_0 .. theta_dot_{N-1}``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...attitude import skew
from ...spacecraft.chain import HingedChain


def _cross(a, b) -> np.ndarray:
    """``a x b`` over the last axis (broadcasting); ``np.cross`` without its axis handling."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack(
        [a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2], a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]],
        axis=-1,
    )


@dataclass(frozen=True)
class ChainKinematics:
    """Configuration and B-relative rates of every segment (arrays over segments, root first).

    Attributes
    ----------
    theta, theta_dot : ndarray (N,)
        Relative angles [rad] and rates [rad/s].
    phi_dot : ndarray (N,)
        Absolute (relative to B) angular rates ``phi_dot_i = sum_{j<=i} theta_dot_j`` [rad/s].
    SB : ndarray (N, 3, 3)
        ``[S_i B]``; rows ``s1, s2 (= y_hat), s3``.
    h : ndarray (N, 3)
        Hinge points from B [m].
    r : ndarray (N, 3)
        Segment CoMs from B [m].
    r_prime : ndarray (N, 3)
        B-frame rates of ``r`` [m/s].
    kappa : ndarray (N, 3)
        B-frame accelerations of ``r`` at ``theta_ddot = 0`` (the velocity-product part) [m/s^2].
    P : ndarray (N, N, 3)
        Partial velocities ``P[i, j] = y_hat x (r_i - h_j)`` for ``j <= i``, else 0 [m].
    I_B : ndarray (N, 3, 3)
        Segment inertia about its CoM in B axes [kg m^2].
    """

    theta: np.ndarray
    theta_dot: np.ndarray
    phi_dot: np.ndarray
    SB: np.ndarray
    h: np.ndarray
    r: np.ndarray
    r_prime: np.ndarray
    kappa: np.ndarray
    P: np.ndarray
    I_B: np.ndarray


def chain_kinematics(chain: HingedChain, theta: np.ndarray, theta_dot: np.ndarray) -> ChainKinematics:
    """Positions, B-relative velocities and the velocity-product accelerations of all segments.

    Follows the dtype of ``theta`` / ``theta_dot`` (float64, or ``np.longdouble`` to
    measure round-off)."""
    dtype = np.result_type(theta, theta_dot, np.float64)
    theta = np.asarray(theta, dtype)
    theta_dot = np.asarray(theta_dot, dtype)
    n, d = chain.n_segments, chain.d
    x_hat, y_hat, z_hat = chain.dcm_HB
    phi = np.cumsum(theta)
    cos, sin = np.cos(phi)[:, None], np.sin(phi)[:, None]
    s1 = cos * x_hat - sin * z_hat  # rows of [S_i B] = M2(phi_i) [HB]
    s3 = sin * x_hat + cos * z_hat
    SB = np.stack([s1, np.broadcast_to(y_hat, s1.shape).astype(dtype), s3], axis=1)
    h = chain.r_HB_B + np.vstack([np.zeros((1, 3), dtype), np.cumsum(-2.0 * d * s1[:-1], axis=0)])
    r = h - d * s1
    phi_dot = np.cumsum(theta_dot)
    # r_i' = sum_{l<i} 2 d phi_dot_l s3_l + d phi_dot_i s3_i ;  kappa: same with phi_dot^2 s1
    weights = (np.tril(np.full((n, n), 2.0 * d), -1) + np.diag(np.full(n, d))).astype(dtype)
    r_prime = weights @ (phi_dot[:, None] * s3)
    kappa = weights @ (phi_dot[:, None] ** 2 * s1)
    outboard = np.tril(np.ones((n, n), dtype))  # [i, j] = 1 if segment i is outboard of joint j
    P = _cross(y_hat, r[:, None, :] - h[None, :, :]) * outboard[:, :, None]
    I_S = np.diag(chain.inertia_S).astype(dtype)
    I_B = np.einsum("nki,kl,nlj->nij", SB, I_S, SB)
    return ChainKinematics(theta, theta_dot, phi_dot, SB, h, r, r_prime, kappa, P, I_B)


def solve_dense(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``M^-1 rhs``: LAPACK for float64; Gaussian elimination with partial pivoting in the
    input precision otherwise (``np.longdouble``, used to measure round-off)."""
    if M.dtype == np.float64 and rhs.dtype == np.float64:
        return np.linalg.solve(M, rhs)
    a = np.array(M, copy=True)
    b = np.array(rhs, dtype=a.dtype, copy=True)
    n = a.shape[0]
    for k in range(n):
        piv = k + int(np.argmax(np.abs(a[k:, k])))
        if piv != k:
            a[[k, piv]] = a[[piv, k]]
            b[[k, piv]] = b[[piv, k]]
        f = a[k + 1 :, k] / a[k, k]
        a[k + 1 :, k:] -= np.outer(f, a[k, k:])
        b[k + 1 :] -= np.outer(f, b[k]).reshape(b[k + 1 :].shape)
    x = np.zeros_like(b)
    for k in range(n - 1, -1, -1):
        x[k] = (b[k] - a[k, k + 1 :] @ x[k + 1 :]) / a[k, k]
    return x


class HingedChainEffector:
    """A :class:`~dyncompare.spacecraft.chain.HingedChain` as a BSM state effector (dense).

    Parameters
    ----------
    chain : HingedChain
    offset : int
        Index of ``theta_0`` in the state vector.
    theta0, theta_dot0 : array_like (N,), optional
        Initial joint angles [rad] and rates [rad/s] (default: the chain's own).
    """

    def __init__(self, chain: HingedChain, offset: int, theta0=None, theta_dot0=None):
        self.chain = chain
        self.offset = int(offset)
        self.theta0 = np.asarray(chain.theta0 if theta0 is None else theta0, dtype=float)
        self.theta_dot0 = np.asarray(chain.theta_dot0 if theta_dot0 is None else theta_dot0, dtype=float)
        self.n = chain.n_segments
        self.n_states = 2 * self.n
        self.m = chain.mass
        self.y_hat = chain.hinge_axis_B
        self._cache = None
        self._kin = None

    # ------------------------------------------------------------------ layout
    def state_names(self) -> list[str]:
        nm = self.chain.name
        return [f"theta_{nm}[{i}]" for i in range(self.n)] + [f"theta_dot_{nm}[{i}]" for i in range(self.n)]

    def initial_states(self) -> list[float]:
        return list(self.theta0) + list(self.theta_dot0)

    def split(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(theta, theta_dot)`` of this chain from the full state ``y``."""
        o, n = self.offset, self.n
        return y[o : o + n], y[o + n : o + 2 * n]

    def kinematics(self, y: np.ndarray) -> ChainKinematics:
        """:func:`chain_kinematics` of this chain's states in ``y`` (the last result is
        reused while the states are unchanged: one derivative evaluation asks three times)."""
        states = y[self.offset : self.offset + self.n_states]
        if self._kin is None or self._kin[0].dtype != states.dtype or not np.array_equal(self._kin[0], states):
            self._kin = (states.copy(), chain_kinematics(self.chain, *self.split(y)))
        return self._kin[1]

    # ------------------------------------------------------------------ mass properties
    def mass_properties(self, y, omega):
        """Mass [kg], CoM from B [m], its B-frame rate [m/s], inertia about B [kg m^2] and
        its B-frame rate [kg m^2/s], all segments together."""
        kin = self.kinematics(y)
        m, ch = self.m, self.chain
        m_tot = self.n * m
        r_c = kin.r.sum(axis=0) * m / m_tot
        r_c_prime = kin.r_prime.sum(axis=0) * m / m_tot
        is1, _, is3 = ch.inertia_S
        s1, s3 = kin.SB[:, 0], kin.SB[:, 2]
        eye = np.eye(3)
        # sum_i [S_i B]^T I_S [S_i B] + m r~ r~^T, with r~ r~^T = |r|^2 I - r r^T
        inertia = kin.I_B.sum(axis=0) + m * (np.sum(kin.r * kin.r) * eye - kin.r.T @ kin.r)
        # I_i' = phi_dot_i (Is3 - Is1)(s1 s3^T + s3 s1^T);  r'~ r~ + r~ r'~ = r' r^T + r r'^T - 2 (r'.r) I
        s13 = (kin.phi_dot[:, None] * s1).T @ s3
        rpr = kin.r_prime.T @ kin.r
        inertia_prime = (is3 - is1) * (s13 + s13.T) - m * (rpr + rpr.T - 2.0 * np.trace(rpr) * eye)
        return m_tot, r_c, r_c_prime, inertia, inertia_prime

    # ------------------------------------------------------------------ chain equations
    def theta_equations(self, y, omega, g_B, kin: ChainKinematics | None = None):
        """The chain's equations ``M_thth theta_ddot = -M_th_r rddot_B - M_th_w omega_dot + f_th``.

        Parameters
        ----------
        y : ndarray
            Full state.
        omega : ndarray (3,)
            Hub rate [rad/s], B.
        g_B : ndarray (3,)
            Gravity [m/s^2] in B (uniform; the same one the hub uses).

        Returns
        -------
        M_thth : ndarray (N, N)
            Joint-space mass matrix [kg m^2].
        M_th_r : ndarray (N, 3)
            Coupling to ``rddot_B`` [kg m].
        M_th_w : ndarray (N, 3)
            Coupling to ``omega_dot`` [kg m^2].
        f_th : ndarray (N,)
            Spring, damper, gravity and velocity-product torques [N m].
        """
        kin = self.kinematics(y) if kin is None else kin
        n, m, y_hat = self.n, self.m, self.y_hat
        P = kin.P  # (i, j, 3), zero for j > i
        outboard = np.tril(np.ones((n, n), kin.r.dtype))  # [i, j] = 1 if segment i is outboard of joint j
        omega_i = omega + kin.phi_dot[:, None] * y_hat
        I_y = kin.I_B @ y_hat  # (N, 3)
        # velocity-product and gravity accelerations of every CoM, and rate terms of every body
        a0 = (
            _cross(omega, _cross(omega, kin.r))
            + 2.0 * _cross(omega, kin.r_prime)
            + kin.kappa
            - g_B
        )
        rot0 = kin.phi_dot[:, None] * (kin.I_B @ _cross(omega, y_hat)) + _cross(omega_i, np.einsum("nij,nj->ni", kin.I_B, omega_i))
        yIy = I_y @ y_hat
        M = m * np.einsum("ijk,ilk->jl", P, P) + np.einsum("i,ij,il->jl", yIy, outboard, outboard)
        M_r = m * P.sum(axis=0)
        M_w = m * _cross(kin.r[:, None, :], P).sum(axis=0) + outboard.T @ I_y
        f = (
            -self.chain.k * kin.theta
            - self.chain.c * kin.theta_dot
            - m * np.einsum("ijk,ik->j", P, a0)
            - outboard.T @ (rot0 @ y_hat)
        )
        return M, M_r, M_w, f

    def back_substitution(self, y, omega, g_B, kin: ChainKinematics | None = None):
        """``(A_th, B_th, c_th)`` with ``theta_ddot = A_th rddot_B + B_th omega_dot + c_th``:
        shapes (N, 3), (N, 3), (N,), from a dense solve of :meth:`theta_equations`."""
        M, M_r, M_w, f = self.theta_equations(y, omega, g_B, kin)
        sol = solve_dense(M, np.column_stack([-M_r, -M_w, f]))
        return sol[:, 0:3], sol[:, 3:6], sol[:, 6]

    # ------------------------------------------------------------------ hub system
    def contributions(self, y, sigma, omega, g_N, BN):
        """``[A_j], [B_j], [C_j], [D_j], v_tr_j, v_rot_j`` of the whole chain (docs/design/chain.md 3)."""
        g_B = BN @ g_N
        kin = self.kinematics(y)
        M, M_r, M_w, f = self.theta_equations(y, omega, g_B, kin)
        sol = solve_dense(M, np.column_stack([-M_r, -M_w, f]))
        A_th, B_th, c_th = sol[:, 0:3], sol[:, 3:6], sol[:, 6]
        Q = M_r.T  # (3, N): linear momentum per unit joint rate
        R = M_w.T  # (3, N): angular momentum about B per unit joint rate
        m = self.m
        A = Q @ A_th
        B = Q @ B_th
        C = R @ A_th
        D = R @ B_th
        v_tr = -(Q @ c_th + m * kin.kappa.sum(axis=0))
        # d'/dt (R theta_dot) at theta_ddot = 0: sum_i phi_dot_i^2 y x I_i y + m r_i x kappa_i
        I_y = kin.I_B @ self.y_hat
        R_prime_thd = (kin.phi_dot**2) @ _cross(self.y_hat, I_y) + m * _cross(kin.r, kin.kappa).sum(axis=0)
        v_rot = -(R @ c_th + R_prime_thd + _cross(omega, R @ kin.theta_dot))
        self._cache = (A_th, B_th, c_th)
        return A, B, C, D, v_tr, v_rot

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        """Back-substitution: ``theta' = theta_dot``, ``theta_dot' = A_th rddot_B + B_th omega_dot + c_th``
        (uses the blocks of the last :meth:`contributions` call)."""
        A_th, B_th, c_th = self._cache
        o, n = self.offset, self.n
        ydot[o : o + n] = y[o + n : o + 2 * n]
        ydot[o + n : o + 2 * n] = A_th @ rddot_B + B_th @ omega_dot + c_th

    # ------------------------------------------------------------------ diagnostics
    def momentum_and_energy(self, y, omega):
        """Angular momentum about B [kg m^2/s] (B components, velocities relative to the point B)
        and kinetic + spring energy [J] of the chain (:doc:`equations </book/equations>` for one body)."""
        kin = self.kinematics(y)
        H = np.zeros(3)
        E = 0.5 * self.chain.k * float(kin.theta @ kin.theta)
        for i in range(self.n):
            omega_i = omega + kin.phi_dot[i] * self.y_hat
            r_dot = kin.r_prime[i] + _cross(omega, kin.r[i])
            H += kin.I_B[i] @ omega_i + self.m * _cross(kin.r[i], r_dot)
            E += 0.5 * omega_i @ kin.I_B[i] @ omega_i + 0.5 * self.m * r_dot @ r_dot
        return H, E
