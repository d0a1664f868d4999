"""Compiled (numba) back-substitution kernel: the fast path of :mod:`dyncompare.engines.bsm.engine`.

The kernels take ``args = KernelArgs(model, ws)``:

* ``model`` (:class:`BsmModel`, :func:`pack` of a :class:`~dyncompare.case.Case`): the
  constants, float64 arrays whose slots are named by the module constants below:

  - ``hub``: ``HUB_*`` (mass, CoM from B, inertia about B row-major, mu);
  - ``wheels``: one row per wheel, ``WHEEL_*`` (spin axis, js);
  - ``panels``: one row per panel, ``P_*`` (m, principal inertia, d, k, c, r_HB_B, dcm_HB);
  - ``in_t`` (K,), ``in_v`` (K, n_w + n_p + 6): the input schedule, rows ``[wheel torques
    (n_w), hinge torques (n_p), force (3), torque_B (3)]`` (``IN_FORCE``, ``IN_TORQUE``
    after the wheel and hinge torques);
  - ``flags``: ``FLAG_*`` (has_force, force_in_N, gravity-gradient mode of
    :data:`.gravity_gradient.MODES`);
  - ``chains``: one row per hinged chain, :func:`.chain_kernel.pack_chain`'s parameters
    followed by the state offset of its ``theta_0`` (``CHAIN_OFFSET``).

* ``ws`` (:class:`BsmWorkspace`, :func:`workspace`): the scratch of one propagation, so an
  evaluation allocates nothing and two propagations of one model never share memory:
  ``mats`` (3x3, ``M_*``), ``vecs`` (3-vectors, ``V_*``), ``pan`` (per panel ``PAN_*``:
  ``a_theta (3), b_theta (3), c_theta``), ``inp`` (the inputs held over the current step,
  latched by :func:`pre_step`) and ``chain_work`` (n_chains, N_max, ``WORK_COLS``, the
  O(N) recursion of :mod:`.chain_kernel`).

The right-hand side :func:`rhs` is a sequence of inlined helpers (gravity, wheels,
panels, chains, hub terms, gravity-gradient torque, Schur solve, hub derivatives,
back-substitution) whose arithmetic follows the reference path term by term (same
formulas, same explicit 3x3 inverses); only the summation order inside small products may
differ, so the two paths agree to round-off (tests compare them).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ...attitude import skew
from ...jit import jit
from ...orbits.gravity import point_mass_acceleration
from . import chain_kernel as ck
from . import gravity_gradient
from .layout import *  # noqa: F403  (the named slots)



class BsmModel(NamedTuple):
    """The constants of one case (see the module docstring); read-only in the kernels."""

    hub: np.ndarray
    wheels: np.ndarray
    panels: np.ndarray
    in_t: np.ndarray
    in_v: np.ndarray
    flags: np.ndarray
    chains: np.ndarray


class BsmWorkspace(NamedTuple):
    """The scratch of one propagation (see the module docstring)."""

    mats: np.ndarray
    vecs: np.ndarray
    pan: np.ndarray
    inp: np.ndarray
    chain_work: np.ndarray


class KernelArgs(NamedTuple):
    """``args`` of the kernels: the model and one propagation's workspace."""

    model: BsmModel
    ws: BsmWorkspace


def hub_inertia_B(spacecraft) -> np.ndarray:
    """The BSM hub inertia about B [kg m^2]: ``bsm_hub_inertia + m r~ r~^T`` (r = r_BcB_B)."""
    hub = spacecraft.hub
    rt = skew(hub.r_BcB_B)
    return spacecraft.bsm_hub_inertia + hub.mass * rt @ rt.T


def chain_offsets(spacecraft) -> list[int]:
    """State index of every chain's ``theta_0`` (after the wheels and the panels)."""
    offset = Y_EFFECTORS + len(spacecraft.wheels) + 2 * len(spacecraft.panels)
    out = []
    for ch in spacecraft.chains:
        out.append(offset)
        offset += 2 * ch.n_segments
    return out


