"""Compiled (numba) variable-mass BSM: the fast path of :class:`.varmass.VarMassBsm`.

Same state layout, same equations, same order of operations as the reference path
(:mod:`.varmass`, ``docs/design/variable_mass.md``): mass flow split over the propellant
masses, mass properties, point-mass gravity at the CoM, the hub rows, the tank's depletion
torque, the spherical pendulum's and every spring-mass-damper's blocks, the Schur solve of
the hub, back-substitution. Only the summation order inside small products and the 3x3
inverses (explicit cofactors instead of LAPACK) differ, so the paths agree to round-off.

The kernels take ``args = VarMassArgs(model, ws)``:

* ``model`` (:class:`VarMassModel`, :func:`pack` of a :class:`.varmass.VarMassBsm`): float64
  rows whose slots are named in :mod:`.varmass_layout` (``hub`` ``H_*``, ``tank`` ``T_*``
  (0 or 1 row), ``pend`` ``P_*`` (0 or 1 row), ``smds`` ``S_*`` (one row each)).
* ``ws`` (:class:`VarMassWorkspace`, :func:`workspace`): the scratch of one propagation
  (``mats`` ``M_*``, ``vecs`` ``V_*``, ``pend`` ``PW_*``, ``smd`` ``SW_*``, ``scalars``
  ``W_*``: the evaluation counter of the first-stage flow lag and the tank's mass rate), so
  an evaluation allocates nothing and two propagations never share memory.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ...jit import jit
from .kernel import _cross, _dot, _hub_derivatives, _matvec, _mrp_to_dcm, _schur_solve, gravity_at_com, post_step
from .varmass_layout import *  # noqa: F403  (the named slots)


class VarMassModel(NamedTuple):
    """Constants of one :class:`.varmass.VarMassBsm` (read-only in the kernels)."""

    hub: np.ndarray
    tank: np.ndarray
    pend: np.ndarray
    smds: np.ndarray


class VarMassWorkspace(NamedTuple):
    """Scratch of one propagation (module docstring)."""

    mats: np.ndarray
    vecs: np.ndarray
    pend: np.ndarray
    smd: np.ndarray
    scalars: np.ndarray


class VarMassArgs(NamedTuple):
    """``args`` of the kernels: the model and one propagation's workspace."""

    model: VarMassModel
    ws: VarMassWorkspace


def pack(bsm) -> VarMassModel:
    """The constants of a :class:`.varmass.VarMassBsm` as kernel rows."""
    hub = np.zeros(HUB_SIZE)
    hub[H_MASS] = bsm.m_hub
    hub[H_INERTIA : H_INERTIA + 9] = np.asarray(bsm.I_hub, float).ravel()
    hub[H_MU] = bsm.mu
    hub[H_F_B : H_F_B + 3] = bsm.F_B
    hub[H_TAU_B : H_TAU_B + 3] = bsm.tau_B
    hub[H_THRUSTER_FLOW] = bsm.thruster_flow
    hub[H_LEAK] = bsm.leak
    hub[H_THRUST_ON] = float(bsm.thrust_on)
    hub[H_LAG] = float(bsm.first_stage_zero_flow)
    hub[H_UPDATE_ONLY] = float(bsm.update_only)
    tank = np.zeros((0 if bsm.tank is None else 1, TANK_SIZE))
    if bsm.tank is not None:
        hub[H_HAS_TANK] = 1.0
        hub[H_FULL_RATE] = float(bsm.tank.full)
        tank[0, T_OFFSET] = bsm.tank.offset
        tank[0, T_RADIUS] = bsm.tank.R
        tank[0, T_R : T_R + 3] = bsm.tank.r
    pend = np.zeros((0 if bsm.pendulum is None else 1, PEND_SIZE))
    if bsm.pendulum is not None:
        p = bsm.pendulum
        pend[0, P_OFFSET] = p.offset
        pend[0, P_LENGTH] = p.L
        pend[0, P_DAMPING] = p.dd
        pend[0, P_D : P_D + 3] = p.d
        pend[0, P_DCM : P_DCM + 9] = np.asarray(p.P, float).ravel()
    smds = np.zeros((len(bsm.smds), SMD_SIZE))
    for i, e in enumerate(bsm.smds):
        smds[i, S_OFFSET] = e.offset
        smds[i, S_AXIS : S_AXIS + 3] = e.p
        smds[i, S_R_P : S_R_P + 3] = e.r_P
        smds[i, S_K] = e.k
        smds[i, S_C] = e.c
    return VarMassModel(hub, tank, pend, smds)


