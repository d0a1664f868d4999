"""One MuJoCo derivative evaluation, twice: a plain Python reference and a numba kernel.

Both implement physics.md sections 7.3-7.5 in the same order and with the same
floating-point operations, so they produce bit-identical derivatives:

1. copy the stage state into ``mjData`` (``qpos``, ``qvel``), each free-joint quaternion
   divided by its norm (a copy: the k-vectors are evaluated at unit quaternions, as
   MJScene's high-order attitude mode does by renormalizing every stage state);
2. ``mj_fwdPosition`` (kinematics, CoM frames, mass matrix and its factorization);
3. per-body point-mass gravity at every body CoM (``xipos``) of a body with mass > 0,
   ``xfrc_applied[i, 0:3] = m_i g(xipos_i)`` (world frame, at the CoM, no torque); the
   hub's constant body-frame torque rotated to world into ``xfrc_applied[hub, 3:6]``;
   ``ctrl`` = motor torques. The case options change the gravity and the frame
   (:func:`_gravity_options`, :func:`_com_frame`): ``uniform`` gravity is ``m_i g(r_C)``
   with ``r_C`` the system CoM; in the ``com_relative`` frame the world is the
   non-rotating frame translating with the system CoM, whose origin ``r_O``, ``v_O`` are
   six more states after ``qvel`` (gravity at ``r_O + xipos_i``, then every body's force
   less ``m_i a_C``, ``a_C`` = total applied force / total mass, and ``r_O'' = a_C``);
4. ``mj_fwdVelocity``, ``mj_fwdActuation`` (skipped when the model has no actuators: it
   would only zero ``qfrc_actuator``), ``mj_fwdAcceleration``, ``mj_fwdConstraint``
   (with constraints disabled the last copies ``qacc_smooth`` into ``qacc``);
5. ``qpos' = qvel`` for Euclidean entries, ``q' = q (x) (0, omega_B) / 2`` for each
   quaternion, ``qvel' = qacc``.

The state is ``y = [qpos (nq), qvel (nv)]`` (``+ [r_O (3), v_O (3)]`` in the ``com_relative``
frame). The kernels see the model through index
arrays (see :class:`KernelLayout`), so the point-mass (slide joints) and the multibody
(free joint + hinges) engines share them.

Compiled arguments (a tuple numba can type; every array is a live view into ``mjData``
memory or a model constant)::

    (model_addr, data_addr, qpos, qvel, qacc, xipos, xmat, xfrc_applied, ctrl,
     body_mass, mu, ctrl_value, torque_body, inp, quat_qpos, quat_dof, lin_qpos, lin_dof,
     xpos, qfrc_applied, hub_body, wheel_act, hinge_dof, in_t, in_v, flags)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ...jit import jit
from ...orbits.gravity import point_mass_acceleration
from . import capi

_gravity_py = point_mass_acceleration.py_func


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
        Actuator controls (motor torques [N m]) held over the current step.
    torque_body : int
        Body receiving the external torque, -1 for none (no torque at any time).
    hub_body : int
        Body receiving the external force (at the hub origin), -1 for none.
    wheel_act : ndarray of int64, shape (n_w,)
        Actuator index of each wheel motor.
    hinge_dof : ndarray of int64, shape (n_p,)
        ``qvel`` index of each panel hinge (hinge motor torques enter ``qfrc_applied``).
    inp : ndarray, shape (n_w + n_p + 6,)
        Inputs held over the current step: wheel torques, hinge torques, force, torque_B.
    in_t, in_v : ndarray, shapes (K,), (K, n_w + n_p + 6)
        The input schedule (:meth:`dyncompare.case.Inputs.packed`).
    flags : ndarray, shape (5,)
        ``[has_force, force_in_N, has_hinge_torque, gravity_uniform, com_relative]`` as
        0.0 / 1.0 (the last two: the case options ``mujoco_gravity == "uniform"`` and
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


def compiled_args(model: mujoco.MjModel, data: mujoco.MjData, layout: KernelLayout) -> tuple:
    """The argument tuple of :func:`compiled_rhs` / :func:`compiled_post_step`.

    The tuple holds views into ``data``; keep ``model`` and ``data`` alive while it is used.
    """
    return (
        capi.model_address(model),
        capi.data_address(data),
        data.qpos,
        data.qvel,
        data.qacc,
        data.xipos,
        data.xmat,
        data.xfrc_applied,
        data.ctrl,
        np.ascontiguousarray(model.body_mass, dtype=np.float64),
        float(layout.mu),
        np.ascontiguousarray(layout.ctrl_value, dtype=np.float64),
        int(layout.torque_body),
        layout.inp,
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


# ----------------------------------------------------------------------------------------
# compiled path


@jit
def compiled_rhs(t, y, args, ydot):
    """``dy/dt`` at ``(t, y)`` through MuJoCo's C API (see the module docstring)."""
    (m_addr, d_addr, qpos, qvel, qacc, xipos, xmat, xfrc, ctrl, body_mass, mu, ctrl_value,
     torque_body, inp, quat_qpos, quat_dof, lin_qpos, lin_dof, xpos, qfrc_applied, hub_body,
     wheel_act, hinge_dof, in_t, in_v, flags) = args  # fmt: skip
    m = capi.as_voidptr(m_addr)
    d = capi.as_voidptr(d_addr)
    nq = qpos.shape[0]
    nv = qvel.shape[0]
    for i in range(nq):
        qpos[i] = y[i]
    for i in range(nv):
        qvel[i] = y[nq + i]
    for k in range(quat_qpos.shape[0]):
        a = quat_qpos[k]
        n = math.sqrt(y[a] * y[a] + y[a + 1] * y[a + 1] + y[a + 2] * y[a + 2] + y[a + 3] * y[a + 3])
        for j in range(4):
            qpos[a + j] = y[a + j] / n
    capi.mj_fwdPosition(m, d)
    for i in range(xfrc.shape[0]):
        for j in range(6):
            xfrc[i, j] = 0.0
    if mu != 0.0:
        if flags[3] == 0.0 and flags[4] == 0.0:
            for i in range(1, xfrc.shape[0]):
                mass = body_mass[i]
                if mass > 0.0:
                    gx, gy, gz = point_mass_acceleration(mu, xipos[i, 0], xipos[i, 1], xipos[i, 2])
                    xfrc[i, 0] = mass * gx
                    xfrc[i, 1] = mass * gy
                    xfrc[i, 2] = mass * gz
        else:
            _gravity_options(mu, y, nq + nv, body_mass, xipos, xfrc, flags[3] != 0.0, flags[4] != 0.0)
    o = wheel_act.shape[0] + hinge_dof.shape[0]
    if torque_body >= 0:
        for r in range(3):
            xfrc[torque_body, 3 + r] = (
                xmat[torque_body, 3 * r] * inp[o + 3]
                + xmat[torque_body, 3 * r + 1] * inp[o + 4]
                + xmat[torque_body, 3 * r + 2] * inp[o + 5]
            )
    if flags[0] != 0.0:
        _apply_hub_force(hub_body, inp[o : o + 3], flags[1] != 0.0, xpos, xipos, xmat, xfrc)
    if flags[2] != 0.0:
        for k in range(hinge_dof.shape[0]):
            qfrc_applied[hinge_dof[k]] = inp[wheel_act.shape[0] + k]
    if flags[4] != 0.0:
        _com_frame(y, nq + nv, body_mass, xfrc, ydot)
    for i in range(ctrl.shape[0]):
        ctrl[i] = ctrl_value[i]
    capi.mj_fwdVelocity(m, d)
    if ctrl.shape[0] > 0:  # no actuators: qfrc_actuator stays zero
        capi.mj_fwdActuation(m, d)
    capi.mj_fwdAcceleration(m, d)
    capi.mj_fwdConstraint(m, d)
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
    for i in range(nv):
        ydot[nq + i] = qacc[i]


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
    xfrc[hub, 0] += fx
    xfrc[hub, 1] += fy
    xfrc[hub, 2] += fz
    xfrc[hub, 3] += ay * fz - az * fy
    xfrc[hub, 4] += az * fx - ax * fz
    xfrc[hub, 5] += ax * fy - ay * fx


