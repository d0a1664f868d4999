"""Gravity-gradient torque on the BSM hub (the case option ``bsm_gravity_gradient``).

The BSM applies gravity as one uniform field at the system CoM, so gravity exerts no torque
about the CoM. Two torques can be added to the hub's rotational row ``v_rot`` (a couple:
the same about B as about C):

``bodies``
    ``sum_i (r_i - c) x m_i g(r_i)`` over the lumped bodies (hub CoM, panel CoMs, every
    chain segment's CoM; the balanced wheels carry no mass): what a per-body force model resolves (MuJoCo's
    ``xfrc_applied`` at every body CoM), i.e. the point-mass part of the gradient, and not
    the gradient acting within one body. Formed as ``sum_i (r_i - c) x m_i [BN] (g(r_i) -
    g(r_C))`` (the same value, since ``sum_i m_i (r_i - c) = 0``, without the cancellation
    of terms of size ``m g |r_i - c|``).
``system_inertia``
    Basilisk's ``GravityGradientEffector``: ``3 mu / |r_C|^3 (r_hat x [I_C] r_hat)`` with
    ``r_hat = [BN] r_C / |r_C|`` and ``[I_C] = [I_B] - m c~ c~^T`` the system inertia about
    the CoM at the current configuration (every body's own inertia included).

Each torque exists twice: numpy functions for the reference path and an inlined numba
helper (:func:`add_torque`) for the compiled kernel, with the same operations in the same
order.
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import jit
from ...orbits.gravity import point_mass_acceleration
from .chain_kernel import C_MASS, C_N, W_R
from .layout import HUB_MASS, HUB_MU, HUB_R_BC, P_D, P_DCM, P_MASS, P_R_H, Y_EFFECTORS, Y_R

#: option value -> mode code of the compiled kernel (``flags[FLAG_GG_MODE]``)
MODES = {"none": 0.0, "bodies": 1.0, "system_inertia": 2.0}

_g = point_mass_acceleration.py_func


def inertia_about_com(inertia_B: np.ndarray, m: float, c_B: np.ndarray) -> np.ndarray:
    """System inertia about the CoM [kg m^2] from the inertia about B: ``[I_B] - m c~ c~^T``
    (``c~ c~^T = |c|^2 I - c c^T``), B axes."""
    c = np.asarray(c_B, float)
    return inertia_B - m * (float(c @ c) * np.eye(3) - np.outer(c, c))


def bodies_torque_B(mu: float, r_BN_N: np.ndarray, BN: np.ndarray, masses, points_B, c_B: np.ndarray) -> np.ndarray:
    """``sum_i (r_i - c) x m_i [BN] (g(r_i) - g(r_C))`` [N m], B axes.

    Parameters
    ----------
    mu : float
        [m^3/s^2].
    r_BN_N : ndarray (3,)
        Hub origin, inertial [m].
    BN : ndarray (3, 3)
        ``[BN]``.
    masses : sequence of float
        Body masses [kg].
    points_B : sequence of ndarray (3,)
        Body CoMs from B [m], B axes.
    c_B : ndarray (3,)
        System CoM from B [m] (``sum m_i r_i / sum m_i``).
    """
    NB = BN.T
    r_C = r_BN_N + NB @ c_B
    gC = np.array(_g(mu, r_C[0], r_C[1], r_C[2]))
    tau = np.zeros(3)
    for m_i, r_i in zip(masses, points_B):
        d = np.asarray(r_i, float) - c_B
        R = r_BN_N + NB @ np.asarray(r_i, float)
        dg_B = BN @ (np.array(_g(mu, R[0], R[1], R[2])) - gC)
        tau += np.cross(d, m_i * dg_B)
    return tau


def system_inertia_torque_B(mu: float, r_CN_N: np.ndarray, BN: np.ndarray, inertia_C_B: np.ndarray) -> np.ndarray:
    """Basilisk's ``GravityGradientEffector`` torque ``3 mu / r^3 (r_hat x [I_C] r_hat)`` [N m], B axes.

    Parameters
    ----------
    mu : float
        [m^3/s^2].
    r_CN_N : ndarray (3,)
        System CoM, inertial [m].
    BN : ndarray (3, 3)
    inertia_C_B : ndarray (3, 3)
        System inertia about the CoM, B axes [kg m^2].
    """
    r = math.sqrt(r_CN_N[0] * r_CN_N[0] + r_CN_N[1] * r_CN_N[1] + r_CN_N[2] * r_CN_N[2])
    r_hat = BN @ (r_CN_N / r)
    k = 3.0 * mu / r / r / r
    return np.cross(r_hat, k * (inertia_C_B @ r_hat))


# ---------------------------------------------------------------------- compiled helper
@jit(inline="always")
def _body_term(mu, y, BN, cx, cy, cz, gCx, gCy, gCz, m_i, px, py, pz, v_rot):
    """Add ``(r_i - c) x m_i [BN] (g(r_i) - g_C)`` for one body at ``p`` (B, from B) to ``v_rot``."""
    Rx = y[Y_R] + (BN[0, 0] * px + BN[1, 0] * py + BN[2, 0] * pz)
    Ry = y[Y_R + 1] + (BN[0, 1] * px + BN[1, 1] * py + BN[2, 1] * pz)
    Rz = y[Y_R + 2] + (BN[0, 2] * px + BN[1, 2] * py + BN[2, 2] * pz)
    gx, gy, gz = point_mass_acceleration(mu, Rx, Ry, Rz)
    ex, ey, ez = gx - gCx, gy - gCy, gz - gCz
    fx = m_i * (BN[0, 0] * ex + BN[0, 1] * ey + BN[0, 2] * ez)
    fy = m_i * (BN[1, 0] * ex + BN[1, 1] * ey + BN[1, 2] * ez)
    fz = m_i * (BN[2, 0] * ex + BN[2, 1] * ey + BN[2, 2] * ez)
    dx, dy, dz = px - cx, py - cy, pz - cz
    v_rot[0] += dy * fz - dz * fy
    v_rot[1] += dz * fx - dx * fz
    v_rot[2] += dx * fy - dy * fx


@jit(inline="always")
def _central_row(inertia, i, m, cc, cx, cy, cz, ci, hx, hy, hz):
    """Row ``i`` of ``[I_C] h`` with ``[I_C] = [I_B] - m (|c|^2 I - c c^T)`` (``ci = c[i]``)."""
    i0 = inertia[i, 0] - m * ((cc if i == 0 else 0.0) - ci * cx)
    i1 = inertia[i, 1] - m * ((cc if i == 1 else 0.0) - ci * cy)
    i2 = inertia[i, 2] - m * ((cc if i == 2 else 0.0) - ci * cz)
    return 0.0 + i0 * hx + i1 * hy + i2 * hz


@jit(inline="always")
def add_torque(mode, y, hub, panels, n_w, chains, chain_work, BN, c, inertia, m, v_rot):
    """Add the gravity-gradient torque of ``mode`` (1: bodies, 2: system inertia) to ``v_rot``.

    ``y`` is the BSM state (hub origin in ``y[0:3]``, panel angles after the ``n_w`` wheel
    speeds), ``hub``, ``panels``, ``chains`` the packed model of :mod:`.kernel` and
    ``chain_work`` its chain kinematics of this evaluation (segment CoMs in column ``W_R``),
    ``BN`` the stage's ``[BN]``, ``c`` the system CoM from B, ``inertia`` the system inertia
    about B, ``m`` the system mass.
    """
    mu = hub[HUB_MU]
    if mu == 0.0:
        return
    cx, cy, cz = c[0], c[1], c[2]
    rCx = y[Y_R] + (BN[0, 0] * cx + BN[1, 0] * cy + BN[2, 0] * cz)
    rCy = y[Y_R + 1] + (BN[0, 1] * cx + BN[1, 1] * cy + BN[2, 1] * cz)
    rCz = y[Y_R + 2] + (BN[0, 2] * cx + BN[1, 2] * cy + BN[2, 2] * cz)
    if mode == 1.0:
        gCx, gCy, gCz = point_mass_acceleration(mu, rCx, rCy, rCz)
        _body_term(mu, y, BN, cx, cy, cz, gCx, gCy, gCz, hub[HUB_MASS], hub[HUB_R_BC], hub[HUB_R_BC + 1],
                   hub[HUB_R_BC + 2], v_rot)
        for k in range(panels.shape[0]):
            p = panels[k]
            theta = y[Y_EFFECTORS + n_w + 2 * k]
            ct = math.cos(theta)
            st = math.sin(theta)
            d = p[P_D]
            # s1 = first row of [SB] = cos(theta) [HB] row 0 - sin(theta) [HB] row 2
            px = p[P_R_H] - d * (ct * p[P_DCM] - st * p[P_DCM + 6])
            py = p[P_R_H + 1] - d * (ct * p[P_DCM + 1] - st * p[P_DCM + 7])
            pz = p[P_R_H + 2] - d * (ct * p[P_DCM + 2] - st * p[P_DCM + 8])
            _body_term(mu, y, BN, cx, cy, cz, gCx, gCy, gCz, p[P_MASS], px, py, pz, v_rot)
        for k in range(chains.shape[0]):
            work = chain_work[k]
            m_seg = chains[k, C_MASS]
            for i in range(int(chains[k, C_N])):
                _body_term(mu, y, BN, cx, cy, cz, gCx, gCy, gCz, m_seg, work[i, W_R], work[i, W_R + 1],
                           work[i, W_R + 2], v_rot)
        return
    r = math.sqrt(rCx * rCx + rCy * rCy + rCz * rCz)
    ux, uy, uz = rCx / r, rCy / r, rCz / r
    hx = BN[0, 0] * ux + BN[0, 1] * uy + BN[0, 2] * uz
    hy = BN[1, 0] * ux + BN[1, 1] * uy + BN[1, 2] * uz
    hz = BN[2, 0] * ux + BN[2, 1] * uy + BN[2, 2] * uz
    cc = cx * cx + cy * cy + cz * cz
    k3 = 3.0 * mu / r / r / r
    ih0 = k3 * _central_row(inertia, 0, m, cc, cx, cy, cz, cx, hx, hy, hz)
    ih1 = k3 * _central_row(inertia, 1, m, cc, cx, cy, cz, cy, hx, hy, hz)
    ih2 = k3 * _central_row(inertia, 2, m, cc, cx, cy, cz, cz, hx, hy, hz)
    v_rot[0] += hy * ih2 - hz * ih1
    v_rot[1] += hz * ih0 - hx * ih2
    v_rot[2] += hx * ih1 - hy * ih0