def pack(case) -> BsmModel:
    """The constants of a :class:`~dyncompare.case.Case` as kernel arrays (nothing of an engine)."""
    sc = case.spacecraft
    hub = np.zeros(HUB_SIZE)
    hub[HUB_MASS] = sc.hub.mass
    hub[HUB_R_BC : HUB_R_BC + 3] = sc.hub.r_BcB_B
    hub[HUB_INERTIA : HUB_INERTIA + 9] = hub_inertia_B(sc).ravel()
    hub[HUB_MU] = case.mu
    wheels = np.zeros((len(sc.wheels), WHEEL_SIZE))
    for i, w in enumerate(sc.wheels):
        wheels[i, WHEEL_AXIS : WHEEL_AXIS + 3] = w.spin_axis_B
        wheels[i, WHEEL_JS] = w.js
    panels = np.zeros((len(sc.panels), PANEL_SIZE))
    for i, p in enumerate(sc.panels):
        panels[i, P_MASS] = p.mass
        panels[i, P_INERTIA : P_INERTIA + 3] = p.inertia_S
        panels[i, P_D] = p.d
        panels[i, P_K] = p.k
        panels[i, P_C] = p.c
        panels[i, P_R_H : P_R_H + 3] = p.r_HB_B
        panels[i, P_DCM : P_DCM + 9] = p.dcm_HB.ravel()
    in_t, in_v = case.inputs.packed()
    flags = np.zeros(3)
    flags[FLAG_HAS_FORCE] = float(not case.inputs.force.is_zero)
    flags[FLAG_FORCE_N] = float(case.inputs.force_frame == "N")
    flags[FLAG_GG_MODE] = gravity_gradient.MODES[case.options.bsm_gravity_gradient]
    chains = pack_chains(sc.chains, chain_offsets(sc))
    return BsmModel(hub, wheels, panels, in_t.copy(), in_v.copy(), flags, chains)


def pack_chains(chains, offsets) -> np.ndarray:
    """One row ``[pack_chain params (CHAIN_SIZE), offset]`` per chain (empty without chains)."""
    rows = np.zeros((len(chains), CHAIN_ROW))
    for i, (ch, off) in enumerate(zip(chains, offsets, strict=True)):
        rows[i, : ck.CHAIN_SIZE] = ck.pack_chain(ch)[0]
        rows[i, CHAIN_OFFSET] = off
    return rows


def workspace(model: BsmModel) -> BsmWorkspace:
    """Fresh scratch for one propagation of ``model``; the input latch starts at the first
    schedule row."""
    n_max = 1
    for k in range(model.chains.shape[0]):
        n_max = max(n_max, int(model.chains[k, ck.C_N]))
    return BsmWorkspace(
        mats=np.zeros((N_MATS, 3, 3)),
        vecs=np.zeros((N_VECS, 3)),
        pan=np.zeros((max(model.panels.shape[0], 1), PAN_COLS)),
        inp=model.in_v[0].copy(),
        chain_work=np.zeros((max(model.chains.shape[0], 1), n_max, ck.WORK_COLS)),
    )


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
    """[BN] of an MRP (:doc:`equations </book/equations>`)."""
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
        h0 = p[P_DCM + j]
        h1 = p[P_DCM + 3 + j]
        h2 = p[P_DCM + 6 + j]
        SB[0, j] = ct * h0 - st * h2
        SB[1, j] = h1
        SB[2, j] = st * h0 + ct * h2


