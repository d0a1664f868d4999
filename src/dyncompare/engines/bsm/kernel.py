"""Compiled (numba) back-substitution kernel: the fast path of :mod:`dyncompare.engines.bsm.engine`.

The model is packed into float64 arrays (:func:`pack`):

* ``hub``: ``[m_h, r_BcB_B (3), I_hub about B (9, row-major), tau_B (3), mu]``
* ``wheels``: one row per wheel ``[g_hat (3), js, u]``
* ``panels``: one row per panel ``[m, Is1, Is2, Is3, d, k, c, r_HB_B (3), dcm_HB (9)]``
* ``mats``, ``vecs``, ``pan``: scratch (3x3 matrices, 3-vectors, per-panel
  ``a_theta (3), b_theta (3), c_theta``), so an evaluation allocates nothing;
* ``inp``: the inputs held over the current step ``[wheel torques (n_w), hinge torques
  (n_p), force (3), torque_B (3)]``, latched by :func:`pre_step` from the schedule
  ``in_t`` (K,), ``in_v`` (K, n_w + n_p + 6); ``flags = [has_force, force_in_N,
  gravity-gradient mode]`` (the mode of :data:`.gravity_gradient.MODES`);
* ``chains``: one row per hinged chain, :func:`.chain_kernel.pack_chain`'s parameters
  followed by the state offset of its ``theta_0``; ``chain_work`` (n_chains, N_max,
  ``WORK_COLS``) its scratch (the O(N) recursion of :mod:`.chain_kernel`).

The arithmetic follows the reference path term by term (same formulas, same explicit
3x3 inverses); only the summation order inside small products may differ, so the two
paths agree to round-off (tests compare them).
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import jit
from ...orbits.gravity import point_mass_acceleration
from . import chain_kernel as ck
from . import gravity_gradient

HUB_SIZE = 17
WHEEL_SIZE = 5
PANEL_SIZE = 19


def pack(engine) -> tuple:
    """Pack a :class:`~dyncompare.engines.bsm.engine.BsmEngine` into kernel arrays."""
    hub = np.zeros(HUB_SIZE)
    hub[0] = engine.m_hub
    hub[1:4] = engine.r_hub
    hub[4:13] = engine.I_hub.ravel()
    hub[16] = engine.mu
    sc = engine.spacecraft
    wheels = np.zeros((len(sc.wheels), WHEEL_SIZE))
    for i, w in enumerate(sc.wheels):
        wheels[i, 0:3] = w.spin_axis_B
        wheels[i, 3] = w.js
    panels = np.zeros((len(sc.panels), PANEL_SIZE))
    for i, p in enumerate(sc.panels):
        panels[i, 0] = p.mass
        panels[i, 1:4] = p.inertia_S
        panels[i, 4] = p.d
        panels[i, 5] = p.k
        panels[i, 6] = p.c
        panels[i, 7:10] = p.r_HB_B
        panels[i, 10:19] = p.dcm_HB.ravel()
    mats = np.zeros((12, 3, 3))
    vecs = np.zeros((16, 3))
    pan = np.zeros((max(len(sc.panels), 1), 7))
    inp = engine.input_values[0].copy()
    flags = np.array([float(engine.has_force), float(engine.force_frame_N),
                      gravity_gradient.MODES[engine.case.options.bsm_gravity_gradient]])
    chains, chain_work = pack_chains(sc.chains, engine.chain_offsets)
    return (hub, wheels, panels, mats, vecs, pan, inp, engine.input_times.copy(), engine.input_values.copy(), flags,
            chains, chain_work)


def pack_chains(chains, offsets) -> tuple[np.ndarray, np.ndarray]:
    """``(chains, chain_work)``: one row ``[pack_chain params (CHAIN_SIZE), offset]`` per chain
    and the scratch (n_chains or 1, N_max, WORK_COLS); empty rows when there are none."""
    rows = np.zeros((len(chains), ck.CHAIN_SIZE + 1))
    n_max = 1
    for i, (ch, off) in enumerate(zip(chains, offsets, strict=True)):
        rows[i, : ck.CHAIN_SIZE] = ck.pack_chain(ch)[0]
        rows[i, ck.CHAIN_SIZE] = off
        n_max = max(n_max, ch.n_segments)
    return rows, np.zeros((max(len(chains), 1), n_max, ck.WORK_COLS))


# ---------------------------------------------------------------------- 3-vector helpers
@jit(inline="always")
def _cross(a, b, out):
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    out[0] = x
    out[1] = y
    out[2] = z


@jit(inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit(inline="always")
def _matvec(M, v, out):
    x = M[0, 0] * v[0] + M[0, 1] * v[1] + M[0, 2] * v[2]
    y = M[1, 0] * v[0] + M[1, 1] * v[1] + M[1, 2] * v[2]
    z = M[2, 0] * v[0] + M[2, 1] * v[1] + M[2, 2] * v[2]
    out[0] = x
    out[1] = y
    out[2] = z


@jit(inline="always")
def _matTvec(M, v, out):
    x = M[0, 0] * v[0] + M[1, 0] * v[1] + M[2, 0] * v[2]
    y = M[0, 1] * v[0] + M[1, 1] * v[1] + M[2, 1] * v[2]
    z = M[0, 2] * v[0] + M[1, 2] * v[1] + M[2, 2] * v[2]
    out[0] = x
    out[1] = y
    out[2] = z


@jit(inline="always")
def _matmul(A, B, out):
    for i in range(3):
        a0 = A[i, 0]
        a1 = A[i, 1]
        a2 = A[i, 2]
        for j in range(3):
            out[i, j] = a0 * B[0, j] + a1 * B[1, j] + a2 * B[2, j]


@jit(inline="always")
def _inv3(M, out):
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    inv_det = 1.0 / det
    out[0, 0] = c00 * inv_det
    out[1, 0] = c01 * inv_det
    out[2, 0] = c02 * inv_det
    out[0, 1] = (M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2]) * inv_det
    out[1, 1] = (M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]) * inv_det
    out[2, 1] = (M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]) * inv_det
    out[0, 2] = (M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]) * inv_det
    out[1, 2] = (M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]) * inv_det
    out[2, 2] = (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]) * inv_det


@jit(inline="always")
def _mrp_to_dcm(s, out):
    """[BN] of an MRP (physics.md section 1)."""
    s1, s2, s3 = s[0], s[1], s[2]
    q = s1 * s1 + s2 * s2 + s3 * s3
    den = (1.0 + q) * (1.0 + q)
    a = 4.0 * (1.0 - q)
    # 8 s~^2 = 8 (s s^T - q I); -4 (1 - q) s~
    out[0, 0] = 1.0 + (8.0 * (s1 * s1 - q)) / den
    out[1, 1] = 1.0 + (8.0 * (s2 * s2 - q)) / den
    out[2, 2] = 1.0 + (8.0 * (s3 * s3 - q)) / den
    out[0, 1] = (8.0 * s1 * s2 + a * s3) / den
    out[1, 0] = (8.0 * s1 * s2 - a * s3) / den
    out[0, 2] = (8.0 * s1 * s3 - a * s2) / den
    out[2, 0] = (8.0 * s1 * s3 + a * s2) / den
    out[1, 2] = (8.0 * s2 * s3 + a * s1) / den
    out[2, 1] = (8.0 * s2 * s3 - a * s1) / den


@jit(inline="always")
def _panel_frame(p, theta, SB):
    """``[SB] = M2(theta) [HB]`` for packed panel row ``p``."""
    ct = math.cos(theta)
    st = math.sin(theta)
    for j in range(3):
        h0 = p[10 + j]
        h1 = p[13 + j]
        h2 = p[16 + j]
        SB[0, j] = ct * h0 - st * h2
        SB[1, j] = h1
        SB[2, j] = st * h0 + ct * h2


@jit(inline="always")
def mass_properties(y, hub, panels, mats, vecs, n_w_off, chains, chain_work):
    """System mass; writes c (vecs[0]), c' (vecs[1]), [I] (mats[0]), [I'] (mats[1]); leaves
    each chain's kinematics in ``chain_work`` for the contributions."""
    c = vecs[0]
    cp = vecs[1]
    inertia = mats[0]
    inertia_p = mats[1]
    SB = mats[2]
    m = hub[0]
    for i in range(3):
        c[i] = hub[0] * hub[1 + i]
        cp[i] = 0.0
        for j in range(3):
            inertia[i, j] = hub[4 + 3 * i + j]
            inertia_p[i, j] = 0.0
    for k in range(panels.shape[0]):
        p = panels[k]
        mp, is1, is2, is3, d = p[0], p[1], p[2], p[3], p[4]
        theta = y[12 + n_w_off + 2 * k]
        theta_dot = y[13 + n_w_off + 2 * k]
        _panel_frame(p, theta, SB)
        rs0 = p[7] - d * SB[0, 0]
        rs1 = p[8] - d * SB[0, 1]
        rs2 = p[9] - d * SB[0, 2]
        rp0 = d * theta_dot * SB[2, 0]
        rp1 = d * theta_dot * SB[2, 1]
        rp2 = d * theta_dot * SB[2, 2]
        m += mp
        c[0] += mp * rs0
        c[1] += mp * rs1
        c[2] += mp * rs2
        cp[0] += mp * rp0
        cp[1] += mp * rp1
        cp[2] += mp * rp2
        rs = (rs0, rs1, rs2)
        rp = (rp0, rp1, rp2)
        rr = rs0 * rs0 + rs1 * rs1 + rs2 * rs2
        rpr = rp0 * rs0 + rp1 * rs1 + rp2 * rs2
        k31 = theta_dot * (is3 - is1)
        for i in range(3):
            for j in range(3):
                # [SB]^T [I_S] [SB] + m (r~ r~^T) = ... + m (|r|^2 I - r r^T)
                val = is1 * SB[0, i] * SB[0, j] + is2 * SB[1, i] * SB[1, j] + is3 * SB[2, i] * SB[2, j]
                val += mp * ((rr if i == j else 0.0) - rs[i] * rs[j])
                inertia[i, j] += val
                # I' = th (Is3-Is1)(s1 s3^T + s3 s1^T) - m (r'~ r~ + r~ r'~)
                # r'~ r~ + r~ r'~ = r' r^T + r r'^T - 2 (r'.r) I
                valp = k31 * (SB[0, i] * SB[2, j] + SB[2, i] * SB[0, j])
                valp -= mp * (rp[i] * rs[j] + rs[i] * rp[j] - (2.0 * rpr if i == j else 0.0))
                inertia_p[i, j] += valp
    for k in range(chains.shape[0]):
        p = chains[k]
        n = int(p[0])
        o = int(p[ck.CHAIN_SIZE])
        work = chain_work[k]
        ck.chain_kinematics(p, y[o : o + n], y[o + n : o + 2 * n], work)
        m += ck.chain_mass_properties(p, work, c, cp, inertia, inertia_p)
    for i in range(3):
        c[i] = c[i] / m
        cp[i] = cp[i] / m
    return m


