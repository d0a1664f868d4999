"""Variable-mass spacecraft on MuJoCo: dry hub, depleting tank load, spherical pendulum,
spring-mass-dampers and a thruster (scenarioCompareVariableMass's MuJoCo side).

The model (:func:`varmass_spec`, built from a
:class:`~dyncompare.spacecraft.propulsion.VarMassSpacecraft`):

* ``hub``: free joint ``hub_free``, dry mass and principal inertia, CoM at the origin B;
* ``tank_load``: child of the hub at the tank centre, no joint (welded), mass ``m_T``, inertia
  ``(2/5) m_T R^2 I3`` about its CoM (the tank centre);
* ``pendulum``: child of the hub at the tank centre, frame P0 (axes ``p01, p02, p03``), hinge
  ``pendulum_phi`` about P0 z then hinge ``pendulum_theta`` about the rotated y, bob (point mass)
  at local ``(L, 0, 0)``: bob ``l = L Rz(phi) Ry(theta) x = L (c_phi c_theta, s_phi c_theta,
  -s_theta)`` in P0, the BSM's convention, so ``phi, theta`` and their rates are the same states;
* ``smd<i>``: child of the hub at the tank centre, slide ``smd<i>_rho`` along the axis, joint
  stiffness ``k`` and damping ``c`` (``springref`` 0: rest at the tank centre), point mass.

State ``y = [qpos (nq), qvel (nv), masses, (r_O, v_O)]``: MuJoCo's coordinates, then the
depleting masses in the BSM's order (tank load, pendulum, each damper), then in the
``com_relative`` frame the frame origin. The masses are integrated by the shared RK4 with the
BSM's depletion law (the same arithmetic): every propellant mass ``m_k' = -(m_k / M) mdot_f``.

At every right-hand-side evaluation (:func:`varmass_rhs`) the model's mass properties are
rewritten from the mass states: ``body_mass`` and ``body_inertia`` of the tank load and the
slosh bodies, and ``body_subtreemass`` of every body (``mj_comPos`` divides by it; it is what
``mj_setConst`` would fill). Each depleting mass is its own body whose CoM is fixed in that
body (``body_ipos``, ``body_iquat`` never change), so these three arrays are all that moves.
Of what else ``mj_setConst`` fills, only ``dof_M0`` enters the smooth dynamics (the mass-matrix assembly, ``mj_makeM``, copies it
into the diagonal of M for "simple" dofs); this model has none (the hub has children; checked
when built). The point-mass bodies compile with a placeholder inertia (MuJoCo's compiler refuses a moving
body without one) that is set to exactly 0 before any evaluation.

Loads: gravity per body at its CoM (``gravity="per_body"``, as the multibody engine) or the
field at the system CoM for every body (``"uniform"``, the BSM's model); the thrust as a force
at the thruster location (``xfrc_applied`` of the hub: force + its moment about the hub CoM);
the pendulum's damping force ``-d l'`` on the bob as its generalized force on the two hinges
(``qfrc_applied``: ``-d L^2 cos^2(theta) phi_dot``, ``-d L^2 theta_dot``; exact, MuJoCo's joint
damping is constant and cannot carry the ``cos^2``); with ``update_only=False`` the BSM's
mass-rate terms as a generalized force on the free joint (``qfrc_applied``, see
:func:`mass_rate_load` and docs/design/variable_mass.md, "MuJoCo side").

The kernel is written once in numba-compatible pieces: the reference path runs their Python
originals between the ``mujoco`` bindings' calls, the compiled path the same pieces compiled
with MuJoCo's C API in between (:mod:`.capi`); both give bit-identical derivatives. The MuJoCo
calls are the smooth-dynamics subset of :mod:`.kernels` (``mj_kinematics``, ``mj_comPos``,
``mj_makeM``, ``mj_factorM``, loads, ``mj_comVel``, ``mj_passive``, ``mj_rne``,
``mj_fwdAcceleration``; ``qvel' = qacc_smooth``), checked by :func:`.kernels.check_smooth_only`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from ...attitude import mrp_to_quaternion, quaternion_to_mrp
from ...case import hub_origin_state
from ...jit import JIT_ENABLED, jit
from ...spacecraft.propulsion import VarMassSpacecraft
from . import capi
from .kernels import check_smooth_only
from .spec_parts import HUB_BODY, dcm_to_mujoco_quat, frame_values, free_hub_spec

TANK_BODY = "tank_load"
PENDULUM_BODY = "pendulum"
PENDULUM_JOINTS = ("pendulum_phi", "pendulum_theta")

#: inertia [kg m^2] the point-mass bodies compile with; set to 0 in the compiled model
_PLACEHOLDER_INERTIA = 1.0e-6

# par (float parameters) slots -------------------------------------------------------------
P_MU = 0
P_R = 1  # tank radius
P_L = 2  # pendulum length
P_DAMP = 3  # pendulum damping d
P_FLOW_THR = 4  # thruster mass flow
P_LEAK = 5  # leak (incl. the thruster's flow with use_thruster False)
P_THRUST_ON = 6
P_FIRST_ZERO = 7  # first_stage_zero_flow
P_UPDATE_ONLY = 8
P_FULL_INERTIA = 9  # tank_inertia_rate == "full"
P_UNIFORM = 10  # gravity == "uniform"
P_COM_REL = 11  # frame == "com_relative"
P_HAS_TANK = 12
P_HAS_PEND = 13
P_F_B = 14  # thrust vector in B (3)
P_R_TH = 17  # thruster location from the hub CoM, B (3)
P_R_T = 20  # tank centre from B (3)
P_M_HUB = 23
N_PAR = 24


def smd_joint_name(i: int) -> str:
    """Slide joint of spring-mass-damper ``i``."""
    return f"smd{i}_rho"


def varmass_spec(sc: VarMassSpacecraft) -> mujoco.MjSpec:
    """The uncompiled MuJoCo spec of ``sc`` at its initial masses (module docstring).

    Raises
    ------
    ValueError
        If ``sc`` is not a :class:`VarMassSpacecraft`.
    """
    if not isinstance(sc, VarMassSpacecraft):
        raise ValueError(f"sc must be a VarMassSpacecraft, got {type(sc).__name__}")
    spec, hub = free_hub_spec("varmass", sc.dry_mass, [0.0, 0.0, 0.0])
    # principal moments, not fullinertia: MjSpec (MuJoCo 3.11) compiles a diagonal fullinertia
    # to sorted moments with an identity iquat, e.g. diag(1200, 2000, 1900) -> (2000, 1900, 1200)
    hub.inertia = [float(x) for x in sc.dry_inertia_B]
    if sc.tank is None:
        return spec
    r_T = frame_values(sc.tank.r_TB_B)
    tank = hub.add_body(name=TANK_BODY, pos=r_T)
    tank.explicitinertial = True
    tank.mass = sc.load_mass
    tank.ipos = [0.0, 0.0, 0.0]
    tank.inertia = [max(0.4 * sc.load_mass * sc.tank.radius**2, _PLACEHOLDER_INERTIA)] * 3
    if sc.pendulum is not None:
        p = sc.pendulum
        body = hub.add_body(name=PENDULUM_BODY, pos=r_T, quat=frame_values(dcm_to_mujoco_quat(p.dcm_B_P0.T)))
        body.explicitinertial = True
        body.mass = p.mass
        body.ipos = [p.length, 0.0, 0.0]
        body.inertia = [_PLACEHOLDER_INERTIA] * 3
        body.add_joint(name=PENDULUM_JOINTS[0], type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, 1.0])
        body.add_joint(name=PENDULUM_JOINTS[1], type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 1.0, 0.0])
    for i, s in enumerate(sc.smds):
        body = hub.add_body(name=f"smd{i}", pos=r_T)
        body.explicitinertial = True
        body.mass = s.mass
        body.ipos = [0.0, 0.0, 0.0]
        body.inertia = [_PLACEHOLDER_INERTIA] * 3
        body.add_joint(name=smd_joint_name(i), type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[float(a) for a in s.axis],
                       stiffness=[s.k, 0.0, 0.0], damping=[s.c, 0.0, 0.0], springref=0.0)
    return spec


def varmass_model(sc: VarMassSpacecraft) -> mujoco.MjModel:
    """Compiled :func:`varmass_spec`, the point-mass bodies' placeholder inertia set to 0."""
    model = varmass_spec(sc).compile()
    if sc.tank is not None and np.any(model.dof_simplenum > 0):  # pragma: no cover - the hub has children
        # mj_makeM fills M of "simple" dofs from the mj_setConst constant dof_M0, which the
        # per-evaluation mass rewrite does not update
        raise RuntimeError("variable-mass model has simple dofs; their mass matrix would be stale")
    for name in [PENDULUM_BODY] + [f"smd{i}" for i in range(len(sc.smds))]:
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0:
            model.body_inertia[model.body(name).id] = 0.0
    return model