@jit(inline="always")
def mass_properties(y, hub, panels, mats, vecs, n_w_off, chains, chain_work):
    """System mass; writes c (``V_C``), c' (``V_CP``), [I] (``M_INERTIA``), [I'] (``M_INERTIA_P``);
    leaves each chain's kinematics in ``chain_work`` for the contributions."""
    c = vecs[V_C]
    cp = vecs[V_CP]
    inertia = mats[M_INERTIA]
    inertia_p = mats[M_INERTIA_P]
    SB = mats[M_SB]
    m = hub[HUB_MASS]
    for i in range(3):
        c[i] = hub[HUB_MASS] * hub[HUB_R_BC + i]
        cp[i] = 0.0
        for j in range(3):
            inertia[i, j] = hub[HUB_INERTIA + 3 * i + j]
            inertia_p[i, j] = 0.0
    for k in range(panels.shape[0]):
        p = panels[k]
        mp, is1, is2, is3, d = p[P_MASS], p[P_INERTIA], p[P_INERTIA + 1], p[P_INERTIA + 2], p[P_D]
        theta = y[Y_EFFECTORS + n_w_off + 2 * k]
        theta_dot = y[Y_EFFECTORS + 1 + n_w_off + 2 * k]
        _panel_frame(p, theta, SB)
        rs0 = p[P_R_H] - d * SB[0, 0]
        rs1 = p[P_R_H + 1] - d * SB[0, 1]
        rs2 = p[P_R_H + 2] - d * SB[0, 2]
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
        n = int(p[ck.C_N])
        o = int(p[CHAIN_OFFSET])
        work = chain_work[k]
        ck.chain_kinematics(p, y[o : o + n], y[o + n : o + 2 * n], work)
        m += ck.chain_mass_properties(p, work, c, cp, inertia, inertia_p)
    for i in range(3):
        c[i] = c[i] / m
        cp[i] = cp[i] / m
    return m


# ---------------------------------------------------------------------- rhs helpers
@jit(inline="always")
def gravity_at_com(y, mu, BN, c, tmp, g_N, g_B):
    """Point-mass gravity (``mu`` [m^3/s^2], 0: none) at the system CoM (hub origin ``y[Y_R]``
    plus ``[NB] c``) into ``g_N`` (N axes) and ``g_B`` (B axes)."""
    _matTvec(BN, c, tmp)
    if mu != 0.0:
        gx, gy, gz = point_mass_acceleration(mu, y[Y_R] + tmp[0], y[Y_R + 1] + tmp[1], y[Y_R + 2] + tmp[2])
    else:
        gx, gy, gz = 0.0, 0.0, 0.0
    g_N[0] = gx
    g_N[1] = gy
    g_N[2] = gz
    _matvec(BN, g_N, g_B)


@jit(inline="always")
def _zero_hub_system(A, Bm, Cm, D, v_tr, v_rot):
    """``A = B = C = D = 0``, ``v_tr = v_rot = 0``."""
    for i in range(3):
        v_tr[i] = 0.0
        v_rot[i] = 0.0
        for j in range(3):
            A[i, j] = 0.0
            Bm[i, j] = 0.0
            Cm[i, j] = 0.0
            D[i, j] = 0.0


@jit(inline="always")
def _wheel_terms(y, omega, wheels, inp, D, v_rot):
    """Balanced reaction wheels: ``D -= js g g^T``, ``v_rot -= g u + js Omega omega x g``."""
    w0, w1, w2 = omega[0], omega[1], omega[2]
    for k in range(wheels.shape[0]):
        g0, g1, g2 = wheels[k, WHEEL_AXIS], wheels[k, WHEEL_AXIS + 1], wheels[k, WHEEL_AXIS + 2]
        js = wheels[k, WHEEL_JS]
        u = inp[k]
        jo = js * y[Y_EFFECTORS + k]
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


@jit(inline="always")
def _panel_terms(y, omega, panels, pan, inp, n_w, g_B, SB, A, Bm, Cm, D, v_tr, v_rot, tmp, tmp2, f):
    """Hinged panels: every panel's ``a_theta``, ``b_theta``, ``c_theta`` into ``pan`` and its
    contributions to the hub system."""
    for k in range(panels.shape[0]):
        p = panels[k]
        mp, is1, is2, is3 = p[P_MASS], p[P_INERTIA], p[P_INERTIA + 1], p[P_INERTIA + 2]
        d, kk, cc = p[P_D], p[P_K], p[P_C]
        r_H = p[P_R_H : P_R_H + 3]
        theta = y[Y_EFFECTORS + n_w + 2 * k]
        theta_dot = y[Y_EFFECTORS + 1 + n_w + 2 * k]
        _panel_frame(p, theta, SB)
        s1 = SB[0]
        s2 = SB[1]
        s3 = SB[2]
        Ih = is2 + mp * d * d
        mdI = mp * d / Ih
        w_s1 = _dot(s1, omega)
        w_s3 = _dot(s3, omega)
        a_th = pan[k, PAN_A_TH : PAN_A_TH + 3]
        b_th = pan[k, PAN_B_TH : PAN_B_TH + 3]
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
        pan[k, PAN_C_TH] = c_th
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