def workspace(model: VarMassModel) -> VarMassWorkspace:
    """Fresh scratch for one propagation (evaluation counter at 0)."""
    return VarMassWorkspace(
        mats=np.zeros((N_MATS, 3, 3)),
        vecs=np.zeros((N_VECS, 3)),
        pend=np.zeros((max(model.pend.shape[0], 1), PEND_WORK)),
        smd=np.zeros((max(model.smds.shape[0], 1), SMD_WORK)),
        scalars=np.zeros(N_SCALARS),
    )


# ---------------------------------------------------------------------- helpers
@jit(inline="always")
def _pend_geometry(row, y, l, lp):
    """Bob position ``l`` and its B-frame rate ``l'`` from the pivot; returns
    ``(m_P, cos phi, sin phi, cos theta, sin theta)``."""
    o = int(row[P_OFFSET])
    phi, th, phid, thd, m = y[o], y[o + 1], y[o + 2], y[o + 3], y[o + 4]
    L = row[P_LENGTH]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    x0, x1, x2 = L * cf * ct, L * sf * ct, -L * st
    v0 = L * (-phid * sf * ct - thd * cf * st)
    v1 = L * (phid * cf * ct - thd * sf * st)
    v2 = -L * thd * ct
    for i in range(3):
        P0 = row[P_DCM + 3 * i]
        P1 = row[P_DCM + 3 * i + 1]
        P2 = row[P_DCM + 3 * i + 2]
        l[i] = P0 * x0 + P1 * x1 + P2 * x2
        lp[i] = P0 * v0 + P1 * v1 + P2 * v2
    return m, cf, sf, ct, st


@jit(inline="always")
def _add_point_mass(m, r, rp, mc, mcp, inertia, inertia_p):
    """A point mass ``m`` at ``r`` moving at ``r'`` (B frame): first moments, ``m r~ r~^T``
    and ``-m (r'~ r~ + r~ r'~)``."""
    rr = _dot(r, r)
    rpr = _dot(rp, r)
    for i in range(3):
        mc[i] += m * r[i]
        mcp[i] += m * rp[i]
        for j in range(3):
            inertia[i, j] += m * ((rr if i == j else 0.0) - r[i] * r[j])
            inertia_p[i, j] -= m * (rp[i] * r[j] + r[i] * rp[j] - (2.0 * rpr if i == j else 0.0))


@jit(inline="always")
def _mass_rates(y, model, ws, first):
    """Split the flow over the propellant masses in proportion to their current masses into
    the workspace; returns the system mass rate [kg/s]."""
    hub, tank, pend, smds = model.hub, model.tank, model.pend, model.smds
    flow = hub[H_LEAK]
    if hub[H_THRUST_ON] != 0.0:
        if (not first) or hub[H_LAG] == 0.0:
            flow += hub[H_THRUSTER_FLOW]
    if tank.shape[0] == 0:
        return 0.0
    m_T = y[int(tank[0, T_OFFSET])]
    if m_T < 0.0:
        m_T = 0.0
    total = m_T
    for k in range(pend.shape[0]):
        total += y[int(pend[k, P_OFFSET]) + 4]
    for k in range(smds.shape[0]):
        total += y[int(smds[k, S_OFFSET]) + 2]
    if total <= 0.0:
        flow = 0.0
        total = 1.0
    ws.scalars[W_TANK_MDOT] = -m_T / total * flow
    for k in range(pend.shape[0]):
        ws.pend[k, PW_MDOT] = -y[int(pend[k, P_OFFSET]) + 4] / total * flow
    for k in range(smds.shape[0]):
        ws.smd[k, SW_MDOT] = -y[int(smds[k, S_OFFSET]) + 2] / total * flow
    return -flow