# ------------------------------------------------------------------------------------------
# kernel arguments


class _Fields(NamedTuple):
    m_addr: int
    d_addr: int
    qpos: np.ndarray
    qvel: np.ndarray
    qacc_smooth: np.ndarray
    qfrc_bias: np.ndarray
    xpos: np.ndarray
    xipos: np.ndarray
    xmat: np.ndarray
    xfrc: np.ndarray
    qfrc_applied: np.ndarray
    body_mass: np.ndarray  # live model views: rewritten every evaluation
    body_inertia: np.ndarray
    body_subtreemass: np.ndarray
    body_parentid: np.ndarray
    body_ipos: np.ndarray
    par: np.ndarray  # N_PAR float parameters (P_* slots)
    P: np.ndarray  # (3, 3) pendulum P0 axes in B (columns)
    smd_axis: np.ndarray  # (n_smd, 3)
    mass_body: np.ndarray  # body of each mass state (tank, pendulum, dampers)
    hub: int
    pend_qpos: int  # qpos of phi (theta next)
    pend_dof: int
    smd_qpos: np.ndarray
    smd_dof: np.ndarray
    o_mass: int  # first mass state in y
    n_eval: np.ndarray  # (1,) int64 evaluation counter (first_stage_zero_flow)
    scratch: np.ndarray  # (8,) float: mass rates / extras of the latest evaluation


class VarMassArgs(_Fields):
    """Kernel arguments by name (keeps its ``mjModel`` / ``mjData`` alive: ``_model``, ``_data``)."""


# ------------------------------------------------------------------------------------------
# the kernel, in pieces (compiled; their .py_func is the reference path)