@jit(inline="always")
def _chain_terms(y, omega, g_B, chains, chain_work, A, Bm, Cm, D, v_tr, v_rot):
    """Hinged chains' contributions (kinematics left in ``chain_work`` by :func:`mass_properties`)."""
    for k in range(chains.shape[0]):
        p = chains[k]
        n = int(p[ck.C_N])
        o = int(p[CHAIN_OFFSET])
        ck.chain_contributions(p, y[o : o + n], y[o + n : o + 2 * n], omega, g_B, chain_work[k], A, Bm, Cm, D, v_tr, v_rot)


@jit(inline="always")
def _hub_terms(omega, m, c, cp, inertia, inertia_p, BN, inp, n_in, flags, g_B, A, Bm, Cm, D, v_tr, v_rot, tmp, tmp2,
               f):
    """The hub's rows: ``A += m I``, ``B -= m c~``, ``C += m c~``, ``D += [I]``, the
    velocity-product, gravity and external force and torque terms of ``v_tr``, ``v_rot``
    (``g_B`` becomes ``m g_B``); ``n_in`` = n_w + n_p (the force follows the torques in ``inp``)."""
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
    if flags[FLAG_HAS_FORCE] != 0.0:  # external force at B
        force = inp[n_in + IN_FORCE : n_in + IN_FORCE + 3]
        if flags[FLAG_FORCE_N] != 0.0:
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
        v_rot[i] += -tmp2[i] - tmp[i] + f[i] + inp[n_in + IN_TORQUE + i]


@jit(inline="always")
def _schur_solve(A, Bm, Cm, D, v_tr, v_rot, Ainv, T1, T2, Sinv, tmp, rddot, wdot):
    """``omega_dot = (D - C A^-1 B)^-1 (v_rot - C A^-1 v_tr)``, ``rddot_B = A^-1 (v_tr - B omega_dot)``."""
    _inv3(A, Ainv)
    _matmul(Cm, Ainv, T1)  # C A^-1
    _matmul(T1, Bm, T2)  # C A^-1 B
    for i in range(3):
        for j in range(3):
            T2[i, j] = D[i, j] - T2[i, j]
    _inv3(T2, Sinv)
    _matvec(T1, v_tr, tmp)
    for i in range(3):
        tmp[i] = v_rot[i] - tmp[i]
    _matvec(Sinv, tmp, wdot)
    _matvec(Bm, wdot, tmp)
    for i in range(3):
        tmp[i] = v_tr[i] - tmp[i]
    _matvec(Ainv, tmp, rddot)


@jit(inline="always")
def _hub_derivatives(y, BN, rddot, wdot, tmp, ydot):
    """``r' = v``, ``v' = [NB] rddot_B`` (left in ``tmp``), the MRP kinematics, ``omega' = omega_dot``."""
    s1, s2, s3 = y[Y_SIGMA], y[Y_SIGMA + 1], y[Y_SIGMA + 2]
    q = s1 * s1 + s2 * s2 + s3 * s3
    w1, w2, w3 = y[Y_OMEGA], y[Y_OMEGA + 1], y[Y_OMEGA + 2]
    ydot[Y_R] = y[Y_V]
    ydot[Y_R + 1] = y[Y_V + 1]
    ydot[Y_R + 2] = y[Y_V + 2]
    _matTvec(BN, rddot, tmp)
    ydot[Y_V] = tmp[0]
    ydot[Y_V + 1] = tmp[1]
    ydot[Y_V + 2] = tmp[2]
    ydot[Y_SIGMA] = 0.25 * ((1.0 - q + 2.0 * s1 * s1) * w1 + (2.0 * (s1 * s2 - s3)) * w2 + (2.0 * (s1 * s3 + s2)) * w3)
    ydot[Y_SIGMA + 1] = 0.25 * ((2.0 * (s2 * s1 + s3)) * w1 + (1.0 - q + 2.0 * s2 * s2) * w2 + (2.0 * (s2 * s3 - s1)) * w3)
    ydot[Y_SIGMA + 2] = 0.25 * ((2.0 * (s3 * s1 - s2)) * w1 + (2.0 * (s3 * s2 + s1)) * w2 + (1.0 - q + 2.0 * s3 * s3) * w3)
    ydot[Y_OMEGA] = wdot[0]
    ydot[Y_OMEGA + 1] = wdot[1]
    ydot[Y_OMEGA + 2] = wdot[2]