@jit(inline="always")
def _mass_properties(y, model, ws, mdot_sc):
    """System mass; writes c (``V_C``), c' with Basilisk's ``-mdot c / m^2`` (``V_CP``), [I]
    (``M_INERTIA``) and [I'] (``M_INERTIA_P``)."""
    hub, tank, pend, smds = model.hub, model.tank, model.pend, model.smds
    mats, vecs = ws.mats, ws.vecs
    c, cp = vecs[V_C], vecs[V_CP]
    inertia, inertia_p = mats[M_INERTIA], mats[M_INERTIA_P]
    r, rp, l, lp = vecs[V_R], vecs[V_RP], vecs[V_L], vecs[V_LP]
    m = hub[H_MASS]
    for i in range(3):
        c[i] = 0.0
        cp[i] = 0.0
        for j in range(3):
            inertia[i, j] = hub[H_INERTIA + 3 * i + j]
            inertia_p[i, j] = 0.0
    for k in range(tank.shape[0]):
        m_T = y[int(tank[k, T_OFFSET])]
        if m_T < 0.0:
            m_T = 0.0
        R = tank[k, T_RADIUS]
        for i in range(3):
            r[i] = tank[k, T_R + i]
            rp[i] = 0.0
        m += m_T
        _add_point_mass(m_T, r, rp, c, cp, inertia, inertia_p)
        for i in range(3):
            inertia[i, i] += 0.4 * m_T * R * R
    for k in range(pend.shape[0]):
        m_P, cf, sf, ct, st = _pend_geometry(pend[k], y, l, lp)
        trig = ws.pend[k, PW_TRIG : PW_TRIG + 4]
        trig[0] = cf
        trig[1] = sf
        trig[2] = ct
        trig[3] = st
        for i in range(3):
            r[i] = l[i] + pend[k, P_D + i]
        m += m_P
        _add_point_mass(m_P, r, lp, c, cp, inertia, inertia_p)
    for k in range(smds.shape[0]):
        s = smds[k]
        o = int(s[S_OFFSET])
        rho, rhod, m_s = y[o], y[o + 1], y[o + 2]
        for i in range(3):
            r[i] = s[S_R_P + i] + rho * s[S_AXIS + i]
            rp[i] = rhod * s[S_AXIS + i]
        m += m_s
        _add_point_mass(m_s, r, rp, c, cp, inertia, inertia_p)
    for i in range(3):
        c[i] = c[i] / m
        cp[i] = cp[i] / m - mdot_sc * c[i] / m / m
    return m


@jit(inline="always")
def _hub_rows(omega, m, mdot_sc, vecs, mats):
    """``A = m I``, ``B = -m c~``, ``C = m c~``, ``D = [I]``; the velocity-product and
    mass-rate terms of ``v_tr``, ``-omega x [I] omega - [I'] omega`` of ``v_rot``."""
    A, Bm, Cm, D = mats[M_A], mats[M_B], mats[M_C], mats[M_D]
    inertia, inertia_p = mats[M_INERTIA], mats[M_INERTIA_P]
    c, cp, v_tr, v_rot = vecs[V_C], vecs[V_CP], vecs[V_TR], vecs[V_ROT]
    tmp, tmp2, tmp3 = vecs[V_TMP], vecs[V_TMP2], vecs[V_TMP3]
    for i in range(3):
        for j in range(3):
            A[i, j] = m if i == j else 0.0
            Bm[i, j] = 0.0
            Cm[i, j] = 0.0
            D[i, j] = inertia[i, j]
    c0, c1, c2 = c[0], c[1], c[2]
    Bm[0, 1] = m * c2
    Bm[0, 2] = -m * c1
    Bm[1, 0] = -m * c2
    Bm[1, 2] = m * c0
    Bm[2, 0] = m * c1
    Bm[2, 1] = -m * c0
    for i in range(3):
        for j in range(3):
            Cm[i, j] = -Bm[i, j]
    _cross(omega, cp, tmp)  # omega x c'
    _cross(omega, c, tmp2)  # omega x c
    _cross(omega, tmp2, tmp3)  # omega x (omega x c)
    for i in range(3):
        v_tr[i] = -2.0 * m * tmp[i] - m * tmp3[i] - 2.0 * mdot_sc * (cp[i] + tmp2[i])
    _matvec(inertia, omega, tmp)
    _cross(omega, tmp, tmp2)
    _matvec(inertia_p, omega, tmp)
    for i in range(3):
        v_rot[i] = -tmp2[i] - tmp[i]