@jit(nrt=False)
def mass_rates(y, a, ydot):
    """Propellant mass rates into ``ydot`` and the model's mass properties from ``y``.

    Flow ``mdot_f`` = leak + thruster flow (zero at the very first evaluation with
    ``first_stage_zero_flow``); each propellant mass ``m_k' = -(m_k / M) mdot_f`` with ``M``
    the propellant (the tank load read as ``max(m_T, 0)``; an empty tank stops the flow). Writes
    ``body_mass``, the tank load's ``body_inertia`` and every ``body_subtreemass``. Returns the
    system mass rate ``-mdot_f`` [kg/s].
    """
    par = a.par
    o = a.o_mass
    n_m = a.mass_body.shape[0]
    first = a.n_eval[0] == 0
    a.n_eval[0] += 1
    flow = par[P_LEAK]
    if par[P_THRUST_ON] != 0.0 and not (first and par[P_FIRST_ZERO] != 0.0):
        flow += par[P_FLOW_THR]
    mdot_sc = 0.0
    if par[P_HAS_TANK] != 0.0:
        m_T = max(y[o], 0.0)
        s = 0.0
        for k in range(1, n_m):
            s += y[o + k]
        total = m_T + s
        if total <= 0.0:
            flow = 0.0
            total = 1.0
        ydot[o] = -m_T / total * flow
        for k in range(1, n_m):
            ydot[o + k] = -y[o + k] / total * flow
        mdot_sc = -flow
        bm = a.body_mass
        bm[a.mass_body[0]] = m_T
        ti = 0.4 * m_T * (par[P_R] * par[P_R])  # as the BSM: (0.4 m) R**2
        for j in range(3):
            a.body_inertia[a.mass_body[0], j] = ti
        for k in range(1, n_m):
            bm[a.mass_body[k]] = y[o + k]
        a.scratch[0] = ydot[o]
    sub = a.body_subtreemass
    nb = sub.shape[0]
    for i in range(nb):
        sub[i] = a.body_mass[i]
    for i in range(nb - 1, 0, -1):
        sub[a.body_parentid[i]] += sub[i]
    return mdot_sc


@jit(nrt=False)
def load_state(y, a):
    """``qpos``, ``qvel`` from ``y``, the free-joint quaternion divided by its norm (a copy)."""
    qpos, qvel = a.qpos, a.qvel
    nq, nv = qpos.shape[0], qvel.shape[0]
    for i in range(nq):
        qpos[i] = y[i]
    for i in range(nv):
        qvel[i] = y[nq + i]
    n = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    for j in range(4):
        qpos[3 + j] = y[3 + j] / n


@jit(nrt=False)
def mass_rate_load(y, a, mdot_sc):
    """The BSM's mass-rate terms (``update_only=False``; nothing otherwise) as a hub force
    ``dF`` at B and a hub torque ``dT``, both in B (kept in ``scratch[2:8]``), into the free
    joint's ``qfrc_applied`` (world force at the body origin B, body-frame torque):

    ``dF = 2 (mdot/m) w x c - 2 mdot (c' + w x c)``, with ``c' = sum m_k r_k' / m - mdot c / m^2``
    (the BSM's ``v_tr`` with its ``c'`` less the constant-mass ``-2 m w x c'_kin``);
    ``dT = -[I_T]' w``, ``[I_T]' = (2/5) m_T' R^2 I3 + m_T' (r_T.r_T I3 - r_T r_T^T)`` (the
    parallel-axis part only with ``tank_inertia_rate="full"``). The masses and the positions
    ``r_k`` / rates ``r_k'`` (B frame) are those of the state, as the BSM computes them.
    """
    par = a.par
    if par[P_UPDATE_ONLY] != 0.0 or par[P_HAS_TANK] == 0.0:
        return
    out = a.scratch[2:8]
    o = a.o_mass
    wx, wy, wz = y[a.qpos.shape[0] + 3], y[a.qpos.shape[0] + 4], y[a.qpos.shape[0] + 5]
    m = par[P_M_HUB]
    cx, cy, cz = 0.0, 0.0, 0.0
    px, py, pz = 0.0, 0.0, 0.0
    rTx, rTy, rTz = par[P_R_T], par[P_R_T + 1], par[P_R_T + 2]
    m_T = max(y[o], 0.0)
    m += m_T
    cx += m_T * rTx
    cy += m_T * rTy
    cz += m_T * rTz
    k = 1
    nq = a.qpos.shape[0]
    if par[P_HAS_PEND] != 0.0:
        L = par[P_L]
        phi, th = y[a.pend_qpos], y[a.pend_qpos + 1]
        phid, thd = y[nq + a.pend_dof], y[nq + a.pend_dof + 1]
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        u0, u1, u2 = L * cf * ct, L * sf * ct, -L * st
        v0, v1, v2 = (L * (-phid * sf * ct - thd * cf * st), L * (phid * cf * ct - thd * sf * st), -L * thd * ct)
        P = a.P
        mp = y[o + k]
        m += mp
        cx += mp * (rTx + P[0, 0] * u0 + P[0, 1] * u1 + P[0, 2] * u2)
        cy += mp * (rTy + P[1, 0] * u0 + P[1, 1] * u1 + P[1, 2] * u2)
        cz += mp * (rTz + P[2, 0] * u0 + P[2, 1] * u1 + P[2, 2] * u2)
        px += mp * (P[0, 0] * v0 + P[0, 1] * v1 + P[0, 2] * v2)
        py += mp * (P[1, 0] * v0 + P[1, 1] * v1 + P[1, 2] * v2)
        pz += mp * (P[2, 0] * v0 + P[2, 1] * v1 + P[2, 2] * v2)
        k += 1
    for i in range(a.smd_qpos.shape[0]):
        ms = y[o + k + i]
        rho, rhod = y[a.smd_qpos[i]], y[nq + a.smd_dof[i]]
        ax, ay, az = a.smd_axis[i, 0], a.smd_axis[i, 1], a.smd_axis[i, 2]
        m += ms
        cx += ms * (rTx + rho * ax)
        cy += ms * (rTy + rho * ay)
        cz += ms * (rTz + rho * az)
        px += ms * rhod * ax
        py += ms * rhod * ay
        pz += ms * rhod * az
    cx, cy, cz = cx / m, cy / m, cz / m
    f = mdot_sc / m / m
    qx, qy, qz = px / m - f * cx, py / m - f * cy, pz / m - f * cz  # the BSM's c'
    wcx, wcy, wcz = wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx
    g = 2.0 * mdot_sc / m
    out[0] = g * wcx - 2.0 * mdot_sc * (qx + wcx)
    out[1] = g * wcy - 2.0 * mdot_sc * (qy + wcy)
    out[2] = g * wcz - 2.0 * mdot_sc * (qz + wcz)
    mdT = a.scratch[0]  # the tank load's rate of this evaluation
    ic = 0.4 * mdT * par[P_R] * par[P_R]
    ipx, ipy, ipz = ic * wx, ic * wy, ic * wz
    if par[P_FULL_INERTIA] != 0.0:
        rr = rTx * rTx + rTy * rTy + rTz * rTz
        rw = rTx * wx + rTy * wy + rTz * wz
        ipx += mdT * (rr * wx - rTx * rw)
        ipy += mdT * (rr * wy - rTy * rw)
        ipz += mdT * (rr * wz - rTz * rw)
    out[3] = -ipx
    out[4] = -ipy
    out[5] = -ipz
    xmat, qfrc, h = a.xmat, a.qfrc_applied, a.hub
    for r in range(3):
        qfrc[r] = xmat[h, 3 * r] * out[0] + xmat[h, 3 * r + 1] * out[1] + xmat[h, 3 * r + 2] * out[2]
        qfrc[3 + r] = out[3 + r]


