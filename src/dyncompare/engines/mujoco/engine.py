"""The MuJoCo engines: a slide-joint point mass and the hub/wheels/panels multibody.

Both integrate ``y = [qpos, qvel]`` with the shared RK4 (:doc:`equations </book/equations>`); the
derivative is :mod:`.kernels` (a Python reference through the ``mujoco`` bindings, or a
numba kernel calling MuJoCo's C API). The free-joint quaternion is four integrated
components, so RK4 is fourth order on the attitude, and is divided by its norm after each
step (and inside each derivative evaluation, on a copy).

The case options (:class:`~dyncompare.case.options.EngineOptions`) pick the gravity model
(``mujoco_gravity``: per body, or one field at the system CoM) and MuJoCo's frame
(``mujoco_frame``): ``inertial``, or ``com_relative``, the non-rotating frame translating
with the system CoM, whose origin and velocity are six more states ``y = [qpos, qvel, r_O,
v_O]``. The outputs are inertial either way (``r_CN_N = r_O +`` the CoM in the frame).
"""

from __future__ import annotations

import threading

import mujoco
import numpy as np

from ...attitude import mrp_to_quaternion, quaternion_to_mrp
from ...case import Case, hub_origin_state
from ...jit import JIT_ENABLED
from ..base import Engine, Trajectory
from . import kernels as _k
from .chain_model import chain_joint_name
from .model import (
    HUB_BODY,
    HUB_JOINT,
    POINT_MASS_JOINTS,
    multibody_model,
    panel_joint_name,
    point_mass_model,
    wheel_joint_name,
    wheel_motor_name,
)

_QPOS_SUFFIX = {
    mujoco.mjtJoint.mjJNT_FREE: ("x", "y", "z", "qw", "qx", "qy", "qz"),
    mujoco.mjtJoint.mjJNT_HINGE: ("angle",),
    mujoco.mjtJoint.mjJNT_SLIDE: ("pos",),
}
_QVEL_SUFFIX = {
    mujoco.mjtJoint.mjJNT_FREE: ("vx", "vy", "vz", "wx", "wy", "wz"),
    mujoco.mjtJoint.mjJNT_HINGE: ("rate",),
    mujoco.mjtJoint.mjJNT_SLIDE: ("vel",),
}