@jit(inline="always")
def _tank_terms(model, ws, omega, dyn_mdot):
    """The tank's depletion torque ``-[I_T]' omega`` (zero when ``dyn_mdot`` is 0)."""
    hub, tank = model.hub, model.tank
    v_rot = ws.vecs[V_ROT]
    if dyn_mdot == 0.0:  # update_only: the term is zero
        return
    for k in range(tank.shape[0]):
        R = tank[k, T_RADIUS]
        r = tank[k, T_R : T_R + 3]
        full = hub[H_FULL_RATE] != 0.0
        rr = _dot(r, r)
        for i in range(3):
            acc = 0.0
            for j in range(3):
                ip = 0.4 * dyn_mdot * R * R if i == j else 0.0
                if full:
                    ip += dyn_mdot * ((rr if i == j else 0.0) - r[i] * r[j])
                acc += ip * omega[j]
            v_rot[i] -= acc


@jit(inline="always")
def _pendulum_terms(y, model, ws, omega, g_B):
    """The spherical pendulum: ``a, b, c`` of phi and theta into ``ws.pend`` and its blocks."""
    pend = model.pend
    mats, vecs = ws.mats, ws.vecs
    A, Bm, Cm, D = mats[M_A], mats[M_B], mats[M_C], mats[M_D]
    v_tr, v_rot = vecs[V_TR], vecs[V_ROT]
    l, lp, r = vecs[V_L], vecs[V_LP], vecs[V_R]
    tmp, tmp2, tmp3 = vecs[V_TMP], vecs[V_TMP2], vecs[V_TMP3]
    q, e_phi, e_th, p02p = vecs[V_Q], vecs[V_E_PHI], vecs[V_E_TH], vecs[V_P02P]
    L_T, wwd, inner = vecs[V_LT], vecs[V_WWD], vecs[V_INNER]
    for k in range(pend.shape[0]):
        row = pend[k]
        w = ws.pend[k]
        o = int(row[P_OFFSET])
        phid, thd = y[o + 2], y[o + 3]
        # l, l' and the angles' cosines and sines as the mass properties left them
        m = y[o + 4]
        cf, sf, ct, st = w[PW_TRIG], w[PW_TRIG + 1], w[PW_TRIG + 2], w[PW_TRIG + 3]
        L = row[P_LENGTH]
        L2 = L * L
        dd = row[P_DAMPING]
        d = row[P_D : P_D + 3]
        for i in range(3):
            r[i] = d[i] + l[i]
            tmp[i] = m * g_B[i] - dd * lp[i]
        _cross(l, tmp, L_T)
        _cross(omega, d, tmp)
        _cross(omega, tmp, wwd)
        _cross(omega, l, tmp)
        _cross(omega, tmp, tmp2)
        _cross(omega, lp, tmp)
        for i in range(3):
            inner[i] = 2.0 * tmp[i] + tmp2[i]
        # phi: p03 is column 2 of [B P0]
        for i in range(3):
            tmp3[i] = row[P_DCM + 3 * i + 2]
        _cross(tmp3, l, tmp)  # p03 x l
        den = L2 * ct * ct
        for i in range(3):
            tmp2[i] = l[i] + d[i]
        for i in range(3):
            w[PW_A_PHI + i] = -tmp[i] / den
        _cross(tmp, tmp2, e_phi)  # (p03 x l) x (l + d), e_phi as scratch
        for i in range(3):
            w[PW_B_PHI + i] = e_phi[i] / den
        _cross(l, wwd, tmp)
        s1 = _dot(tmp3, tmp)
        _cross(l, inner, tmp)
        s2 = _dot(tmp3, tmp)
        c_phi = (-m * s1 + _dot(tmp3, L_T) + 2.0 * m * L2 * phid * thd * ct * st - m * s2) / (m * L2 * ct * ct)
        w[PW_C_PHI] = c_phi
        # theta: p02' = [B P0] (-sin phi, cos phi, 0)
        for i in range(3):
            p02p[i] = row[P_DCM + 3 * i] * -sf + row[P_DCM + 3 * i + 1] * cf
        _cross(p02p, l, tmp)  # p02' x l
        for i in range(3):
            w[PW_A_TH + i] = -tmp[i] / L2
        _cross(tmp, tmp2, e_th)
        for i in range(3):
            w[PW_B_TH + i] = e_th[i] / L2
        _cross(l, wwd, tmp)
        s1 = _dot(p02p, tmp)
        _cross(l, inner, tmp)
        s2 = _dot(p02p, tmp)
        c_th = (-m * s1 + _dot(p02p, L_T) - m * L2 * phid * phid * ct * st - m * s2) / (m * L2)
        w[PW_C_TH] = c_th
        for i in range(3):
            p1 = row[P_DCM + 3 * i]
            p2 = row[P_DCM + 3 * i + 1]
            p3 = row[P_DCM + 3 * i + 2]
            e_phi[i] = sf * ct * p1 - cf * ct * p2
            e_th[i] = cf * st * p1 + sf * st * p2 + ct * p3
            q[i] = ((-cf * ct * p1 - sf * ct * p2) * phid * phid
                    + (-cf * ct * p1 - sf * ct * p2 + st * p3) * thd * thd
                    + (2.0 * sf * st * p1 - 2.0 * cf * st * p2) * phid * thd
                    - e_phi[i] * c_phi - e_th[i] * c_th)
        mL = m * L
        _cross(r, e_phi, tmp)  # rf
        _cross(r, e_th, tmp2)  # rt
        for i in range(3):
            for j in range(3):
                ap, bp = w[PW_A_PHI + j], w[PW_B_PHI + j]
                at, bt = w[PW_A_TH + j], w[PW_B_TH + j]
                A[i, j] += -mL * (e_phi[i] * ap + e_th[i] * at)
                Bm[i, j] += -mL * (e_phi[i] * bp + e_th[i] * bt)
                Cm[i, j] += -mL * (tmp[i] * ap + tmp2[i] * at)
                D[i, j] += -mL * (tmp[i] * bp + tmp2[i] * bt)
            v_tr[i] += -mL * q[i]
        _cross(r, lp, tmp)
        _cross(omega, tmp, tmp2)
        _cross(r, q, tmp3)
        for i in range(3):
            v_rot[i] += -m * (tmp2[i] + L * tmp3[i])