@jit(nrt=False)
def apply_loads(y, a):
    """Zero ``xfrc_applied`` / ``qfrc_applied``, then the thrust and the pendulum damping
    (after the position stage)."""
    par = a.par
    xfrc, xipos, xmat, qfrc = a.xfrc, a.xipos, a.xmat, a.qfrc_applied
    bm = a.body_mass
    nb = xfrc.shape[0]
    nq, nv = a.qpos.shape[0], a.qvel.shape[0]
    for i in range(nb):
        for j in range(6):
            xfrc[i, j] = 0.0
    for i in range(nv):
        qfrc[i] = 0.0
    h = a.hub
    if par[P_THRUST_ON] != 0.0:
        # force at r_Th: world force at the hub CoM plus R ((r_Th - ipos) x F_B)
        fbx, fby, fbz = par[P_F_B], par[P_F_B + 1], par[P_F_B + 2]
        lx = par[P_R_TH] - a.body_ipos[h, 0]
        ly = par[P_R_TH + 1] - a.body_ipos[h, 1]
        lz = par[P_R_TH + 2] - a.body_ipos[h, 2]
        tx, ty, tz = ly * fbz - lz * fby, lz * fbx - lx * fbz, lx * fby - ly * fbx
        for r in range(3):
            xfrc[h, r] += xmat[h, 3 * r] * fbx + xmat[h, 3 * r + 1] * fby + xmat[h, 3 * r + 2] * fbz
            xfrc[h, 3 + r] += xmat[h, 3 * r] * tx + xmat[h, 3 * r + 1] * ty + xmat[h, 3 * r + 2] * tz
    if par[P_HAS_PEND] != 0.0 and par[P_DAMP] != 0.0:
        # damping force -d l' on the bob: generalized force J^T (-d J q') with J^T J = L^2 diag(cos^2, 1)
        L = par[P_L]
        ct = math.cos(y[a.pend_qpos + 1])
        qfrc[a.pend_dof] = -par[P_DAMP] * L * L * ct * ct * y[nq + a.pend_dof]
        qfrc[a.pend_dof + 1] = -par[P_DAMP] * L * L * y[nq + a.pend_dof + 1]