@jit(inline="always")
def _gravity_options(mu, y, o, body_mass, xipos, xfrc, uniform, com_relative):
    """Gravity forces of the case options into ``xfrc_applied[:, 0:3]`` (already zeroed).

    ``com_relative``: body positions are ``r_O + xipos`` with the frame origin ``r_O =
    y[o:o+3]``; ``uniform``: every body gets ``m_i g(r_C)`` with ``r_C = sum m_i xipos_i / M``
    (plus ``r_O``), else ``m_i g(xipos_i)`` (plus ``r_O``). Bodies of zero mass get nothing.
    """
    ox, oy, oz = 0.0, 0.0, 0.0
    if com_relative:
        ox, oy, oz = y[o], y[o + 1], y[o + 2]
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
                xfrc[i, 0] = mass * gx
                xfrc[i, 1] = mass * gy
                xfrc[i, 2] = mass * gz
        return
    for i in range(1, xfrc.shape[0]):
        mass = body_mass[i]
        if mass > 0.0:
            gx, gy, gz = point_mass_acceleration(mu, ox + xipos[i, 0], oy + xipos[i, 1], oz + xipos[i, 2])
            xfrc[i, 0] = mass * gx
            xfrc[i, 1] = mass * gy
            xfrc[i, 2] = mass * gz


@jit(inline="always")
def _com_frame(y, o, body_mass, xfrc, ydot):
    """The ``com_relative`` frame: ``a_C`` = sum of the applied forces / total mass, every
    massive body's force less ``m_i a_C`` (the forces then sum to zero: the CoM stays at
    rest in the frame), and the frame origin's derivatives ``(v_O, a_C)`` into ``ydot[o:o+6]``."""
    mt, fx, fy, fz = 0.0, 0.0, 0.0, 0.0
    for i in range(1, xfrc.shape[0]):
        fx += xfrc[i, 0]
        fy += xfrc[i, 1]
        fz += xfrc[i, 2]
        if body_mass[i] > 0.0:
            mt += body_mass[i]
    ax, ay, az = fx / mt, fy / mt, fz / mt
    for i in range(1, xfrc.shape[0]):
        mass = body_mass[i]
        if mass > 0.0:
            xfrc[i, 0] -= mass * ax
            xfrc[i, 1] -= mass * ay
            xfrc[i, 2] -= mass * az
    ydot[o] = y[o + 3]
    ydot[o + 1] = y[o + 4]
    ydot[o + 2] = y[o + 5]
    ydot[o + 3] = ax
    ydot[o + 4] = ay
    ydot[o + 5] = az