@jit
def rhs(t, y, args, ydot):
    """BSM derivative evaluation (physics.md 2.5), compiled."""
    hub, wheels, panels, mats, vecs, pan, inp, _, _, flags, chains, chain_work = args
    n_w = wheels.shape[0]
    n_p = panels.shape[0]
    sigma = y[6:9]
    omega = y[9:12]
    BN = mats[3]
    A = mats[4]
    Bm = mats[5]
    Cm = mats[6]
    D = mats[7]
    T1 = mats[8]
    T2 = mats[9]
    Ainv = mats[10]
    SB = mats[2]
    v_tr = vecs[2]
    v_rot = vecs[3]
    g_N = vecs[4]
    g_B = vecs[5]
    tmp = vecs[6]
    tmp2 = vecs[7]
    f = vecs[8]
    rddot = vecs[9]
    wdot = vecs[10]
    _mrp_to_dcm(sigma, BN)
    m = mass_properties(y, hub, panels, mats, vecs, n_w, chains, chain_work)
    c = vecs[0]
    cp = vecs[1]
    inertia = mats[0]
    inertia_p = mats[1]
    # gravity at the system CoM
    _matTvec(BN, c, tmp)
    mu = hub[16]
    if mu != 0.0:
        gx, gy, gz = point_mass_acceleration(mu, y[0] + tmp[0], y[1] + tmp[1], y[2] + tmp[2])
    else:
        gx, gy, gz = 0.0, 0.0, 0.0
    g_N[0] = gx
    g_N[1] = gy
    g_N[2] = gz
    _matvec(BN, g_N, g_B)
    for i in range(3):
        v_tr[i] = 0.0
        v_rot[i] = 0.0
        for j in range(3):
            A[i, j] = 0.0
            Bm[i, j] = 0.0
            Cm[i, j] = 0.0
            D[i, j] = 0.0
    # reaction wheels
    w0, w1, w2 = omega[0], omega[1], omega[2]
    for k in range(n_w):
        g0, g1, g2 = wheels[k, 0], wheels[k, 1], wheels[k, 2]
        js = wheels[k, 3]
        u = inp[k]
        jo = js * y[12 + k]
        # omega x g
        c0 = w1 * g2 - w2 * g1
        c1 = w2 * g0 - w0 * g2
        c2 = w0 * g1 - w1 * g0
        D[0, 0] -= js * g0 * g0
        D[0, 1] -= js * g0 * g1
        D[0, 2] -= js * g0 * g2
        D[1, 0] -= js * g1 * g0
        D[1, 1] -= js * g1 * g1
        D[1, 2] -= js * g1 * g2
        D[2, 0] -= js * g2 * g0
        D[2, 1] -= js * g2 * g1
        D[2, 2] -= js * g2 * g2
        v_rot[0] += -g0 * u - jo * c0
        v_rot[1] += -g1 * u - jo * c1
        v_rot[2] += -g2 * u - jo * c2
    # hinged panels
    for k in range(panels.shape[0]):
        p = panels[k]
        mp, is1, is2, is3, d, kk, cc = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
        r_H = p[7:10]
        theta = y[12 + n_w + 2 * k]
        theta_dot = y[13 + n_w + 2 * k]
        _panel_frame(p, theta, SB)
        s1 = SB[0]
        s2 = SB[1]
        s3 = SB[2]
        Ih = is2 + mp * d * d
        mdI = mp * d / Ih
        w_s1 = _dot(s1, omega)
        w_s3 = _dot(s3, omega)
        a_th = pan[k, 0:3]
        b_th = pan[k, 3:6]
        _cross(r_H, s3, tmp)
        for i in range(3):
            a_th[i] = -mdI * s3[i]
            b_th[i] = -s2[i] - mdI * tmp[i]
        # omega x (omega x r_H)
        _cross(omega, r_H, tmp)
        _cross(omega, tmp, tmp2)
        rhs_h = -kk * theta - cc * theta_dot + (is3 - is1 + mp * d * d) * w_s3 * w_s1 - mp * d * _dot(s3, tmp2)
        # s2 . (-d s1 x m g_B)
        for i in range(3):
            tmp[i] = -d * s1[i]
            tmp2[i] = mp * g_B[i]
        _cross(tmp, tmp2, f)
        rhs_h += _dot(s2, f)
        if inp[n_w + k] != 0.0:
            rhs_h += inp[n_w + k]
        c_th = rhs_h / Ih
        pan[k, 6] = c_th
        # f = Is2 s2 + m d r_S x s3 ;  r_S = r_H - d s1
        for i in range(3):
            tmp[i] = r_H[i] - d * s1[i]
        _cross(tmp, s3, tmp2)
        for i in range(3):
            f[i] = is2 * s2[i] + mp * d * tmp2[i]
        md = mp * d
        td2 = theta_dot * theta_dot
        for i in range(3):
            for j in range(3):
                A[i, j] += md * s3[i] * a_th[j]
                Bm[i, j] += md * s3[i] * b_th[j]
                Cm[i, j] += f[i] * a_th[j]
                D[i, j] += f[i] * b_th[j]
            v_tr[i] += -md * (td2 * s1[i] + c_th * s3[i])
        # v_rot -= c_th f + th_dot omega x f + m d th_dot^2 r_S x s1
        _cross(tmp, s1, tmp2)  # r_S x s1 (tmp still holds r_S)
        _cross(omega, f, tmp)
        for i in range(3):
            v_rot[i] -= c_th * f[i] + theta_dot * tmp[i] + md * td2 * tmp2[i]
    # hinged chains (kinematics left in chain_work by mass_properties)
    for k in range(chains.shape[0]):
        p = chains[k]
        n = int(p[0])
        o = int(p[ck.CHAIN_SIZE])
        ck.chain_contributions(p, y[o : o + n], y[o + n : o + 2 * n], omega, g_B, chain_work[k], A, Bm, Cm, D, v_tr, v_rot)
    # hub terms
    ct0, ct1, ct2 = c[0], c[1], c[2]
    for i in range(3):
        A[i, i] += m
        for j in range(3):
            D[i, j] += inertia[i, j]
    # -m c~ into B, +m c~ into C
    Bm[0, 1] += m * ct2
    Bm[0, 2] -= m * ct1
    Bm[1, 0] -= m * ct2
    Bm[1, 2] += m * ct0
    Bm[2, 0] += m * ct1
    Bm[2, 1] -= m * ct0
    Cm[0, 1] -= m * ct2
    Cm[0, 2] += m * ct1
    Cm[1, 0] += m * ct2
    Cm[1, 2] -= m * ct0
    Cm[2, 0] -= m * ct1
    Cm[2, 1] += m * ct0
    # v_tr += -2 m w x c' - m w x (w x c) + m g_B
    _cross(omega, cp, tmp)
    for i in range(3):
        v_tr[i] += -2.0 * m * tmp[i]
    _cross(omega, c, tmp)
    _cross(omega, tmp, tmp2)
    for i in range(3):
        g_B[i] = m * g_B[i]
        v_tr[i] += -m * tmp2[i] + g_B[i]
    if flags[0] != 0.0:  # external force at B
        force = inp[n_w + n_p : n_w + n_p + 3]
        if flags[1] != 0.0:
            _matvec(BN, force, tmp)
            for i in range(3):
                v_tr[i] += tmp[i]
        else:
            for i in range(3):
                v_tr[i] += force[i]
    # v_rot += -w x [I] w - [I'] w + c x (m g_B) + tau
    _matvec(inertia, omega, tmp)
    _cross(omega, tmp, tmp2)
    _matvec(inertia_p, omega, tmp)
    _cross(c, g_B, f)
    for i in range(3):
        v_rot[i] += -tmp2[i] - tmp[i] + f[i] + inp[n_w + n_p + 3 + i]
    if flags[2] != 0.0:  # case option bsm_gravity_gradient
        gravity_gradient.add_torque(flags[2], y, hub, panels, n_w, chains, chain_work, BN, c, inertia, m, v_rot)
    # Schur complement solve
    _inv3(A, Ainv)
    _matmul(Cm, Ainv, T1)  # C A^-1
    _matmul(T1, Bm, T2)  # C A^-1 B
    for i in range(3):
        for j in range(3):
            T2[i, j] = D[i, j] - T2[i, j]
    _inv3(T2, mats[11])
    _matvec(T1, v_tr, tmp)
    for i in range(3):
        tmp[i] = v_rot[i] - tmp[i]
    _matvec(mats[11], tmp, wdot)
    _matvec(Bm, wdot, tmp)
    for i in range(3):
        tmp[i] = v_tr[i] - tmp[i]
    _matvec(Ainv, tmp, rddot)
    # hub derivatives
    s1, s2, s3 = sigma[0], sigma[1], sigma[2]
    q = s1 * s1 + s2 * s2 + s3 * s3
    w1, w2, w3 = omega[0], omega[1], omega[2]
    ydot[0] = y[3]
    ydot[1] = y[4]
    ydot[2] = y[5]
    _matTvec(BN, rddot, tmp)
    ydot[3] = tmp[0]
    ydot[4] = tmp[1]
    ydot[5] = tmp[2]
    ydot[6] = 0.25 * ((1.0 - q + 2.0 * s1 * s1) * w1 + (2.0 * (s1 * s2 - s3)) * w2 + (2.0 * (s1 * s3 + s2)) * w3)
    ydot[7] = 0.25 * ((2.0 * (s2 * s1 + s3)) * w1 + (1.0 - q + 2.0 * s2 * s2) * w2 + (2.0 * (s2 * s3 - s1)) * w3)
    ydot[8] = 0.25 * ((2.0 * (s3 * s1 - s2)) * w1 + (2.0 * (s3 * s2 + s1)) * w2 + (1.0 - q + 2.0 * s3 * s3) * w3)
    ydot[9] = wdot[0]
    ydot[10] = wdot[1]
    ydot[11] = wdot[2]
    # back-substitution
    _matvec(BN, tmp, rddot)
    for k in range(n_w):
        ydot[12 + k] = inp[k] / wheels[k, 3] - (wheels[k, 0] * wdot[0] + wheels[k, 1] * wdot[1] + wheels[k, 2] * wdot[2])
    for k in range(panels.shape[0]):
        i_th = 12 + n_w + 2 * k
        ydot[i_th] = y[i_th + 1]
        ydot[i_th + 1] = _dot(pan[k, 0:3], rddot) + _dot(pan[k, 3:6], wdot) + pan[k, 6]
    for k in range(chains.shape[0]):
        p = chains[k]
        n = int(p[0])
        o = int(p[ck.CHAIN_SIZE])
        ck.chain_derivatives(p, y[o + n : o + 2 * n], chain_work[k], rddot, wdot, ydot[o : o + n], ydot[o + n : o + 2 * n])