@jit(inline="always")
def _back_substitution(y, wheels, panels, pan, inp, chains, chain_work, rddot, wdot, ydot):
    """Every effector's second derivatives from the hub accelerations (``rddot`` the value
    passed back through N, ``wdot``)."""
    n_w = wheels.shape[0]
    for k in range(n_w):
        ydot[Y_EFFECTORS + k] = inp[k] / wheels[k, WHEEL_JS] - (wheels[k, WHEEL_AXIS] * wdot[0]
                                                                + wheels[k, WHEEL_AXIS + 1] * wdot[1]
                                                                + wheels[k, WHEEL_AXIS + 2] * wdot[2])
    for k in range(panels.shape[0]):
        i_th = Y_EFFECTORS + n_w + 2 * k
        ydot[i_th] = y[i_th + 1]
        ydot[i_th + 1] = (_dot(pan[k, PAN_A_TH : PAN_A_TH + 3], rddot) + _dot(pan[k, PAN_B_TH : PAN_B_TH + 3], wdot)
                          + pan[k, PAN_C_TH])
    for k in range(chains.shape[0]):
        p = chains[k]
        n = int(p[ck.C_N])
        o = int(p[CHAIN_OFFSET])
        ck.chain_derivatives(p, y[o + n : o + 2 * n], chain_work[k], rddot, wdot, ydot[o : o + n], ydot[o + n : o + 2 * n])


@jit(nrt=False)
def rhs(t, y, args, ydot):
    """BSM derivative evaluation (:doc:`equations </book/equations>`), compiled."""
    model, ws = args
    hub, wheels, panels, flags, chains = model.hub, model.wheels, model.panels, model.flags, model.chains
    mats, vecs, pan, inp, chain_work = ws.mats, ws.vecs, ws.pan, ws.inp, ws.chain_work
    n_w = wheels.shape[0]
    n_p = panels.shape[0]
    omega = y[Y_OMEGA : Y_OMEGA + 3]
    BN = mats[M_BN]
    A = mats[M_A]
    Bm = mats[M_B]
    Cm = mats[M_C]
    D = mats[M_D]
    SB = mats[M_SB]
    v_tr = vecs[V_TR]
    v_rot = vecs[V_ROT]
    g_B = vecs[V_G_B]
    tmp = vecs[V_TMP]
    tmp2 = vecs[V_TMP2]
    f = vecs[V_F]
    rddot = vecs[V_RDDOT]
    wdot = vecs[V_WDOT]
    _mrp_to_dcm(y[Y_SIGMA : Y_SIGMA + 3], BN)
    m = mass_properties(y, hub, panels, mats, vecs, n_w, chains, chain_work)
    c = vecs[V_C]
    inertia = mats[M_INERTIA]
    gravity_at_com(y, hub[HUB_MU], BN, c, tmp, vecs[V_G_N], g_B)
    _zero_hub_system(A, Bm, Cm, D, v_tr, v_rot)
    _wheel_terms(y, omega, wheels, inp, D, v_rot)
    _panel_terms(y, omega, panels, pan, inp, n_w, g_B, SB, A, Bm, Cm, D, v_tr, v_rot, tmp, tmp2, f)
    _chain_terms(y, omega, g_B, chains, chain_work, A, Bm, Cm, D, v_tr, v_rot)
    _hub_terms(omega, m, c, vecs[V_CP], inertia, mats[M_INERTIA_P], BN, inp, n_w + n_p, flags, g_B, A, Bm, Cm, D, v_tr,
               v_rot, tmp, tmp2, f)
    if flags[FLAG_GG_MODE] != 0.0:  # case option bsm_gravity_gradient
        gravity_gradient.add_torque(flags[FLAG_GG_MODE], y, hub, panels, n_w, chains, chain_work, BN, c, inertia, m,
                                    v_rot)
    _schur_solve(A, Bm, Cm, D, v_tr, v_rot, mats[M_AINV], mats[M_T1], mats[M_T2], mats[M_SCHUR_INV], tmp, rddot, wdot)
    _hub_derivatives(y, BN, rddot, wdot, tmp, ydot)
    _matvec(BN, tmp, rddot)  # the hub acceleration passed back through N, as the reference path does
    _back_substitution(y, wheels, panels, pan, inp, chains, chain_work, rddot, wdot, ydot)