@jit
def compiled_pre_step(t, y, args):
    """Latch the inputs held over the step starting at ``t`` [s] into ``inp`` and the wheel
    motor controls (a switch within half a nanosecond of ``t`` counts as reached)."""
    ctrl_value, inp, wheel_act, in_t, in_v = args[11], args[13], args[21], args[23], args[24]
    k = 0
    while k + 1 < in_t.shape[0] and in_t[k + 1] <= t + 0.5e-9:
        k += 1
    for i in range(inp.shape[0]):
        inp[i] = in_v[k, i]
    for i in range(wheel_act.shape[0]):
        ctrl_value[wheel_act[i]] = inp[i]


@jit
def compiled_post_step(y, args):
    """Divide each free-joint quaternion of the completed state by its norm; returns 0."""
    quat_qpos = args[14]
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

    def __post_init__(self):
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
    mujoco.mj_fwdPosition(m, d)
    d.xfrc_applied[:] = 0.0
    uniform, com_relative = lay.flags[3] != 0.0, lay.flags[4] != 0.0
    if lay.mu != 0.0 and not (uniform or com_relative):
        for i in args.massive:
            mass = float(m.body_mass[i])
            g = _gravity_py(lay.mu, float(d.xipos[i, 0]), float(d.xipos[i, 1]), float(d.xipos[i, 2]))
            d.xfrc_applied[i, 0:3] = (mass * g[0], mass * g[1], mass * g[2])
    elif lay.mu != 0.0:
        _gravity_options.py_func(lay.mu, y, nq + nv, m.body_mass, d.xipos, d.xfrc_applied, uniform, com_relative)
    o = lay.wheel_act.shape[0] + lay.hinge_dof.shape[0]
    if lay.torque_body >= 0:
        R = d.xmat[lay.torque_body].reshape(3, 3)
        tau = lay.inp[o + 3 : o + 6]
        for r in range(3):
            d.xfrc_applied[lay.torque_body, 3 + r] = R[r, 0] * tau[0] + R[r, 1] * tau[1] + R[r, 2] * tau[2]
    if lay.flags[0] != 0.0:
        _apply_hub_force.py_func(lay.hub_body, lay.inp[o : o + 3], lay.flags[1] != 0.0, d.xpos, d.xipos,
                                 d.xmat.reshape(-1, 9), d.xfrc_applied)
    if lay.flags[2] != 0.0:
        d.qfrc_applied[lay.hinge_dof] = lay.inp[lay.wheel_act.shape[0] : o]
    if com_relative:
        _com_frame.py_func(y, nq + nv, m.body_mass, d.xfrc_applied, ydot)
    d.ctrl[:] = lay.ctrl_value
    mujoco.mj_fwdVelocity(m, d)
    if m.nu > 0:  # no actuators: qfrc_actuator stays zero
        mujoco.mj_fwdActuation(m, d)
    mujoco.mj_fwdAcceleration(m, d)
    mujoco.mj_fwdConstraint(m, d)
    ydot[lay.lin_qpos] = y[nq + lay.lin_dof]
    for a, b in zip(lay.quat_qpos, lay.quat_dof):
        qw, qx, qy, qz = (float(v) for v in d.qpos[a : a + 4])
        wx, wy, wz = (float(v) for v in y[nq + b : nq + b + 3])
        ydot[a] = -0.5 * (qx * wx + qy * wy + qz * wz)
        ydot[a + 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
        ydot[a + 2] = 0.5 * (qw * wy - qx * wz + qz * wx)
        ydot[a + 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    ydot[nq : nq + nv] = d.qacc


def reference_pre_step(t: float, y: np.ndarray, args: ReferenceArgs) -> None:
    """Latch the inputs held over the step starting at ``t`` [s] (as :func:`compiled_pre_step`)."""
    lay = args.layout
    k = max(int(np.searchsorted(lay.in_t, t + 0.5e-9, side="right")) - 1, 0)
    lay.inp[:] = lay.in_v[k]
    lay.ctrl_value[lay.wheel_act] = lay.inp[: lay.wheel_act.shape[0]]


def reference_post_step(y: np.ndarray, args: ReferenceArgs) -> int:
    """Divide each free-joint quaternion of the completed state by its norm; returns 0."""
    for a in args.layout.quat_qpos:
        w, x, yy, z = (float(v) for v in y[a : a + 4])
        n = math.sqrt(w * w + x * x + yy * yy + z * z)
        if n > 0.0:
            y[a : a + 4] = (w / n, x / n, yy / n, z / n)
    return 0