@jit
def pre_step(t, y, args):
    """Latch the inputs held over the step starting at ``t`` [s] (a switch time within half a
    nanosecond of ``t`` counts as reached: Basilisk's clock is integer nanoseconds)."""
    inp, in_t, in_v = args[6], args[7], args[8]
    k = 0
    while k + 1 < in_t.shape[0] and in_t[k + 1] <= t + 0.5e-9:
        k += 1
    for i in range(inp.shape[0]):
        inp[i] = in_v[k, i]


@jit
def post_step(y, args):
    """MRP shadow switch (``|sigma| > 1``, strict) after a completed step; returns 1 if switched."""
    q = y[6] * y[6] + y[7] * y[7] + y[8] * y[8]
    if q > 1.0:
        y[6] = -y[6] / q
        y[7] = -y[7] / q
        y[8] = -y[8] / q
        return 1
    return 0


@jit
def rhs_translational(t, y, args, ydot):
    """Translation-only hub with point-mass gravity at B."""
    hub = args[0]
    ydot[0] = y[3]
    ydot[1] = y[4]
    ydot[2] = y[5]
    gx, gy, gz = point_mass_acceleration(hub[16], y[0], y[1], y[2])
    ydot[3] = gx
    ydot[4] = gy
    ydot[5] = gz


@jit
def post_step_translational(y, args):
    """Nothing to switch in translation-only mode."""
    return 0