@jit(inline="always")
def _smd_terms(y, model, ws, omega, g_B):
    """Every spring-mass-damper: ``b = p x r`` and ``c`` into ``ws.smd`` and its blocks."""
    smds = model.smds
    mats, vecs = ws.mats, ws.vecs
    A, Bm, Cm, D = mats[M_A], mats[M_B], mats[M_C], mats[M_D]
    v_tr, v_rot = vecs[V_TR], vecs[V_ROT]
    r, rp = vecs[V_R], vecs[V_RP]
    tmp, tmp2 = vecs[V_TMP], vecs[V_TMP2]
    for k in range(smds.shape[0]):
        s = smds[k]
        w = ws.smd[k]
        o = int(s[S_OFFSET])
        rho, rhod, m = y[o], y[o + 1], y[o + 2]
        p = s[S_AXIS : S_AXIS + 3]
        for i in range(3):
            r[i] = s[S_R_P + i] + rho * p[i]
            rp[i] = rhod * p[i]
        b = w[SW_B : SW_B + 3]
        _cross(p, r, b)
        _cross(omega, rp, tmp)
        t1 = _dot(p, tmp)
        _cross(omega, r, tmp)
        _cross(omega, tmp, tmp2)
        t2 = _dot(p, tmp2)
        pg = p[0] * (m * g_B[0]) + p[1] * (m * g_B[1]) + p[2] * (m * g_B[2])
        c = (pg - s[S_K] * rho - s[S_C] * rhod - 2.0 * m * t1 - m * t2) / m
        w[SW_C] = c
        for i in range(3):
            for j in range(3):
                A[i, j] += m * p[i] * -p[j]
                Bm[i, j] += m * p[i] * b[j]
                Cm[i, j] += -m * b[i] * -p[j]
                D[i, j] += -m * b[i] * b[j]
            v_tr[i] += -m * c * p[i]
        _cross(r, rp, tmp)
        _cross(omega, tmp, tmp2)
        for i in range(3):
            v_rot[i] += -m * tmp2[i] + m * c * b[i]