def joint_layout(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Index arrays ``(quat_qpos, quat_dof, lin_qpos, lin_dof)`` of :class:`.kernels.KernelLayout`.

    Raises
    ------
    ValueError
        For ball joints (not used by these models).
    """
    quat_qpos, quat_dof, lin_qpos, lin_dof = [], [], [], []
    for j in range(model.njnt):
        qa, da, kind = int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), model.jnt_type[j]
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            lin_qpos += [qa, qa + 1, qa + 2]
            lin_dof += [da, da + 1, da + 2]
            quat_qpos.append(qa + 3)
            quat_dof.append(da + 3)
        elif kind in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            lin_qpos.append(qa)
            lin_dof.append(da)
        else:
            raise ValueError(f"joint {j} of type {kind} is not supported by the MuJoCo engine")
    return tuple(np.array(v, dtype=np.int64) for v in (quat_qpos, quat_dof, lin_qpos, lin_dof))


def system_com(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """System CoM position [m] and velocity [m/s], world frame (Basilisk's MJSystemCoM).

    Over bodies ``i >= 1`` with ``m_i > 0``: ``sum m_i xipos_i / sum m_i`` and
    ``sum m_i J_com_i qvel / sum m_i`` (``mj_jacBodyCom``). Needs position-stage
    quantities in ``data`` (``mj_fwdPosition`` or ``mj_kinematics`` + ``mj_comPos``).
    """
    jacp = np.zeros((3, model.nv))
    m_tot = 0.0
    r = np.zeros(3)
    v = np.zeros(3)
    for i in range(1, model.nbody):
        mass = float(model.body_mass[i])
        if mass > 0.0:
            mujoco.mj_jacBodyCom(model, data, jacp, None, i)
            m_tot += mass
            r += mass * data.xipos[i]
            v += mass * (jacp @ data.qvel)
    return r / m_tot, v / m_tot


def subtree_system_com(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """:func:`system_com` of ``data.qpos``, ``data.qvel`` from MuJoCo's own subtree sums
    (``subtree_com`` and ``subtree_linvel`` of the world body after ``mj_kinematics``,
    ``mj_comPos``, ``mj_comVel``, ``mj_subtreeVel``): the same quantities to round-off, in
    four C calls instead of one per body (used for the many samples of chain cases)."""
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    mujoco.mj_subtreeVel(model, data)
    return data.subtree_com[0].copy(), data.subtree_linvel[0].copy()


class _MujocoEngine(Engine):
    """Common part: model, layout, kernels and the state bookkeeping."""

    name = "mujoco"

    def __init__(self, model: mujoco.MjModel, layout: _k.KernelLayout, case: Case):
        self.model = model
        self.layout = layout
        self.case = case
        #: the com_relative frame: its origin r_O, v_O are states after qvel
        self.com_relative = case.options.mujoco_frame == "com_relative"
        #: the workspace of the latest kernels() call per path (inspection only: kernel_data)
        self._latest: dict[bool, _k.Workspace] = {}
        #: workspaces handed back by finished propagations, per path, and those lent out
        #: (an ``mjData`` costs 1.5-2 ms to allocate through the bindings, more than a short run)
        self._free: dict[bool, list[_k.Workspace]] = {True: [], False: []}
        self._lent: dict[int, tuple[bool, _k.Workspace]] = {}
        self._lock = threading.Lock()
        #: per thread, the scratch ``mjData`` of :meth:`outputs` and :meth:`initial_com_B`
        self._scratch = threading.local()
        self._state_names: list[str] | None = None

    def state_names(self) -> list[str]:
        """``<joint>.<coordinate>`` for every ``qpos`` then every ``qvel`` entry (then
        ``frame.r_ON_N[i]``, ``frame.v_ON_N[i]`` in the ``com_relative`` frame). Built once
        per engine (1.2 ms at N = 32 through the bindings); each call returns a new list."""
        if self._state_names is None:
            self._state_names = self._build_state_names()
        return list(self._state_names)

    def _build_state_names(self) -> list[str]:
        m = self.model
        names_q, names_v = [], []
        for j in range(m.njnt):
            jn = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
            names_q += [f"{jn}.{s}" for s in _QPOS_SUFFIX[m.jnt_type[j]]]
            names_v += [f"{jn}.{s}" for s in _QVEL_SUFFIX[m.jnt_type[j]]]
        frame = [f"frame.{n}[{i}]" for n in ("r_ON_N", "v_ON_N") for i in range(3)] if self.com_relative else []
        return names_q + names_v + frame

    def relative_tolerance_off(self) -> np.ndarray | None:
        """Every ``qpos`` and ``qvel`` component when the model has a free joint, else None:
        bsk 2.12.1's ``MJScene`` (``initializeDynamics``) sets the relative tolerance of its
        ``mujocoQpos`` and ``mujocoQvel`` states to 0 under an adaptive integrator whenever a
        body is free, so each component's tolerance is ``absTol`` alone. The frame states of
        the ``com_relative`` frame (not MJScene's) keep the relative tolerance."""
        m = self.model
        if not np.any(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE):
            return None
        off = np.zeros(len(self.state_names()), dtype=bool)
        off[: m.nq + m.nv] = True
        return off

    def projects_trial_steps(self) -> bool:
        """True: ``post_step`` (each free-joint quaternion divided by its norm) on both trial
        solutions of every adaptive step, as bsk 2.12.1's ``MJQPosStateData::propagateState``
        (high-order attitude mode) renormalizes the quaternions of every state it
        propagates, so MJScene's error test and its accepted sub-steps see unit quaternions."""
        return True

    def _compiled(self, compiled: bool) -> bool:
        return bool(compiled) and JIT_ENABLED and _k.capi.AVAILABLE

    def workspace(self, compiled: bool) -> _k.Workspace:
        """A fresh :class:`.kernels.Workspace` (its own ``mjData`` and input latch) for one
        propagation of the compiled (numba/C-API) or the reference path."""
        return _k.workspace(self.model, self.layout, self._compiled(compiled))

    def kernels(self, compiled: bool):
        """``(rhs, post_step, args)``; ``compiled`` picks the numba/C-API fast path.

        The fast path needs numba; with JIT disabled (``DYNCOMPARE_DISABLE_JIT=1``) the
        reference kernels are returned instead. Every call gets a :meth:`workspace` (one
        ``mjData`` and input latch) that no other propagation holds: one handed back by a
        finished propagation (:meth:`release_kernels`), else a fresh one. What a
        propagation reads of its workspace it writes first (``qpos``, ``qvel``, the loads,
        ``ctrl``; the latch from the case's inputs at t = 0 or by the input hook), so a
        handed-back one gives the same bits as a fresh one.
        """
        compiled = self._compiled(compiled)
        with self._lock:
            ws = self._free[compiled].pop() if self._free[compiled] else None
        if ws is None:
            ws = self.workspace(compiled)
        else:
            ws.inp[:] = self.layout.inp
            ws.ctrl_value[:] = self.layout.ctrl_value
        with self._lock:
            self._lent[id(ws.args)] = (compiled, ws)
        self._latest[compiled] = ws
        if compiled:
            return _k.compiled_rhs, _k.compiled_post_step, ws.args
        return _k.reference_rhs, _k.reference_post_step, ws.args

    def release_kernels(self, args) -> None:
        """Take back the workspace of ``args`` for the next propagation."""
        with self._lock:
            lent = self._lent.pop(id(args), None)
            if lent is not None:
                self._free[lent[0]].append(lent[1])

    def scratch_data(self) -> mujoco.MjData:
        """This thread's scratch ``mjData`` for evaluations outside the kernels (outputs,
        the initial CoM); every use sets ``qpos`` and ``qvel`` first."""
        d = getattr(self._scratch, "data", None)
        if d is None:
            d = self._scratch.data = mujoco.MjData(self.model)
        return d

    def pre_step_kernel(self, compiled: bool):
        """The input latch run at the start of every step, or None when the inputs are constant."""
        if self.case.inputs.is_constant:
            return None
        return _k.compiled_pre_step if self._compiled(compiled) else _k.reference_pre_step

    def kernel_data(self, compiled: bool) -> mujoco.MjData:
        """The ``mjData`` the kernels of the latest :meth:`kernels` call of one path write
        into (last evaluation's loads, ``xipos``, ``qacc`` ...), for inspection and tests."""
        compiled = self._compiled(compiled)
        if compiled not in self._latest:
            self.kernels(compiled)
        return self._latest[compiled].data

    def _split(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.atleast_2d(np.asarray(states, dtype=float))
        nq, nv = self.model.nq, self.model.nv
        return states[:, :nq], states[:, nq : nq + nv]

    def frame_origin(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and velocity [m/s] of MuJoCo's world origin in N per state, shape (N, 3)
        each: the ``com_relative`` frame's states, zeros in the inertial frame."""
        states = np.atleast_2d(np.asarray(states, dtype=float))
        if not self.com_relative:
            z = np.zeros((states.shape[0], 3))
            return z, z.copy()
        o = self.model.nq + self.model.nv
        return states[:, o : o + 3].copy(), states[:, o + 3 : o + 6].copy()

    def _in_N(self, a: np.ndarray, origin: np.ndarray) -> np.ndarray:
        """Frame values ``a`` (N, 3) as inertial ones: ``a + origin`` (``com_relative``), else a copy."""
        return a + origin if self.com_relative else a.copy()

    def _with_frame(self, y: np.ndarray, r_O: np.ndarray, v_O: np.ndarray) -> np.ndarray:
        """``y`` with the frame origin appended (``com_relative``), else ``y``."""
        return np.concatenate([y, r_O, v_O]) if self.com_relative else y


def _layout(model: mujoco.MjModel, case: Case, wheel_act: list[int], hinge_dof: list[int], hub_body: int) -> _k.KernelLayout:
    """The kernel layout of ``model`` for ``case``: joints, gravity, and the input latch."""
    quat_qpos, quat_dof, lin_qpos, lin_dof = joint_layout(model)
    inputs = case.inputs
    in_t, in_v = inputs.packed()
    inp = in_v[0].copy()
    wheel_act = np.array(wheel_act, dtype=np.int64)
    ctrl = np.zeros(model.nu)
    ctrl[wheel_act] = inp[: wheel_act.size]
    torque_body = hub_body if not inputs.torque_B.is_zero else -1
    options = case.options
    flags = np.array([float(not inputs.force.is_zero), float(inputs.force_frame == "N"),
                      float(not inputs.hinge_torque.is_zero), float(options.mujoco_gravity == "uniform"),
                      float(options.mujoco_frame == "com_relative")])
    return _k.KernelLayout(quat_qpos, quat_dof, lin_qpos, lin_dof, case.mu, ctrl, torque_body, hub_body, wheel_act,
                           np.array(hinge_dof, dtype=np.int64), inp, in_t, in_v, flags)


class MujocoPointMassEngine(_MujocoEngine):
    """One body on three slide joints with point-mass gravity (a ``translational_only`` case).

    The body carries the hub's mass and principal inertia (irrelevant to translation).

    Parameters
    ----------
    case : Case
    """

    def __init__(self, case: Case):
        hub = case.spacecraft.hub
        model = point_mass_model(hub.mass, np.diag(hub.inertia_Bc_B))
        super().__init__(model, _layout(model, case, [], [], -1), case)
        self.r_N0 = case.initial.r_CN_N
        self.v_N0 = case.initial.v_CN_N
        self._slide_q = [int(model.jnt_qposadr[model.joint(n).id]) for n in POINT_MASS_JOINTS]
        self._slide_v = [int(model.jnt_dofadr[model.joint(n).id]) for n in POINT_MASS_JOINTS]

    def initial_state(self) -> np.ndarray:
        """Slides at the initial position and velocity (in the ``com_relative`` frame: at rest
        at the origin, the frame at the initial position and velocity)."""
        y = np.zeros(self.model.nq + self.model.nv)
        if self.com_relative:
            return self._with_frame(y, self.r_N0, self.v_N0)
        y[self._slide_q] = self.r_N0
        y[self.model.nq + np.array(self._slide_v)] = self.v_N0
        return y

    def outputs(self, t_s: np.ndarray, states: np.ndarray, switches: int = 0) -> Trajectory:
        """``r_CN_N`` = slide positions, ``v_CN_N`` = slide rates (plus the frame origin); no attitude."""
        qpos, qvel = self._split(states)
        r_O, v_O = self.frame_origin(states)
        return Trajectory(
            engine=self.name,
            t_s=np.asarray(t_s, float),
            r_CN_N=self._in_N(qpos[:, self._slide_q], r_O),
            v_CN_N=self._in_N(qvel[:, self._slide_v], v_O),
            mrp_switches=int(switches),
        )


class MujocoMultibodyEngine(_MujocoEngine):
    """Hub on a free joint with reaction-wheel and hinged-panel child bodies.

    Parameters
    ----------
    case : Case
        The model is generated from ``case.spacecraft`` (:func:`.model.multibody_model`).

    Notes
    -----
    The free joint carries the hub origin, set from the case's system-CoM state by
    :func:`dyncompare.case.hub_origin_state` with ``c`` the initial system CoM from the hub
    origin (MuJoCo masses, wheels included, panels at their initial deflections) and ``c'``
    its rate from the initial hinge rates.
    """

    def __init__(self, case: Case):
        sc = case.spacecraft
        model = multibody_model(sc)
        hub_id = model.body(HUB_BODY).id
        wheel_act = [model.actuator(wheel_motor_name(w.name)).id for w in sc.wheels]
        hinge_dof = [int(model.jnt_dofadr[model.joint(panel_joint_name(p.name)).id]) for p in sc.panels]
        super().__init__(model, _layout(model, case, wheel_act, hinge_dof, hub_id), case)
        self.sc = sc
        free = model.joint(HUB_JOINT).id
        self._hub_q = int(model.jnt_qposadr[free])
        self._hub_v = int(model.jnt_dofadr[free])
        self._wheel_q, self._wheel_v = self._joint_addresses([wheel_joint_name(w.name) for w in sc.wheels])
        self._panel_q, self._panel_v = self._joint_addresses([panel_joint_name(p.name) for p in sc.panels])
        chain_joints = [chain_joint_name(c.name, i) for c in sc.chains for i in range(c.n_segments)]
        self._chain_q, self._chain_v = self._joint_addresses(chain_joints)
        #: initial chain joint angles [rad] and rates [rad/s] (the case's, chains in order)
        self._chain_theta0, self._chain_theta_dot0 = case.chain_state0

    def _joint_addresses(self, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
        ids = [self.model.joint(n).id for n in names]
        qa = np.array([self.model.jnt_qposadr[j] for j in ids], dtype=np.int64)
        va = np.array([self.model.jnt_dofadr[j] for j in ids], dtype=np.int64)
        return qa, va

    def initial_com_B(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial system CoM ``c`` from the hub origin [m] and its hub-frame rate ``c'``
        [m/s] from the initial hinge rates, from the compiled MuJoCo masses."""
        d = self.scratch_data()
        init = self.case.initial
        d.qpos[:] = self.model.qpos0
        d.qvel[:] = 0.0
        d.qpos[self._panel_q] = init.hinge_theta
        d.qvel[self._panel_v] = init.hinge_theta_dot
        d.qpos[self._chain_q] = self._chain_theta0
        d.qvel[self._chain_v] = self._chain_theta_dot0
        mujoco.mj_fwdPosition(self.model, d)
        return system_com(self.model, d)  # hub at the origin, identity attitude: B = N

    def initial_state(self) -> np.ndarray:
        """The free joint at the hub origin of the case's system-CoM state (in the
        ``com_relative`` frame: relative to the CoM, the frame at the CoM state)."""
        m = self.model
        init = self.case.initial
        c, c_rate = self.initial_com_B()
        qpos = m.qpos0.copy()
        qvel = np.zeros(m.nv)
        zero = np.zeros(3)
        r_C, v_C = (zero, zero) if self.com_relative else (init.r_CN_N, init.v_CN_N)
        r_B, v_B = hub_origin_state(r_C, v_C, init.sigma_BN, init.omega_BN_B, c, c_rate)
        qpos[self._hub_q : self._hub_q + 3] = r_B
        qpos[self._hub_q + 3 : self._hub_q + 7] = mrp_to_quaternion(init.sigma_BN)
        qvel[self._hub_v : self._hub_v + 3] = v_B
        qvel[self._hub_v + 3 : self._hub_v + 6] = init.omega_BN_B
        qpos[self._panel_q] = init.hinge_theta
        qvel[self._panel_v] = init.hinge_theta_dot
        qpos[self._chain_q] = self._chain_theta0
        qvel[self._chain_v] = self._chain_theta_dot0
        qvel[self._wheel_v] = init.wheel_speeds
        return self._with_frame(np.concatenate([qpos, qvel]), init.r_CN_N, init.v_CN_N)

    def invariants(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Diagnostics of recorded states, shape (N, n): angular momentum about the system
        CoM [kg m^2/s] (world axes), mechanical energy [J] and the system CoM [m].

        ``H = sum_i m_i (x_i - c) x (v_i - v_c) + R_i I_i R_i^T w_i`` over the bodies (CoM
        Jacobians), ``E = qvel^T M qvel / 2 + sum k theta^2 / 2`` (joint springs at
        ``springref = 0``); wheel bodies included. In the ``com_relative`` frame the CoM and
        the energy are inertial again: ``c + r_O`` and ``E + M v_O . v_c + M |v_O|^2 / 2``.
        """
        m = self.model
        d = mujoco.MjData(m)
        springs = [(m.jnt_qposadr[j], m.jnt_stiffness[j]) for j in range(m.njnt) if m.jnt_stiffness[j] > 0]
        jacp, jacr, mv = np.zeros((3, m.nv)), np.zeros((3, m.nv)), np.zeros(m.nv)
        m_tot = float(sum(mass for mass in m.body_mass[1:] if mass > 0.0))
        qpos, qvel = self._split(states)
        r_O, v_O = self.frame_origin(states)
        H, E, C = [], [], []
        for q, v, ro, vo in zip(qpos, qvel, r_O, v_O):
            d.qpos[:], d.qvel[:] = q, v
            mujoco.mj_fwdPosition(m, d)
            mujoco.mj_mulM(m, d, mv, d.qvel)
            c, v_c = system_com(m, d)
            frame_energy = m_tot * (vo @ v_c) + 0.5 * m_tot * (vo @ vo) if self.com_relative else 0.0
            E.append(0.5 * d.qvel @ mv + sum(0.5 * k * d.qpos[a] ** 2 for a, k in springs) + frame_energy)
            h = np.zeros(3)
            for i in range(1, m.nbody):
                mujoco.mj_jacBodyCom(m, d, jacp, jacr, i)
                R = d.ximat[i].reshape(3, 3)
                h += m.body_mass[i] * np.cross(d.xipos[i] - c, jacp @ d.qvel - v_c)
                h += R @ (m.body_inertia[i] * (R.T @ (jacr @ d.qvel)))
            H.append(h)
            C.append(c + ro)
        return np.array(H), np.array(E), np.array(C)

    def outputs(self, t_s: np.ndarray, states: np.ndarray, switches: int = 0) -> Trajectory:
        """System CoM (all massive bodies, wheels included), hub attitude and joint states.

        ``extras`` holds ``r_BN_N`` [m] and ``v_BN_N`` [m/s] of the hub origin and, with
        chains, ``chain_theta`` / ``chain_theta_dot`` (every chain joint, chains in order). In
        the ``com_relative`` frame positions and velocities are the frame origin plus the
        value in the frame.
        """
        qpos, qvel = self._split(states)
        r_O, v_O = self.frame_origin(states)
        n = qpos.shape[0]
        r_C, v_C = np.empty((n, 3)), np.empty((n, 3))
        d = self.scratch_data()
        com = subtree_system_com if self.sc.chains else None  # a chain case records every step
        for k in range(n):
            d.qpos[:] = qpos[k]
            d.qvel[:] = qvel[k]
            if com is not None:
                r_C[k], v_C[k] = com(self.model, d)
                continue
            mujoco.mj_fwdPosition(self.model, d)
            r_C[k], v_C[k] = system_com(self.model, d)
        r_C, v_C = self._in_N(r_C, r_O), self._in_N(v_C, v_O)
        h_q, h_v = self._hub_q, self._hub_v
        return Trajectory(
            engine=self.name,
            t_s=np.asarray(t_s, float),
            r_CN_N=r_C,
            v_CN_N=v_C,
            sigma_BN=quaternion_to_mrp(qpos[:, h_q + 3 : h_q + 7]),
            omega_BN_B=qvel[:, h_v + 3 : h_v + 6].copy(),
            wheel_speeds=qvel[:, self._wheel_v].copy(),
            panel_theta=qpos[:, self._panel_q].copy(),
            panel_theta_dot=qvel[:, self._panel_v].copy(),
            mrp_switches=int(switches),
            extras={"r_BN_N": self._in_N(qpos[:, h_q : h_q + 3], r_O),
                    "v_BN_N": self._in_N(qvel[:, h_v : h_v + 3], v_O),
                    **({"chain_theta": qpos[:, self._chain_q].copy(), "chain_theta_dot": qvel[:, self._chain_v].copy()}
                       if self.sc.chains else {})},
        )


def _loads(layout: _k.KernelLayout) -> list[str]:
    """What :func:`.kernels.compiled_rhs` would write beyond MuJoCo's stages for ``layout``."""
    found = []
    if layout.mu != 0.0:
        found.append(f"gravity (mu = {layout.mu:g} m^3/s^2)")
    if np.any(layout.in_v != 0.0):
        found.append("nonzero inputs (wheel or hinge torques, force or torque)")
    if layout.flags[_k.F_COM_RELATIVE] != 0.0:
        found.append("the com_relative frame")
    return found


class MujocoStagesEngine(MujocoMultibodyEngine):
    """MuJoCo's own stages alone, on the multibody engine's model and states: a timing
    instrument for the floor of any engine that evaluates MuJoCo's stages.

    Its compiled derivative is :func:`.kernels.compiled_stages_rhs`, the multibody engine's
    without the loads. It accepts only a case whose loads are all zero (free floating, no
    inputs, the inertial frame), where that is the engine's own derivative bit for bit
    (a test asserts it), so timing it beside the engine says how much of the engine's cost
    is MuJoCo's C stages and how much is ours. Without numba it returns the reference
    kernels (the same derivative; its times then mean nothing).

    Raises
    ------
    ValueError
        For a case with any load (``engine = 'mujoco_stages'`` and what it has).
    """

    name = "mujoco_stages"

    def __init__(self, case: Case):
        super().__init__(case)
        found = _loads(self.layout)
        if found:
            raise ValueError("engine = 'mujoco_stages' is invalid for this case: it times MuJoCo's stages alone and "
                             "needs a case without loads, this one has " + ", ".join(found))

    def kernels(self, compiled: bool):
        """``(compiled_stages_rhs, post_step, args)`` on the compiled path, else the reference
        kernels (:meth:`MujocoMultibodyEngine.kernels`)."""
        rhs, post_step, args = super().kernels(compiled)
        if rhs is _k.compiled_rhs:
            return _k.compiled_stages_rhs, post_step, args
        return rhs, post_step, args