@jit(nrt=False)
def gravity_and_frame(y, a, ydot):
    """Gravity into ``xfrc_applied`` (after every other load), and the ``com_relative`` frame.

    Inertial frame: ``m_i g(xipos_i)`` per body, or ``m_i g(r_C)`` (uniform). ``com_relative``:
    the origin accelerates with ``a_O`` = total external force / ``M`` and every body gets
    ``-m_i a_O``; positions are ``r_O + xipos``. Uniform gravity then cancels identically
    (``a_O = g(r_C) + F_ng / M``, body force ``F_ng,i - m_i F_ng / M``, ``F_ng`` the
    non-gravitational loads): the 7000 km field never meets the newton-sized loads.
    """
    par = a.par
    xfrc, xipos, qfrc = a.xfrc, a.xipos, a.qfrc_applied
    bm = a.body_mass
    nb = xfrc.shape[0]
    o_f = a.qpos.shape[0] + a.qvel.shape[0] + a.mass_body.shape[0]
    com_rel = par[P_COM_REL] != 0.0
    mu = par[P_MU]
    uniform = par[P_UNIFORM] != 0.0
    ox, oy, oz = 0.0, 0.0, 0.0
    if com_rel:
        ox, oy, oz = y[o_f], y[o_f + 1], y[o_f + 2]
    mt, sx, sy, sz = 0.0, 0.0, 0.0, 0.0
    for i in range(1, nb):
        if bm[i] > 0.0:
            mt += bm[i]
            sx += bm[i] * xipos[i, 0]
            sy += bm[i] * xipos[i, 1]
            sz += bm[i] * xipos[i, 2]
    gx, gy, gz = 0.0, 0.0, 0.0
    if mu != 0.0 and uniform:
        px, py, pz = ox + sx / mt, oy + sy / mt, oz + sz / mt
        r = math.sqrt(px * px + py * py + pz * pz)
        r3 = r * r * r
        gx, gy, gz = (-px * mu) / r3, (-py * mu) / r3, (-pz * mu) / r3  # point_mass_acceleration
    fx, fy, fz = qfrc[0], qfrc[1], qfrc[2]  # non-gravitational external force (world)
    for i in range(1, nb):
        fx += xfrc[i, 0]
        fy += xfrc[i, 1]
        fz += xfrc[i, 2]
    if com_rel and uniform:
        axx, ayy, azz = fx / mt, fy / mt, fz / mt
        for i in range(1, nb):
            if bm[i] > 0.0:
                xfrc[i, 0] -= bm[i] * axx
                xfrc[i, 1] -= bm[i] * ayy
                xfrc[i, 2] -= bm[i] * azz
        axx, ayy, azz = gx + axx, gy + ayy, gz + azz
    else:
        for i in range(1, nb):
            if bm[i] > 0.0 and mu != 0.0:
                if not uniform:
                    px, py, pz = ox + xipos[i, 0], oy + xipos[i, 1], oz + xipos[i, 2]
                    r = math.sqrt(px * px + py * py + pz * pz)
                    r3 = r * r * r
                    gx, gy, gz = (-px * mu) / r3, (-py * mu) / r3, (-pz * mu) / r3
                xfrc[i, 0] += bm[i] * gx
                xfrc[i, 1] += bm[i] * gy
                xfrc[i, 2] += bm[i] * gz
                fx += bm[i] * gx
                fy += bm[i] * gy
                fz += bm[i] * gz
        if not com_rel:
            return
        axx, ayy, azz = fx / mt, fy / mt, fz / mt
        for i in range(1, nb):
            if bm[i] > 0.0:
                xfrc[i, 0] -= bm[i] * axx
                xfrc[i, 1] -= bm[i] * ayy
                xfrc[i, 2] -= bm[i] * azz
    ydot[o_f] = y[o_f + 3]
    ydot[o_f + 1] = y[o_f + 4]
    ydot[o_f + 2] = y[o_f + 5]
    ydot[o_f + 3] = axx
    ydot[o_f + 4] = ayy
    ydot[o_f + 5] = azz


@jit(nrt=False)
def finish(y, a, ydot):
    """``qpos' = qvel`` (quaternion: ``q (x) (0, w) / 2`` at the unit quaternion), ``qvel' = qacc_smooth``."""
    qpos, qacc = a.qpos, a.qacc_smooth
    nq, nv = qpos.shape[0], a.qvel.shape[0]
    for i in range(3):
        ydot[i] = y[nq + i]
    for i in range(7, nq):
        ydot[i] = y[nq + i - 1]
    qw, qx, qy, qz = qpos[3], qpos[4], qpos[5], qpos[6]
    wx, wy, wz = y[nq + 3], y[nq + 4], y[nq + 5]
    ydot[3] = -0.5 * (qx * wx + qy * wy + qz * wz)
    ydot[4] = 0.5 * (qw * wx + qy * wz - qz * wy)
    ydot[5] = 0.5 * (qw * wy - qx * wz + qz * wx)
    ydot[6] = 0.5 * (qw * wz + qx * wy - qy * wx)
    for i in range(nv):
        ydot[nq + i] = qacc[i]


def reference_rhs(t: float, y: np.ndarray, a: VarMassArgs, ydot: np.ndarray) -> None:
    """``dy/dt`` through the ``mujoco`` bindings (module docstring)."""
    m, d = a._model, a._data
    mdot_sc = mass_rates.py_func(y, a, ydot)
    load_state.py_func(y, a)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_makeM(m, d)
    mujoco.mj_factorM(m, d)
    apply_loads.py_func(y, a)
    mass_rate_load.py_func(y, a, mdot_sc)
    gravity_and_frame.py_func(y, a, ydot)
    mujoco.mj_comVel(m, d)
    mujoco.mj_passive(m, d)
    mujoco.mj_rne(m, d, 0, d.qfrc_bias)
    mujoco.mj_fwdAcceleration(m, d)
    finish.py_func(y, a, ydot)


def reference_post_step(y: np.ndarray, a: VarMassArgs) -> int:
    """Divide the free-joint quaternion of the completed state by its norm; returns 0."""
    n = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    if n > 0.0:
        for j in range(4):
            y[3 + j] = y[3 + j] / n
    return 0


if capi.AVAILABLE:

    @jit(nrt=False)
    def compiled_rhs(t, y, a, ydot):
        """:func:`reference_rhs` compiled, MuJoCo's C API in between the same pieces."""
        m = capi.as_voidptr(a.m_addr)
        d = capi.as_voidptr(a.d_addr)
        mdot_sc = mass_rates(y, a, ydot)
        load_state(y, a)
        capi.mj_kinematics(m, d)
        capi.mj_comPos(m, d)
        capi.mj_makeM(m, d)
        capi.mj_factorM(m, d)
        apply_loads(y, a)
        mass_rate_load(y, a, mdot_sc)
        gravity_and_frame(y, a, ydot)
        capi.mj_comVel(m, d)
        capi.mj_passive(m, d)
        capi.mj_rne(m, d, 0, capi.as_voidptr(a.qfrc_bias.ctypes.data))
        capi.mj_fwdAcceleration(m, d)
        finish(y, a, ydot)

    compiled_post_step = jit(nrt=False)(reference_post_step)
else:  # pragma: no cover - without numba
    compiled_rhs = compiled_post_step = None


# ------------------------------------------------------------------------------------------
# the engine


