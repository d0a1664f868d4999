"""One MuJoCo derivative evaluation, twice: a plain Python reference and a numba kernel.

Both implement the :doc:`MuJoCo equations </book/equations>` in the same order and with the same
floating-point operations, so they produce bit-identical derivatives:

1. copy the stage state into ``mjData`` (``qpos``, ``qvel``), each free-joint quaternion
   divided by its norm (a copy: the k-vectors are evaluated at unit quaternions, as
   MJScene's high-order attitude mode does by renormalizing every stage state);
2. the position stage: ``mj_kinematics``, ``mj_comPos``, ``mj_makeM``, ``mj_factorM``
   (and ``mj_transmission`` when the model has actuators);
3. per-body point-mass gravity at every body CoM (``xipos``) of a body with mass > 0,
   ``xfrc_applied[i, 0:3] = m_i g(xipos_i)`` (world frame, at the CoM, no torque); the
   hub's constant body-frame torque rotated to world into ``xfrc_applied[hub, 3:6]``;
   ``ctrl`` = motor torques. The case options change the gravity and the frame
   (:func:`_gravity_options`, :func:`_com_frame`): ``uniform`` gravity is ``m_i g(r_C)``
   with ``r_C`` the system CoM; in the ``com_relative`` frame the world is the
   non-rotating frame translating with the system CoM, whose origin ``r_O``, ``v_O`` are
   six more states after ``qvel`` (gravity at ``r_O + xipos_i``, then every body's force
   less ``m_i a_C``, ``a_C`` = total applied force / total mass, and ``r_O'' = a_C``);
4. the velocity stage: ``mj_comVel``, ``mj_passive``, ``mj_rne`` (bias forces into
   ``qfrc_bias``); ``mj_fwdActuation`` (skipped when the model has no actuators: it would
   only zero ``qfrc_actuator``); ``mj_fwdAcceleration`` (``qacc_smooth``);
5. ``qpos' = qvel`` for Euclidean entries, ``q' = q (x) (0, omega_B) / 2`` for each
   quaternion, ``qvel' = qacc_smooth``.

Steps 2 and 4 are MuJoCo's ``mj_fwdPosition``, ``mj_fwdVelocity`` and ``mj_fwdConstraint``
without the parts our models have nothing for: cameras and lights, flexes, tendons,
collision and the constraint pipeline (contacts and constraints are disabled, so
``mj_fwdConstraint`` would only copy ``qacc_smooth`` into ``qacc``). The arrays the
derivative reads are computed by the same functions from the same inputs, so the
accelerations are bit-identical to the full stages' (a test compares them), at about half
the cost on the small models of the series (1.35 against 2.46 us per evaluation for one
flexible panel). :func:`check_smooth_only` refuses a model that has any of the skipped
parts. :func:`compiled_stages_rhs` is steps 1, 2, 4 and 5 alone (no loads): a timing
instrument for what MuJoCo's own stages cost at the engine's states
(:class:`~.engine.MujocoStagesEngine`).

The state is ``y = [qpos (nq), qvel (nv)]`` (``+ [r_O (3), v_O (3)]`` in the ``com_relative``
frame). The kernels see the model through index
arrays (see :class:`KernelLayout`), so the point-mass (slide joints) and the multibody
(free joint + hinges) engines share them.

Compiled arguments: a :class:`CompiledArgs` named tuple (numba types it and the kernels
read it by field name); every array is a live view into one propagation's ``mjData``, that
propagation's input latch (``inp``, ``ctrl_value``) or a model constant. One
:class:`Workspace` per propagation owns the ``mjData`` and the latch, so two propagations
of one engine (e.g. in two threads) never share memory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from ...jit import jit
from ...orbits.gravity import point_mass_acceleration
from . import capi

_gravity_py = point_mass_acceleration.py_func

# flags ------------------------------------------------------------------------------
F_HAS_FORCE = 0  # an external force at the hub origin
F_FORCE_N = 1  # the force is given in world axes (else hub axes)
F_HINGE_TORQUE = 2  # hinge motor torques enter qfrc_applied
F_GRAVITY_UNIFORM = 3  # case option mujoco_gravity == "uniform"
F_COM_RELATIVE = 4  # case option mujoco_frame == "com_relative"
N_FLAGS = 5

# inputs, after the wheel and hinge torques --------------------------------------------
IN_FORCE = 0  # force (3)
IN_TORQUE = 3  # torque_B (3)

# xfrc_applied columns ---------------------------------------------------------------
XFRC_FORCE = 0  # force, world axes (3)
XFRC_TORQUE = 3  # torque, world axes (3)

# com_relative frame states after qvel ---------------------------------------------------
FRAME_R = 0  # r_O (3)
FRAME_V = 3  # v_O (3)


def check_smooth_only(model: mujoco.MjModel) -> None:
    """Refuse a model the kernels' shortened pipeline (module docstring) would get wrong.

    Raises
    ------
    ValueError
        If the model has tendons, flexes or equality constraints, or contacts or
        constraints enabled.
    """
    found = []
    if model.ntendon:
        found.append(f"{model.ntendon} tendon(s)")
    if getattr(model, "nflex", 0):
        found.append(f"{model.nflex} flex(es)")
    if model.neq:
        found.append(f"{model.neq} equality constraint(s)")
    off = int(model.opt.disableflags)
    if not off & int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT):
        found.append("constraints enabled")
    if not off & int(mujoco.mjtDisableBit.mjDSBL_CONTACT):
        found.append("contacts enabled")
    if found:
        raise ValueError("model is invalid for the smooth-dynamics kernels: it has " + ", ".join(found)
                         + "; expected no tendons, flexes or equality constraints, contacts and constraints disabled")


@dataclass(frozen=True)
class KernelLayout:
    """Where each kind of coordinate lives in ``qpos`` / ``qvel``, and the loads.

    Attributes
    ----------
    quat_qpos : ndarray of int64, shape (n_quat,)
        ``qpos`` index of each free-joint quaternion ``(w, x, y, z)``.
    quat_dof : ndarray of int64, shape (n_quat,)
        ``qvel`` index of the matching body-frame angular velocity ``(wx, wy, wz)``.
    lin_qpos, lin_dof : ndarray of int64, shape (n_lin,)
        ``qpos`` entries whose derivative is the ``qvel`` entry at the same position
        (free-joint translation, hinge and slide coordinates).
    mu : float
        Gravitational parameter [m^3/s^2]; 0 turns gravity off.
    ctrl_value : ndarray, shape (nu,)
        Actuator controls (motor torques [N m]) held at t = 0 (copied into every
        :class:`Workspace`).
    torque_body : int
        Body receiving the external torque, -1 for none (no torque at any time).
    hub_body : int
        Body receiving the external force (at the hub origin), -1 for none.
    wheel_act : ndarray of int64, shape (n_w,)
        Actuator index of each wheel motor.
    hinge_dof : ndarray of int64, shape (n_p,)
        ``qvel`` index of each panel hinge (hinge motor torques enter ``qfrc_applied``).
    inp : ndarray, shape (n_w + n_p + 6,)
        Inputs held at t = 0: wheel torques, hinge torques, force, torque_B (every
        :class:`Workspace` starts its own latch from a copy).
    in_t, in_v : ndarray, shapes (K,), (K, n_w + n_p + 6)
        The input schedule (:meth:`dyncompare.case.Inputs.packed`).
    flags : ndarray, shape (N_FLAGS,)
        ``[has_force, force_in_N, has_hinge_torque, gravity_uniform, com_relative]`` (slots
        ``F_*``) as 0.0 / 1.0 (the last two: the case options ``mujoco_gravity == "uniform"`` and
        ``mujoco_frame == "com_relative"``).
    """

    quat_qpos: np.ndarray
    quat_dof: np.ndarray
    lin_qpos: np.ndarray
    lin_dof: np.ndarray
    mu: float
    ctrl_value: np.ndarray
    torque_body: int
    hub_body: int
    wheel_act: np.ndarray
    hinge_dof: np.ndarray
    inp: np.ndarray
    in_t: np.ndarray
    in_v: np.ndarray
    flags: np.ndarray


class _CompiledFields(NamedTuple):
    m_addr: int  # mjModel* as an integer
    d_addr: int  # mjData* as an integer
    qpos: np.ndarray
    qvel: np.ndarray
    qacc_smooth: np.ndarray
    qfrc_bias: np.ndarray
    xipos: np.ndarray
    xmat: np.ndarray
    xfrc: np.ndarray  # xfrc_applied
    ctrl: np.ndarray
    body_mass: np.ndarray
    mu: float
    ctrl_value: np.ndarray  # the workspace's latched controls
    torque_body: int
    inp: np.ndarray  # the workspace's latched inputs
    quat_qpos: np.ndarray
    quat_dof: np.ndarray
    lin_qpos: np.ndarray
    lin_dof: np.ndarray
    xpos: np.ndarray
    qfrc_applied: np.ndarray
    hub_body: int
    wheel_act: np.ndarray
    hinge_dof: np.ndarray
    in_t: np.ndarray
    in_v: np.ndarray
    flags: np.ndarray


class CompiledArgs(_CompiledFields):
    """The arguments of :func:`compiled_rhs` / :func:`compiled_pre_step` /
    :func:`compiled_post_step`, by name. No ``__slots__``: an instance keeps its ``mjData``
    alive (``_data``) while the kernels hold raw views into it."""


def compiled_args(model: mujoco.MjModel, data: mujoco.MjData, layout: KernelLayout, inp: np.ndarray | None = None,
                  ctrl_value: np.ndarray | None = None) -> CompiledArgs:
    """The arguments of the compiled kernels on ``data`` with the input latch ``inp``,
    ``ctrl_value`` (default: copies of the layout's t = 0 values). The result keeps ``data``
    alive."""
    check_smooth_only(model)
    inp = layout.inp.copy() if inp is None else inp
    ctrl_value = np.array(layout.ctrl_value, dtype=np.float64) if ctrl_value is None else ctrl_value
    args = CompiledArgs(
        capi.model_address(model),
        capi.data_address(data),
        data.qpos,
        data.qvel,
        data.qacc_smooth,
        data.qfrc_bias,
        data.xipos,
        data.xmat,
        data.xfrc_applied,
        data.ctrl,
        np.ascontiguousarray(model.body_mass, dtype=np.float64),
        float(layout.mu),
        ctrl_value,
        int(layout.torque_body),
        inp,
        layout.quat_qpos,
        layout.quat_dof,
        layout.lin_qpos,
        layout.lin_dof,
        data.xpos,
        data.qfrc_applied,
        int(layout.hub_body),
        layout.wheel_act,
        layout.hinge_dof,
        layout.in_t,
        layout.in_v,
        layout.flags,
    )
    args._data = data
    return args


@dataclass
class Workspace:
    """The scratch of one propagation: its own ``mjData``, input latch and kernel arguments.

    Attributes
    ----------
    data : mujoco.MjData
    inp : ndarray (n_w + n_p + 6,)
        Inputs held over the current step (from the layout's t = 0 values).
    ctrl_value : ndarray (nu,)
        Motor controls held over the current step.
    args : CompiledArgs or ReferenceArgs
        What the path's kernels take.
    """

    data: mujoco.MjData
    inp: np.ndarray
    ctrl_value: np.ndarray
    args: object


def workspace(model: mujoco.MjModel, layout: KernelLayout, compiled: bool) -> Workspace:
    """A fresh :class:`Workspace` for one propagation of the compiled or the reference path."""
    data = mujoco.MjData(model)
    inp = layout.inp.copy()
    ctrl_value = np.array(layout.ctrl_value, dtype=np.float64)
    if compiled:
        args = compiled_args(model, data, layout, inp, ctrl_value)
    else:
        args = ReferenceArgs(model, data, layout, inp, ctrl_value)
    return Workspace(data, inp, ctrl_value, args)


# ----------------------------------------------------------------------------------------
# compiled path


@jit(inline="always")
def _state_in(y, qpos, qvel, quat_qpos):
    """Step 1: ``qpos``, ``qvel`` from ``y``, each free-joint quaternion divided by its norm."""
    nq = qpos.shape[0]
    for i in range(nq):
        qpos[i] = y[i]
    for i in range(qvel.shape[0]):
        qvel[i] = y[nq + i]
    for k in range(quat_qpos.shape[0]):
        a = quat_qpos[k]
        n = math.sqrt(y[a] * y[a] + y[a + 1] * y[a + 1] + y[a + 2] * y[a + 2] + y[a + 3] * y[a + 3])
        for j in range(4):
            qpos[a + j] = y[a + j] / n


@jit(inline="always")
def _position_stages(m_addr, d_addr, has_actuators):
    """Step 2: MuJoCo's position stages."""
    m = capi.as_voidptr(m_addr)
    d = capi.as_voidptr(d_addr)
    capi.mj_kinematics(m, d)
    capi.mj_comPos(m, d)
    capi.mj_makeM(m, d)
    capi.mj_factorM(m, d)
    if has_actuators:
        capi.mj_transmission(m, d)


@jit(inline="always")
def _velocity_stages(m_addr, d_addr, qfrc_bias, has_actuators):
    """Step 4: MuJoCo's velocity stages and ``qacc_smooth`` (no actuators: ``qfrc_actuator``
    stays zero, ``mj_fwdActuation`` would only zero it)."""
    m = capi.as_voidptr(m_addr)
    d = capi.as_voidptr(d_addr)
    capi.mj_comVel(m, d)
    capi.mj_passive(m, d)
    capi.mj_rne(m, d, 0, capi.as_voidptr(qfrc_bias.ctypes.data))
    if has_actuators:
        capi.mj_fwdActuation(m, d)
    capi.mj_fwdAcceleration(m, d)


@jit(inline="always")
def _derivative_out(y, qpos, qacc, quat_qpos, quat_dof, lin_qpos, lin_dof, ydot):
    """Step 5: ``qpos' = qvel`` (Euclidean entries), ``q' = q (x) (0, omega_B) / 2`` per
    quaternion (at the unit quaternion in ``qpos``), ``qvel' = qacc_smooth``."""
    nq = qpos.shape[0]
    for k in range(lin_qpos.shape[0]):
        ydot[lin_qpos[k]] = y[nq + lin_dof[k]]
    for k in range(quat_qpos.shape[0]):
        a = quat_qpos[k]
        b = nq + quat_dof[k]
        qw, qx, qy, qz = qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]
        wx, wy, wz = y[b], y[b + 1], y[b + 2]
        ydot[a] = -0.5 * (qx * wx + qy * wy + qz * wz)
        ydot[a + 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
        ydot[a + 2] = 0.5 * (qw * wy - qx * wz + qz * wx)
        ydot[a + 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    for i in range(qacc.shape[0]):
        ydot[nq + i] = qacc[i]


@jit(nrt=False)
def compiled_rhs(t, y, args, ydot):
    """``dy/dt`` at ``(t, y)`` through MuJoCo's C API (see the module docstring)."""
    qpos, qvel, qacc, xipos, xmat, xfrc, ctrl = (args.qpos, args.qvel, args.qacc_smooth, args.xipos, args.xmat, args.xfrc,
                                                 args.ctrl)
    body_mass, mu, ctrl_value, torque_body, inp = args.body_mass, args.mu, args.ctrl_value, args.torque_body, args.inp
    xpos, qfrc_applied, hub_body, wheel_act, hinge_dof = args.xpos, args.qfrc_applied, args.hub_body, args.wheel_act, args.hinge_dof
    flags = args.flags
    nq = qpos.shape[0]
    nv = qvel.shape[0]
    has_actuators = ctrl.shape[0] > 0
    _state_in(y, qpos, qvel, args.quat_qpos)
    _position_stages(args.m_addr, args.d_addr, has_actuators)
    for i in range(xfrc.shape[0]):
        for j in range(6):
            xfrc[i, j] = 0.0
    if mu != 0.0:
        if flags[F_GRAVITY_UNIFORM] == 0.0 and flags[F_COM_RELATIVE] == 0.0:
            for i in range(1, xfrc.shape[0]):
                mass = body_mass[i]
                if mass > 0.0:
                    gx, gy, gz = point_mass_acceleration(mu, xipos[i, 0], xipos[i, 1], xipos[i, 2])
                    xfrc[i, XFRC_FORCE] = mass * gx
                    xfrc[i, XFRC_FORCE + 1] = mass * gy
                    xfrc[i, XFRC_FORCE + 2] = mass * gz
        else:
            _gravity_options(mu, y, nq + nv, body_mass, xipos, xfrc, flags[F_GRAVITY_UNIFORM] != 0.0,
                             flags[F_COM_RELATIVE] != 0.0)
    o = wheel_act.shape[0] + hinge_dof.shape[0]
    if torque_body >= 0:
        for r in range(3):
            xfrc[torque_body, XFRC_TORQUE + r] = (
                xmat[torque_body, 3 * r] * inp[o + IN_TORQUE]
                + xmat[torque_body, 3 * r + 1] * inp[o + IN_TORQUE + 1]
                + xmat[torque_body, 3 * r + 2] * inp[o + IN_TORQUE + 2]
            )
    if flags[F_HAS_FORCE] != 0.0:
        _apply_hub_force(hub_body, inp[o + IN_FORCE : o + IN_FORCE + 3], flags[F_FORCE_N] != 0.0, xpos, xipos, xmat,
                         xfrc)
    if flags[F_HINGE_TORQUE] != 0.0:
        for k in range(hinge_dof.shape[0]):
            qfrc_applied[hinge_dof[k]] = inp[wheel_act.shape[0] + k]
    if flags[F_COM_RELATIVE] != 0.0:
        _com_frame(y, nq + nv, body_mass, xfrc, ydot)
    for i in range(ctrl.shape[0]):
        ctrl[i] = ctrl_value[i]
    _velocity_stages(args.m_addr, args.d_addr, args.qfrc_bias, has_actuators)
    _derivative_out(y, qpos, qacc, args.quat_qpos, args.quat_dof, args.lin_qpos, args.lin_dof, ydot)


@jit(nrt=False)
def compiled_stages_rhs(t, y, args, ydot):
    """MuJoCo's stages alone: :func:`compiled_rhs` without its loads (steps 1, 2, 4 and 5 of
    the module docstring; no gravity, torque, force, hinge torque or control is written).

    A timing instrument, not a dynamics of its own: on a case with no loads (free floating,
    every input zero, the inertial frame; :class:`~.engine.MujocoStagesEngine` refuses
    any other) the loads :func:`compiled_rhs` writes are zeros and this is the same
    derivative, bit for bit, so a propagation with it times what MuJoCo's own C stages
    cost at the engine's states: the floor of any engine that evaluates them.
    """
    has_actuators = args.ctrl.shape[0] > 0
    _state_in(y, args.qpos, args.qvel, args.quat_qpos)
    _position_stages(args.m_addr, args.d_addr, has_actuators)
    _velocity_stages(args.m_addr, args.d_addr, args.qfrc_bias, has_actuators)
    _derivative_out(y, args.qpos, args.qacc_smooth, args.quat_qpos, args.quat_dof, args.lin_qpos, args.lin_dof, ydot)


@jit(inline="always")
def _apply_hub_force(hub, force, in_N, xpos, xipos, xmat, xfrc):
    """Add a force applied at the hub origin to the hub's ``xfrc_applied`` (at its CoM):
    the force in world axes, and the torque ``(x_B - x_com) x F``."""
    if in_N:
        fx, fy, fz = force[0], force[1], force[2]
    else:
        fx = xmat[hub, 0] * force[0] + xmat[hub, 1] * force[1] + xmat[hub, 2] * force[2]
        fy = xmat[hub, 3] * force[0] + xmat[hub, 4] * force[1] + xmat[hub, 5] * force[2]
        fz = xmat[hub, 6] * force[0] + xmat[hub, 7] * force[1] + xmat[hub, 8] * force[2]
    ax = xpos[hub, 0] - xipos[hub, 0]
    ay = xpos[hub, 1] - xipos[hub, 1]
    az = xpos[hub, 2] - xipos[hub, 2]
    xfrc[hub, XFRC_FORCE] += fx
    xfrc[hub, XFRC_FORCE + 1] += fy
    xfrc[hub, XFRC_FORCE + 2] += fz
    xfrc[hub, XFRC_TORQUE] += ay * fz - az * fy
    xfrc[hub, XFRC_TORQUE + 1] += az * fx - ax * fz
    xfrc[hub, XFRC_TORQUE + 2] += ax * fy - ay * fx


@jit(inline="always")
def _gravity_options(mu, y, o, body_mass, xipos, xfrc, uniform, com_relative):
    """Gravity forces of the case options into ``xfrc_applied[:, 0:3]`` (already zeroed).

    ``com_relative``: body positions are ``r_O + xipos`` with the frame origin ``r_O =
    y[o:o+3]``; ``uniform``: every body gets ``m_i g(r_C)`` with ``r_C = sum m_i xipos_i / M``
    (plus ``r_O``), else ``m_i g(xipos_i)`` (plus ``r_O``). Bodies of zero mass get nothing.
    """
    ox, oy, oz = 0.0, 0.0, 0.0
    if com_relative:
        ox, oy, oz = y[o + FRAME_R], y[o + FRAME_R + 1], y[o + FRAME_R + 2]
    if uniform:
        mt, sx, sy, sz = 0.0, 0.0, 0.0, 0.0
        for i in range(1, xfrc.shape[0]):
            mass = body_mass[i]
            if mass > 0.0:
                mt += mass
                sx += mass * xipos[i, 0]
                sy += mass * xipos[i, 1]
                sz += mass * xipos[i, 2]
        gx, gy, gz = point_mass_acceleration(mu, ox + sx / mt, oy + sy / mt, oz + sz / mt)
        for i in range(1, xfrc.shape[0]):
            mass = body_mass[i]
            if mass > 0.0:
                xfrc[i, XFRC_FORCE] = mass * gx
                xfrc[i, XFRC_FORCE + 1] = mass * gy
                xfrc[i, XFRC_FORCE + 2] = mass * gz
        return
    for i in range(1, xfrc.shape[0]):
        mass = body_mass[i]
        if mass > 0.0:
            gx, gy, gz = point_mass_acceleration(mu, ox + xipos[i, 0], oy + xipos[i, 1], oz + xipos[i, 2])
            xfrc[i, XFRC_FORCE] = mass * gx
            xfrc[i, XFRC_FORCE + 1] = mass * gy
            xfrc[i, XFRC_FORCE + 2] = mass * gz


@jit(inline="always")
def _com_frame(y, o, body_mass, xfrc, ydot):
    """The ``com_relative`` frame: ``a_C`` = sum of the applied forces / total mass, every
    massive body's force less ``m_i a_C`` (the forces then sum to zero: the CoM stays at
    rest in the frame), and the frame origin's derivatives ``(v_O, a_C)`` into ``ydot[o:o+6]``."""
    mt, fx, fy, fz = 0.0, 0.0, 0.0, 0.0
    for i in range(1, xfrc.shape[0]):
        fx += xfrc[i, XFRC_FORCE]
        fy += xfrc[i, XFRC_FORCE + 1]
        fz += xfrc[i, XFRC_FORCE + 2]
        if body_mass[i] > 0.0:
            mt += body_mass[i]
    ax, ay, az = fx / mt, fy / mt, fz / mt
    for i in range(1, xfrc.shape[0]):
        mass = body_mass[i]
        if mass > 0.0:
            xfrc[i, XFRC_FORCE] -= mass * ax
            xfrc[i, XFRC_FORCE + 1] -= mass * ay
            xfrc[i, XFRC_FORCE + 2] -= mass * az
    ydot[o + FRAME_R] = y[o + FRAME_V]
    ydot[o + FRAME_R + 1] = y[o + FRAME_V + 1]
    ydot[o + FRAME_R + 2] = y[o + FRAME_V + 2]
    ydot[o + FRAME_V] = ax
    ydot[o + FRAME_V + 1] = ay
    ydot[o + FRAME_V + 2] = az


@jit(nrt=False)
def compiled_pre_step(t, y, args):
    """Latch the inputs held over the step starting at ``t`` [s] into ``inp`` and the wheel
    motor controls (a switch within half a nanosecond of ``t`` counts as reached)."""
    ctrl_value, inp, wheel_act, in_t, in_v = args.ctrl_value, args.inp, args.wheel_act, args.in_t, args.in_v
    k = 0
    while k + 1 < in_t.shape[0] and in_t[k + 1] <= t + 0.5e-9:
        k += 1
    for i in range(inp.shape[0]):
        inp[i] = in_v[k, i]
    for i in range(wheel_act.shape[0]):
        ctrl_value[wheel_act[i]] = inp[i]


@jit(nrt=False)
def compiled_post_step(y, args):
    """Divide each free-joint quaternion of the completed state by its norm; returns 0."""
    quat_qpos = args.quat_qpos
    for k in range(quat_qpos.shape[0]):
        a = quat_qpos[k]
        n = math.sqrt(y[a] * y[a] + y[a + 1] * y[a + 1] + y[a + 2] * y[a + 2] + y[a + 3] * y[a + 3])
        if n > 0.0:
            for j in range(4):
                y[a + j] = y[a + j] / n
    return 0


# ----------------------------------------------------------------------------------------
# reference path


@dataclass
class ReferenceArgs:
    """Arguments of :func:`reference_rhs` / :func:`reference_post_step`."""

    model: mujoco.MjModel
    data: mujoco.MjData
    layout: KernelLayout
    #: the input latch of this workspace (default: copies of the layout's t = 0 values)
    inp: np.ndarray | None = None
    ctrl_value: np.ndarray | None = None

    def __post_init__(self):
        check_smooth_only(self.model)
        if self.inp is None:
            self.inp = self.layout.inp.copy()
        if self.ctrl_value is None:
            self.ctrl_value = np.array(self.layout.ctrl_value, dtype=np.float64)
        self.massive = [i for i in range(1, self.model.nbody) if self.model.body_mass[i] > 0.0]


def _unit_quaternion(q) -> tuple[float, float, float, float]:
    """``q / |q|`` with the norm summed left to right, as in the compiled kernel."""
    w, x, y, z = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return w / n, x / n, y / n, z / n


def reference_rhs(t: float, y: np.ndarray, args: ReferenceArgs, ydot: np.ndarray) -> None:
    """``dy/dt`` at ``(t, y)`` through the ``mujoco`` Python bindings (module docstring)."""
    m, d, lay = args.model, args.data, args.layout
    nq = m.nq
    nv = m.nv
    d.qpos[:] = y[:nq]
    d.qvel[:] = y[nq : nq + nv]
    for a in lay.quat_qpos:
        d.qpos[a : a + 4] = _unit_quaternion(y[a : a + 4])
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_makeM(m, d)
    mujoco.mj_factorM(m, d)
    if m.nu > 0:
        mujoco.mj_transmission(m, d)
    d.xfrc_applied[:] = 0.0
    uniform, com_relative = lay.flags[F_GRAVITY_UNIFORM] != 0.0, lay.flags[F_COM_RELATIVE] != 0.0
    if lay.mu != 0.0 and not (uniform or com_relative):
        for i in args.massive:
            mass = float(m.body_mass[i])
            g = _gravity_py(lay.mu, float(d.xipos[i, 0]), float(d.xipos[i, 1]), float(d.xipos[i, 2]))
            d.xfrc_applied[i, XFRC_FORCE : XFRC_FORCE + 3] = (mass * g[0], mass * g[1], mass * g[2])
    elif lay.mu != 0.0:
        _gravity_options.py_func(lay.mu, y, nq + nv, m.body_mass, d.xipos, d.xfrc_applied, uniform, com_relative)
    o = lay.wheel_act.shape[0] + lay.hinge_dof.shape[0]
    if lay.torque_body >= 0:
        R = d.xmat[lay.torque_body].reshape(3, 3)
        tau = args.inp[o + IN_TORQUE : o + IN_TORQUE + 3]
        for r in range(3):
            d.xfrc_applied[lay.torque_body, XFRC_TORQUE + r] = R[r, 0] * tau[0] + R[r, 1] * tau[1] + R[r, 2] * tau[2]
    if lay.flags[F_HAS_FORCE] != 0.0:
        _apply_hub_force.py_func(lay.hub_body, args.inp[o + IN_FORCE : o + IN_FORCE + 3], lay.flags[F_FORCE_N] != 0.0,
                                 d.xpos, d.xipos,
                                 d.xmat.reshape(-1, 9), d.xfrc_applied)
    if lay.flags[F_HINGE_TORQUE] != 0.0:
        d.qfrc_applied[lay.hinge_dof] = args.inp[lay.wheel_act.shape[0] : o]
    if com_relative:
        _com_frame.py_func(y, nq + nv, m.body_mass, d.xfrc_applied, ydot)
    d.ctrl[:] = args.ctrl_value
    mujoco.mj_comVel(m, d)
    mujoco.mj_passive(m, d)
    mujoco.mj_rne(m, d, 0, d.qfrc_bias)
    if m.nu > 0:  # no actuators: qfrc_actuator stays zero
        mujoco.mj_fwdActuation(m, d)
    mujoco.mj_fwdAcceleration(m, d)
    ydot[lay.lin_qpos] = y[nq + lay.lin_dof]
    for a, b in zip(lay.quat_qpos, lay.quat_dof):
        qw, qx, qy, qz = (float(v) for v in d.qpos[a : a + 4])
        wx, wy, wz = (float(v) for v in y[nq + b : nq + b + 3])
        ydot[a] = -0.5 * (qx * wx + qy * wy + qz * wz)
        ydot[a + 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
        ydot[a + 2] = 0.5 * (qw * wy - qx * wz + qz * wx)
        ydot[a + 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    ydot[nq : nq + nv] = d.qacc_smooth


def reference_pre_step(t: float, y: np.ndarray, args: ReferenceArgs) -> None:
    """Latch the inputs held over the step starting at ``t`` [s] (as :func:`compiled_pre_step`)."""
    lay = args.layout
    k = max(int(np.searchsorted(lay.in_t, t + 0.5e-9, side="right")) - 1, 0)
    args.inp[:] = lay.in_v[k]
    args.ctrl_value[lay.wheel_act] = args.inp[: lay.wheel_act.shape[0]]


def reference_post_step(y: np.ndarray, args: ReferenceArgs) -> int:
    """Divide each free-joint quaternion of the completed state by its norm; returns 0."""
    for a in args.layout.quat_qpos:
        w, x, yy, z = (float(v) for v in y[a : a + 4])
        n = math.sqrt(w * w + x * x + yy * yy + z * z)
        if n > 0.0:
            y[a : a + 4] = (w / n, x / n, yy / n, z / n)
    return 0