@jit(inline="always")
def _derivatives(y, model, ws, ydot):
    """Hub derivatives, then every effector's (``rddot`` passed back through N)."""
    tank, pend, smds = model.tank, model.pend, model.smds
    mats, vecs = ws.mats, ws.vecs
    BN = mats[M_BN]
    rddot, wdot, tmp = vecs[V_RDDOT], vecs[V_WDOT], vecs[V_TMP]
    _hub_derivatives(y, BN, rddot, wdot, tmp, ydot)
    _matvec(BN, tmp, rddot)  # the hub acceleration passed back through N, as the reference path does
    for k in range(tank.shape[0]):
        ydot[int(tank[k, T_OFFSET])] = ws.scalars[W_TANK_MDOT]
    for k in range(pend.shape[0]):
        w = ws.pend[k]
        o = int(pend[k, P_OFFSET])
        ydot[o] = y[o + 2]
        ydot[o + 1] = y[o + 3]
        ydot[o + 2] = _dot(w[PW_A_PHI : PW_A_PHI + 3], rddot) + _dot(w[PW_B_PHI : PW_B_PHI + 3], wdot) + w[PW_C_PHI]
        ydot[o + 3] = _dot(w[PW_A_TH : PW_A_TH + 3], rddot) + _dot(w[PW_B_TH : PW_B_TH + 3], wdot) + w[PW_C_TH]
        ydot[o + 4] = w[PW_MDOT]
    for k in range(smds.shape[0]):
        w = ws.smd[k]
        o = int(smds[k, S_OFFSET])
        ydot[o] = y[o + 1]
        ydot[o + 1] = -_dot(smds[k, S_AXIS : S_AXIS + 3], rddot) + _dot(w[SW_B : SW_B + 3], wdot) + w[SW_C]
        ydot[o + 2] = w[SW_MDOT]


# ---------------------------------------------------------------------- kernels
@jit(nrt=False)
def rhs(t, y, args, ydot):
    """Variable-mass BSM derivative evaluation (``docs/design/variable_mass.md``), compiled."""
    model, ws = args
    hub = model.hub
    mats, vecs = ws.mats, ws.vecs
    first = ws.scalars[W_N_EVAL] == 0.0
    ws.scalars[W_N_EVAL] += 1.0
    omega = y[Y_OMEGA : Y_OMEGA + 3]
    BN = mats[M_BN]
    _mrp_to_dcm(y[Y_SIGMA : Y_SIGMA + 3], BN)
    mdot_sc = _mass_rates(y, model, ws, first)
    dyn_mdot = ws.scalars[W_TANK_MDOT]
    if hub[H_UPDATE_ONLY] != 0.0:
        mdot_sc = 0.0
        dyn_mdot = 0.0
    m = _mass_properties(y, model, ws, mdot_sc)
    c = vecs[V_C]
    tmp = vecs[V_TMP]
    g_N, g_B = vecs[V_G_N], vecs[V_G_B]
    gravity_at_com(y, hub[H_MU], BN, c, tmp, g_N, g_B)
    _hub_rows(omega, m, mdot_sc, vecs, mats)
    _tank_terms(model, ws, omega, dyn_mdot)
    _pendulum_terms(y, model, ws, omega, g_B)
    _smd_terms(y, model, ws, omega, g_B)
    v_tr, v_rot, tmp2 = vecs[V_TR], vecs[V_ROT], vecs[V_TMP2]
    for i in range(3):
        tmp[i] = m * g_B[i]  # F_g_B
        v_tr[i] += tmp[i] + hub[H_F_B + i]
    _cross(c, tmp, tmp2)
    for i in range(3):
        v_rot[i] += tmp2[i] + hub[H_TAU_B + i]
    _schur_solve(mats[M_A], mats[M_B], mats[M_C], mats[M_D], v_tr, v_rot, mats[M_AINV], mats[M_T1], mats[M_T2],
                 mats[M_SCHUR_INV], tmp, vecs[V_RDDOT], vecs[V_WDOT])
    _derivatives(y, model, ws, ydot)


def propagate(bsm, y0: np.ndarray, dt: float, n_steps: int, record_every: int = 1):
    """RK4 of the compiled kernel with the shared fixed-step driver.

    Parameters
    ----------
    bsm : VarMassBsm
    y0 : ndarray, shape (n,)
        Initial state (layout of :class:`.varmass.VarMassBsm`).
    dt : float
        Step [s].
    n_steps : int
    record_every : int
        Record every this many steps (plus t = 0); 0: only the final state.

    Returns
    -------
    times (k,), states (k, n)
    """
    from ...integrator import propagate_fixed_step

    model = pack(bsm)
    args = VarMassArgs(model, workspace(model))
    t, s, _, _ = propagate_fixed_step(rhs, post_step, y0, dt, n_steps, record_every, args, compiled=True,
                                      state_names=bsm.state_names(), engine="bsm-varmass", progress=False)
    return t, s