@jit(nrt=False)
def pre_step(t, y, args):
    """Latch the inputs held over the step starting at ``t`` [s] (a switch time within half a
    nanosecond of ``t`` counts as reached: Basilisk's clock is integer nanoseconds)."""
    inp, in_t, in_v = args.ws.inp, args.model.in_t, args.model.in_v
    k = 0
    while k + 1 < in_t.shape[0] and in_t[k + 1] <= t + 0.5e-9:
        k += 1
    for i in range(inp.shape[0]):
        inp[i] = in_v[k, i]


@jit(nrt=False)
def system_com_states(states, args, r_out, v_out):
    """System CoM position [m] and velocity [m/s] in N of recorded states (one row each):
    ``r_BN_N + [NB] c`` and ``v_BN_N + [NB] (c' + omega x c)``, ``c``, ``c'`` of
    :func:`mass_properties` (the outputs of cases with chains, where the reference loop is
    slow); ``args`` a :class:`KernelArgs` (its workspace is scratch here)."""
    model, ws = args
    hub, panels, chains = model.hub, model.panels, model.chains
    mats, vecs, chain_work = ws.mats, ws.vecs, ws.chain_work
    n_w = model.wheels.shape[0]
    BN = mats[M_BN]
    c = vecs[V_C]
    cp = vecs[V_CP]
    w_c = vecs[V_TMP]
    tmp = vecs[V_TMP2]
    for k in range(states.shape[0]):
        y = states[k]
        mass_properties(y, hub, panels, mats, vecs, n_w, chains, chain_work)
        _mrp_to_dcm(y[Y_SIGMA : Y_SIGMA + 3], BN)
        _matTvec(BN, c, tmp)
        for i in range(3):
            r_out[k, i] = y[Y_R + i] + tmp[i]
        _cross(y[Y_OMEGA : Y_OMEGA + 3], c, w_c)
        for i in range(3):
            w_c[i] += cp[i]
        _matTvec(BN, w_c, tmp)
        for i in range(3):
            v_out[k, i] = y[Y_V + i] + tmp[i]


@jit(nrt=False)
def post_step(y, args):
    """MRP shadow switch (``|sigma| > 1``, strict) after a completed step; returns 1 if switched."""
    q = y[Y_SIGMA] * y[Y_SIGMA] + y[Y_SIGMA + 1] * y[Y_SIGMA + 1] + y[Y_SIGMA + 2] * y[Y_SIGMA + 2]
    if q > 1.0:
        y[Y_SIGMA] = -y[Y_SIGMA] / q
        y[Y_SIGMA + 1] = -y[Y_SIGMA + 1] / q
        y[Y_SIGMA + 2] = -y[Y_SIGMA + 2] / q
        return 1
    return 0


@jit(nrt=False)
def rhs_translational(t, y, args, ydot):
    """Translation-only hub with point-mass gravity at B."""
    hub = args.model.hub
    ydot[Y_R] = y[Y_V]
    ydot[Y_R + 1] = y[Y_V + 1]
    ydot[Y_R + 2] = y[Y_V + 2]
    gx, gy, gz = point_mass_acceleration(hub[HUB_MU], y[Y_R], y[Y_R + 1], y[Y_R + 2])
    ydot[Y_V] = gx
    ydot[Y_V + 1] = gy
    ydot[Y_V + 2] = gz


@jit(nrt=False)
def post_step_translational(y, args):
    """Nothing to switch in translation-only mode."""
    return 0