class VarMassMujoco:
    """MuJoCo model of a :class:`~dyncompare.spacecraft.propulsion.VarMassSpacecraft` with the
    masses as integrated states (module docstring).

    Parameters
    ----------
    sc : VarMassSpacecraft
    mu : float
        Gravitational parameter [m^3/s^2] of a point-mass field at the origin; 0: free space.
    gravity : {"per_body", "uniform"}
        Field at every body's CoM (the multibody engine's model, with gravity gradient) or the
        field at the system CoM for every body (the BSM's model).
    frame : {"inertial", "com_relative"}
        MuJoCo's world is N, or the non-rotating frame whose origin ``r_O`` (six more states)
        accelerates with the total external force over the total mass (bodies within metres of
        MuJoCo's origin: no loss of digits to the 7000 km orbit radius).
    first_stage_zero_flow, tank_inertia_rate, update_only
        As :class:`~dyncompare.engines.bsm.varmass.VarMassBsm`; ``update_only=False`` adds the
        BSM's mass-rate terms as generalized forces (:func:`mass_rate_load`).

    Notes
    -----
    Every evaluation rewrites the mass properties of the one compiled ``model``: run one
    propagation of an instance at a time (each has its own ``mjData``, the model is shared).
    """

    name = "mujoco-varmass"

    def __init__(self, sc: VarMassSpacecraft, mu: float = 0.0, *, gravity: str = "per_body", frame: str = "inertial",
                 first_stage_zero_flow: bool = False, tank_inertia_rate: str = "full", update_only: bool = True):
        if not isinstance(sc, VarMassSpacecraft):
            raise ValueError(f"sc must be a VarMassSpacecraft, got {type(sc).__name__}")
        if not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu >= 0.0):
            raise ValueError(f"mu must be finite and >= 0, got {mu!r}")
        if gravity not in ("per_body", "uniform"):
            raise ValueError(f"gravity must be 'per_body' or 'uniform', got {gravity!r}")
        if frame not in ("inertial", "com_relative"):
            raise ValueError(f"frame must be 'inertial' or 'com_relative', got {frame!r}")
        if tank_inertia_rate not in ("full", "central"):
            raise ValueError(f"tank_inertia_rate must be 'full' or 'central', got {tank_inertia_rate!r}")
        self.sc = sc
        self.mu = float(mu)
        self.com_relative = frame == "com_relative"
        self.model = varmass_model(sc)
        check_smooth_only(self.model)
        m = self.model
        self.hub_id = m.body(HUB_BODY).id
        mass_bodies = []
        self._mass0 = []
        if sc.tank is not None:
            mass_bodies.append(m.body(TANK_BODY).id)
            self._mass0.append(sc.load_mass)
        self.has_pendulum = sc.pendulum is not None
        if self.has_pendulum:
            mass_bodies.append(m.body(PENDULUM_BODY).id)
            self._mass0.append(sc.pendulum.mass)
            jp = m.joint(PENDULUM_JOINTS[0]).id
            self.pend_qpos, self.pend_dof = int(m.jnt_qposadr[jp]), int(m.jnt_dofadr[jp])
        else:
            self.pend_qpos = self.pend_dof = -1
        self.smd_qpos = np.array([m.jnt_qposadr[m.joint(smd_joint_name(i)).id] for i in range(len(sc.smds))],
                                 dtype=np.int64)
        self.smd_dof = np.array([m.jnt_dofadr[m.joint(smd_joint_name(i)).id] for i in range(len(sc.smds))],
                                dtype=np.int64)
        for i, s in enumerate(sc.smds):
            mass_bodies.append(m.body(f"smd{i}").id)
            self._mass0.append(s.mass)
        self.mass_body = np.array(mass_bodies, dtype=np.int64)
        self.o_mass = m.nq + m.nv
        self.n_state = self.o_mass + self.mass_body.size + (6 if self.com_relative else 0)
        th = sc.thruster
        thrust_on = th is not None and sc.use_thruster
        par = np.zeros(N_PAR)
        par[P_MU] = self.mu
        par[P_R] = sc.tank.radius if sc.tank else 0.0
        par[P_L] = sc.pendulum.length if self.has_pendulum else 0.0
        par[P_DAMP] = sc.pendulum.damping if self.has_pendulum else 0.0
        par[P_FLOW_THR] = th.mass_flow if th is not None else 0.0
        par[P_LEAK] = sc.leak_rate + (0.0 if sc.use_thruster or th is None else th.mass_flow)
        par[P_THRUST_ON] = float(thrust_on)
        par[P_FIRST_ZERO] = float(bool(first_stage_zero_flow))
        par[P_UPDATE_ONLY] = float(bool(update_only))
        par[P_FULL_INERTIA] = float(tank_inertia_rate == "full")
        par[P_UNIFORM] = float(gravity == "uniform")
        par[P_COM_REL] = float(self.com_relative)
        par[P_HAS_TANK] = float(sc.tank is not None)
        par[P_HAS_PEND] = float(self.has_pendulum)
        if thrust_on:
            par[P_F_B:P_F_B + 3] = th.force * th.direction_B
            par[P_R_TH:P_R_TH + 3] = th.r_ThB_B
        if sc.tank is not None:
            par[P_R_T:P_R_T + 3] = sc.tank.r_TB_B
        par[P_M_HUB] = sc.dry_mass
        self.par = par
        self._P = np.ascontiguousarray(sc.pendulum.dcm_B_P0 if self.has_pendulum else np.eye(3))
        self._smd_axis = np.ascontiguousarray(np.array([s.axis for s in sc.smds], dtype=float).reshape(-1, 3))

    # ------------------------------------------------------------------ layout
    def state_names(self) -> list[str]:
        """MuJoCo coordinates, then the masses (``m_tank``, ``m_pendulum``, ``m_smd_<i>``), then the frame."""
        m = self.model
        names = ["hub.x", "hub.y", "hub.z", "hub.qw", "hub.qx", "hub.qy", "hub.qz"]
        if self.has_pendulum:
            names += ["phi", "theta"]
        names += [f"rho_{i}" for i in range(len(self.sc.smds))]
        names += ["hub.vx", "hub.vy", "hub.vz", "hub.wx", "hub.wy", "hub.wz"]
        if self.has_pendulum:
            names += ["phi_dot", "theta_dot"]
        names += [f"rho_dot_{i}" for i in range(len(self.sc.smds))]
        assert len(names) == m.nq + m.nv
        names += (["m_tank"] if self.sc.tank else []) + (["m_pendulum"] if self.has_pendulum else [])
        names += [f"m_smd_{i}" for i in range(len(self.sc.smds))]
        if self.com_relative:
            names += [f"frame.{n}[{i}]" for n in ("r_ON_N", "v_ON_N") for i in range(3)]
        return names

    def args(self, compiled: bool) -> VarMassArgs:
        """Fresh kernel arguments (own ``mjData``, counter and scratch) over the shared model."""
        m = self.model
        d = mujoco.MjData(m)
        a = VarMassArgs(
            capi.model_address(m), capi.data_address(d), d.qpos, d.qvel, d.qacc_smooth, d.qfrc_bias, d.xpos, d.xipos, d.xmat,
            d.xfrc_applied, d.qfrc_applied, m.body_mass, m.body_inertia, m.body_subtreemass,
            np.ascontiguousarray(m.body_parentid, dtype=np.int64), m.body_ipos, self.par, self._P, self._smd_axis,
            self.mass_body, int(self.hub_id), int(self.pend_qpos), int(self.pend_dof), self.smd_qpos, self.smd_dof,
            int(self.o_mass), np.zeros(1, dtype=np.int64), np.zeros(8))
        a._model, a._data = m, d
        return a

    def kernels(self, compiled: bool):
        """``(rhs, post_step, args)``; ``compiled`` picks the numba / C-API path when available."""
        compiled = bool(compiled) and JIT_ENABLED and capi.AVAILABLE
        a = self.args(compiled)
        if compiled:
            return compiled_rhs, compiled_post_step, a, True
        return reference_rhs, reference_post_step, a, False

    # ------------------------------------------------------------------ states
    def set_masses(self, y: np.ndarray) -> None:
        """Model mass properties of a state (as an evaluation does, without the rates)."""
        mass_rates.py_func(np.asarray(y, float), self.args(False), np.zeros(self.n_state))

    def _at(self, y: np.ndarray) -> mujoco.MjData:
        """``mjData`` at state ``y`` after ``mj_fwdPosition``, ``mj_comVel``, ``mj_subtreeVel``
        (model masses of ``y``)."""
        self.set_masses(y)
        d = mujoco.MjData(self.model)
        n = self.model.nq
        d.qpos[:] = y[:n]
        d.qpos[3:7] /= math.sqrt(float(y[3:7] @ y[3:7]))
        d.qvel[:] = y[n:n + self.model.nv]
        mujoco.mj_fwdPosition(self.model, d)
        mujoco.mj_comVel(self.model, d)
        mujoco.mj_subtreeVel(self.model, d)
        return d

    def initial_state(self, r_CN_N, v_CN_N, sigma_BN, omega_BN_B) -> np.ndarray:
        """State whose system CoM has ``r_CN_N`` [m], ``v_CN_N`` [m/s]; slosh states and masses
        from the description (``c``, ``c'`` from MuJoCo's own subtree CoM at the initial masses)."""
        m, sc = self.model, self.sc
        y = np.zeros(self.n_state)
        y[3] = 1.0
        nq = m.nq
        if self.has_pendulum:
            p = sc.pendulum
            y[self.pend_qpos:self.pend_qpos + 2] = p.phi0, p.theta0
            y[nq + self.pend_dof:nq + self.pend_dof + 2] = p.phi_dot0, p.theta_dot0
        for i, s in enumerate(sc.smds):
            y[self.smd_qpos[i]] = s.rho0
            y[nq + self.smd_dof[i]] = s.rho_dot0
        y[self.o_mass:self.o_mass + self.mass_body.size] = self._mass0
        d = self._at(y)  # hub at the origin, B = N, at rest: subtree CoM = c, its velocity = c'
        c, c_prime = d.subtree_com[0].copy(), d.subtree_linvel[0].copy()
        zero = np.zeros(3)
        r_C, v_C = (zero, zero) if self.com_relative else (np.asarray(r_CN_N, float), np.asarray(v_CN_N, float))
        r_B, v_B = hub_origin_state(r_C, v_C, sigma_BN, omega_BN_B, c, c_prime)
        y[0:3] = r_B
        y[3:7] = mrp_to_quaternion(np.asarray(sigma_BN, float))
        y[nq:nq + 3] = v_B
        y[nq + 3:nq + 6] = omega_BN_B
        if self.com_relative:
            o = self.o_mass + self.mass_body.size
            y[o:o + 3] = r_CN_N
            y[o + 3:o + 6] = v_CN_N
        return y

    def propagate(self, y0: np.ndarray, dt: float, n_steps: int, record_every: int = 1, compiled: bool = False):
        """RK4 with the shared fixed-step driver. Returns ``(times (k,), states (k, n))``."""
        from ...integrator import propagate_fixed_step

        rhs, post, a, comp = self.kernels(compiled)
        t, s, _, _ = propagate_fixed_step(rhs, post, y0, dt, n_steps, record_every, a, compiled=comp,
                                          state_names=self.state_names(), engine=self.name, progress=False)
        return t, s

    # ------------------------------------------------------------------ outputs
    def frame_origin(self, states: np.ndarray):
        """Frame origin position [m] and velocity [m/s] per state (zeros in the inertial frame)."""
        states = np.atleast_2d(states)
        if not self.com_relative:
            z = np.zeros((states.shape[0], 3))
            return z, z.copy()
        o = self.o_mass + self.mass_body.size
        return states[:, o:o + 3], states[:, o + 3:o + 6]

    def to_bsm_layout(self, states: np.ndarray) -> np.ndarray:
        """States in :class:`~dyncompare.engines.bsm.varmass.VarMassBsm`'s layout, shape (N, n_bsm):
        ``r_BN_N, v_BN_N`` (hub origin B, inertial), ``sigma_BN`` (short set), ``omega_BN_B``,
        ``m_tank``, ``phi, theta, phi_dot, theta_dot, m_pendulum``, per damper ``rho, rho_dot, m``."""
        s = np.atleast_2d(np.asarray(states, float))
        nq = self.model.nq
        r_O, v_O = self.frame_origin(s)
        cols = [s[:, 0:3] + r_O, s[:, nq:nq + 3] + v_O, quaternion_to_mrp(s[:, 3:7]), s[:, nq + 3:nq + 6]]
        k = self.o_mass
        if self.sc.tank is not None:
            cols.append(s[:, k:k + 1])
            k += 1
        if self.has_pendulum:
            pq, pv = self.pend_qpos, nq + self.pend_dof
            cols += [s[:, pq:pq + 2], s[:, pv:pv + 2], s[:, k:k + 1]]
            k += 1
        for i in range(len(self.sc.smds)):
            cols += [s[:, self.smd_qpos[i]:self.smd_qpos[i] + 1], s[:, nq + self.smd_dof[i]:nq + self.smd_dof[i] + 1],
                     s[:, k:k + 1]]
            k += 1
        return np.hstack(cols)

    def total_mass(self, y: np.ndarray) -> float:
        """System mass [kg] of a state (tank load clamped at 0, as the BSM)."""
        o = self.o_mass
        masses = np.array(y[o:o + self.mass_body.size], float)
        if self.sc.tank is not None:
            masses[0] = max(masses[0], 0.0)
        total = self.sc.dry_mass
        for x in masses:
            total += x
        return total

    def com_and_invariants(self, states: np.ndarray):
        """Per state, from MuJoCo's subtree quantities: system CoM position [m] and velocity [m/s]
        (inertial), angular momentum about the CoM [kg m^2/s] (world axes) and the energy about
        the CoM incl. springs [J] (``qvel^T M qvel / 2 - M |v_C|^2 / 2 + sum k rho^2 / 2``; frame
        independent), shapes (N, 3), (N, 3), (N, 3), (N,)."""
        s = np.atleast_2d(np.asarray(states, float))
        r_O, v_O = self.frame_origin(s)
        m = self.model
        n = s.shape[0]
        r_C, v_C, H, E = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
        mv = np.zeros(m.nv)
        for k in range(n):
            d = self._at(s[k])
            M = float(m.body_subtreemass[0])
            r_C[k] = d.subtree_com[0] + r_O[k]
            v_C[k] = d.subtree_linvel[0] + v_O[k]
            H[k] = d.subtree_angmom[0]
            mujoco.mj_mulM(m, d, mv, d.qvel)
            vc = d.subtree_linvel[0]
            spring = sum(0.5 * sm.k * s[k, self.smd_qpos[i]] ** 2 for i, sm in enumerate(self.sc.smds))
            E[k] = 0.5 * float(d.qvel @ mv) - 0.5 * M * float(vc @ vc) + spring
        return r_C, v_C, H, E

    def outputs(self, t_s: np.ndarray, states: np.ndarray) -> dict[str, np.ndarray]:
        """Recorded states as the scenario's quantities (all inertial N frame, SI units), shape (N, ...):

        ``t_s``; ``r_CN_N``, ``v_CN_N`` (system CoM, MuJoCo subtree CoM of the current masses);
        ``r_BN_N``, ``v_BN_N`` (hub origin B); ``sigma_BN`` (short set), ``omega_BN_B``;
        ``m_total``, ``m_tank``, ``m_pendulum``, ``m_smd`` (N, n_smd); ``phi``, ``theta``,
        ``phi_dot``, ``theta_dot``; ``rho``, ``rho_dot`` (N, n_smd). The columns of
        :meth:`to_bsm_layout` are the same numbers in VarMassBsm's state layout.
        """
        s = np.atleast_2d(np.asarray(states, float))
        b = self.to_bsm_layout(s)
        r_C, v_C, _, _ = self.com_and_invariants(s)
        out = {"t_s": np.asarray(t_s, float), "r_CN_N": r_C, "v_CN_N": v_C, "r_BN_N": b[:, 0:3], "v_BN_N": b[:, 3:6],
               "sigma_BN": b[:, 6:9], "omega_BN_B": b[:, 9:12],
               "m_total": np.array([self.total_mass(y) for y in s])}
        k = 12
        if self.sc.tank is not None:
            out["m_tank"] = b[:, k]
            k += 1
        if self.has_pendulum:
            for n in ("phi", "theta", "phi_dot", "theta_dot", "m_pendulum"):
                out[n] = b[:, k]
                k += 1
        n_s = len(self.sc.smds)
        out["rho"] = b[:, k:k + 3 * n_s:3]
        out["rho_dot"] = b[:, k + 1:k + 3 * n_s:3]
        out["m_smd"] = b[:, k + 2:k + 3 * n_s:3]
        return out
