"""The MuJoCo engine: generated model, gravity, fast path vs reference, conservation, order.

Truths used: the description itself (masses, tensors, hinge geometry of physics.md section
4 and scenarios.md "Model matching"), Newton's point-mass gravity, conservation of energy
and of angular momentum about the system CoM for a free-floating undamped system with
only internal forces, and the fourth-order convergence of RK4.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from dyncompare.case import Case, InitialState, Inputs, TimeGrid, as_gravity
from dyncompare.engines.mujoco import MujocoMultibodyEngine, MujocoPointMassEngine, multibody_model
from dyncompare.integrator import propagate_fixed_step
from dyncompare.jit import JIT_ENABLED
from dyncompare.orbits import MU_EARTH, ClassicalElements, KeplerOrbit, elements_to_rv
from dyncompare.scenarios import compare_orbit
from dyncompare.spacecraft import HingedPanel, Hub, ReactionWheel, Spacecraft

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="the fast path needs numba (JIT disabled)")

EPS = np.finfo(float).eps
THETA0 = math.radians(12.0)  # [rad] initial panel deflection (scenarios.md)
HINGE_X = 0.8  # [m]
PANEL_D = 1.2  # [m]
OMEGA0_B = np.array([0.010, -0.020, 0.015])  # [rad/s]
DEFAULT_ORBIT = ClassicalElements.from_degrees(7000e3, 0.01, 33.3, 48.2, 347.8, 85.3)


def make_spacecraft(damping: float = 8.0, panels: bool = True) -> Spacecraft:
    """scenarioCompareOrbitMultibody's spacecraft (scenarios.md defaults)."""
    hub = Hub(600.0, np.diag([400.0, 380.0, 360.0]))  # [kg], [kg m^2]
    wheels = [ReactionWheel(name, axis, js=0.08, jt=0.04, mass=1e-6) for name, axis in zip(("rw_x", "rw_y", "rw_z"), np.eye(3))]
    common = dict(mass=50.0, inertia_S=[30.0, 20.0, 12.0], d=PANEL_D, k=150.0, c=damping)
    plates = [
        HingedPanel("panel_px", r_HB_B=[HINGE_X, 0.0, 0.0], dcm_HB=np.diag([-1.0, -1.0, 1.0]), **common),
        HingedPanel("panel_mx", r_HB_B=[-HINGE_X, 0.0, 0.0], dcm_HB=np.eye(3), **common),
    ]
    return Spacecraft(hub, wheels, plates if panels else ())


def make_case(
    sc: Spacecraft | None = None,
    torques=(0.010, -0.015, 0.008),
    wheel_speeds=(0.0, 0.0, 0.0),
    external_torque_B=(0.0, 0.0, 0.0),
    omega0_B=OMEGA0_B,
    mu: float = 0.0,
    r_CN_N=(0.0, 0.0, 0.0),
    v_CN_N=(0.0, 0.0, 0.0),
    grid: TimeGrid | None = None,
) -> Case:
    """A case of ``sc`` (default :func:`make_spacecraft`): motor torques [N m], initial wheel
    speeds [rad/s], body torque [N m], hub rate [rad/s], panels at ``THETA0``, at rest."""
    sc = make_spacecraft() if sc is None else sc
    n_w, n_p = len(sc.wheels), len(sc.panels)
    init = InitialState(np.asarray(r_CN_N, float), np.asarray(v_CN_N, float), omega_BN_B=np.asarray(omega0_B, float),
                        wheel_speeds=np.asarray(wheel_speeds, float)[:n_w], hinge_theta=np.full(n_p, THETA0),
                        hinge_theta_dot=np.zeros(n_p))
    inputs = Inputs.build(n_w, n_p, wheel_torque=np.asarray(torques, float)[:n_w], torque_B=external_torque_B)
    return Case(sc, init, TimeGrid(0.02, 6000, 250) if grid is None else grid, as_gravity(mu), inputs)


def orbit_engine(sc: Spacecraft | None = None) -> MujocoMultibodyEngine:
    r, v = elements_to_rv(MU_EARTH, DEFAULT_ORBIT)
    return MujocoMultibodyEngine(make_case(sc, mu=MU_EARTH, r_CN_N=r, v_CN_N=v))


def free_engine(case: Case) -> MujocoMultibodyEngine:
    return MujocoMultibodyEngine(case)


def run(engine, h: float, n_steps: int, record_every: int, compiled: bool) -> np.ndarray:
    """Recorded states (the t = 0 normalization applied first, as ``Engine.propagate`` does)."""
    rhs, post_step, args = engine.kernels(compiled)
    y0 = engine.initial_state()
    post_step(y0, args)
    out = propagate_fixed_step(rhs, post_step, y0, h, n_steps, record_every, args, compiled=compiled)
    return out[1]


def body_tensor(model: mujoco.MjModel, i: int) -> np.ndarray:
    """Inertia tensor of body ``i`` about its CoM in body axes, from principal moments and iquat."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, model.body_iquat[i])
    R = R.reshape(3, 3)
    return R @ np.diag(model.body_inertia[i]) @ R.T


# --------------------------------------------------------------------------------------
# the generated model


def test_model_matches_description():
    sc = make_spacecraft()
    m = multibody_model(sc)
    # MuJoCo diagonalizes fullinertia at compile time (eigenvectors stored as body_iquat);
    # rebuilding the tensor from the rounded quaternion costs a few tens of ulp of its norm
    tensor_tol = 64 * EPS
    hub = m.body("hub").id
    assert m.body_mass[hub] == sc.hub.mass
    assert_allclose(body_tensor(m, hub), sc.hub.inertia_Bc_B, rtol=0, atol=tensor_tol * 400.0)
    for w in sc.wheels:
        b = m.body(w.name)
        assert b.parentid[0] == hub and m.body_mass[b.id] == w.mass
        assert_array_equal(m.body_pos[b.id], 0.0)
        assert_allclose(body_tensor(m, b.id), w.inertia_B, rtol=0, atol=tensor_tol * w.js)
        j = m.joint(f"{w.name}_spin")
        assert j.type[0] == mujoco.mjtJoint.mjJNT_HINGE and j.bodyid[0] == b.id
        assert_array_equal(m.jnt_axis[j.id], w.spin_axis_B)
        a = m.actuator(f"{w.name}_motor")
        assert m.actuator_trnid[a.id, 0] == j.id and m.actuator_gear[a.id, 0] == 1.0
        assert not m.actuator_ctrllimited[a.id] and not m.actuator_forcelimited[a.id]
    for p in sc.panels:
        b = m.body(p.name)
        assert m.body_mass[b.id] == p.mass
        assert_array_equal(m.body_pos[b.id], p.r_HB_B)
        assert_array_equal(m.body_ipos[b.id], [-p.d, 0.0, 0.0])
        assert_allclose(body_tensor(m, b.id), np.diag(p.inertia_S), rtol=0, atol=tensor_tol * 30.0)
        j = m.joint(f"{p.name}_hinge")
        assert m.jnt_stiffness[j.id] == p.k and m.dof_damping[m.jnt_dofadr[j.id]] == p.c
        assert m.qpos_spring[m.jnt_qposadr[j.id]] == 0.0
        assert_array_equal(m.jnt_axis[j.id], [0.0, 1.0, 0.0])
    assert_array_equal(m.body("panel_px").quat, [0.0, 0.0, 0.0, 1.0])  # 180 deg about z
    assert_array_equal(m.body("panel_mx").quat, [1.0, 0.0, 0.0, 0.0])
    assert_array_equal(m.opt.gravity, 0.0)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    assert m.ngeom == 0


def test_initial_panel_coms_and_system_com():
    engine = orbit_engine()
    m = engine.model
    d = mujoco.MjData(m)
    d.qpos[m.jnt_qposadr[m.joint("panel_px_hinge").id]] = THETA0
    d.qpos[m.jnt_qposadr[m.joint("panel_mx_hinge").id]] = THETA0
    mujoco.mj_kinematics(m, d)
    x_com = HINGE_X + PANEL_D * math.cos(THETA0)
    z_com = PANEL_D * math.sin(THETA0)
    geometry_tol = 4 * EPS * 2.0  # [m] a few ulp of a 2 m lever arm
    assert_allclose(d.xipos[m.body("panel_px").id], [x_com, 0.0, z_com], rtol=0, atol=geometry_tol)
    assert_allclose(d.xipos[m.body("panel_mx").id], [-x_com, 0.0, z_com], rtol=0, atol=geometry_tol)
    for p in engine.sc.panels:  # the description's own geometry (BSM side) agrees
        assert_allclose(d.xipos[m.body(p.name).id], p.r_SB_B(THETA0), rtol=0, atol=geometry_tol)
    c, c_rate = engine.initial_com_B()
    total_mass = m.body_mass[1:].sum()
    assert_allclose(total_mass, 700.0 + 3e-6, rtol=1e-15)
    assert_allclose(c, [0.0, 0.0, 100.0 * z_com / total_mass], rtol=0, atol=geometry_tol)
    assert_allclose(c[2], 0.035642, atol=5e-7)  # physics.md section 4, printed to 6 digits
    assert_array_equal(c_rate, 0.0)
    # initial state: the system CoM is where the orbit elements put it
    y0 = engine.initial_state()
    traj = engine.outputs(np.zeros(1), y0[None, :])
    r, v = elements_to_rv(MU_EARTH, DEFAULT_ORBIT)
    assert_allclose(traj.r_CN_N[0], r, rtol=4 * EPS)
    assert_allclose(traj.v_CN_N[0], v, rtol=0, atol=16 * EPS * np.linalg.norm(v))
    assert_array_equal(traj.omega_BN_B[0], OMEGA0_B)
    assert_array_equal(traj.panel_theta[0], [THETA0, THETA0])


def test_mass_matrix_matches_description_kinematics():
    """``mj_fullM`` against the mass matrix built from the description's own (BSM) geometry:
    panel CoM ``r_H - d s1``, ``r_S' = d theta_dot s3``, ``omega_S/B = theta_dot s2``
    (physics.md section 4), wheels spinning about ``g`` at the hub origin."""
    sc = make_spacecraft()
    m = multibody_model(sc)
    d = mujoco.MjData(m)
    theta = [THETA0, math.radians(-30.0)]  # [rad] unequal deflections, both signs of sin
    for p, th in zip(sc.panels, theta):
        d.qpos[m.jnt_qposadr[m.joint(f"{p.name}_hinge").id]] = th
    mujoco.mj_fwdPosition(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)

    def body_velocities(qvel: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]:
        """(mass, CoM velocity, angular velocity, inertia about the CoM), B = N here."""
        v, w = qvel[0:3], qvel[3:6]
        out = [(sc.hub.mass, v + np.cross(w, sc.hub.r_BcB_B), w, sc.hub.inertia_Bc_B)]
        for k, wheel in enumerate(sc.wheels):
            out.append((wheel.mass, v, w + qvel[6 + k] * wheel.spin_axis_B, wheel.inertia_B))
        for k, (p, th) in enumerate(zip(sc.panels, theta)):
            s1, s2, s3 = p.dcm_SB(th)
            rate = qvel[6 + len(sc.wheels) + k]
            v_s = v + np.cross(w, p.r_SB_B(th)) + p.d * rate * s3
            out.append((p.mass, v_s, w + rate * s2, p.inertia_S_B(th)))
        return out

    basis = [body_velocities(e) for e in np.eye(m.nv)]
    expected = np.array(
        [
            [sum(mi * (vi @ vj) + wi @ inertia @ wj for (mi, vi, wi, inertia), (_, vj, wj, _) in zip(bi, bj)) for bj in basis]
            for bi in basis
        ]
    )
    # MuJoCo's composite-rigid-body algorithm vs this sum: round-off of ~700 kg x (2 m)^2 terms
    assert_allclose(full, expected, rtol=0, atol=1e-13 * np.abs(expected).max())


# --------------------------------------------------------------------------------------
# loads inside one derivative evaluation


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_jit)])
def test_gravity_force_on_every_body(compiled):
    engine = orbit_engine()
    m = engine.model
    rhs, _, args = engine.kernels(compiled)
    y0 = engine.initial_state()
    rhs(0.0, y0, args, np.empty_like(y0))
    data = engine.kernel_data(compiled)
    massive = [i for i in range(1, m.nbody) if m.body_mass[i] > 0]
    assert len(massive) == m.nbody - 1  # wheels (1e-6 kg) are gravity targets too
    for i in massive:
        r = data.xipos[i]
        expected = -MU_EARTH * m.body_mass[i] * r / np.linalg.norm(r) ** 3
        assert_allclose(data.xfrc_applied[i, :3], expected, rtol=4 * EPS)  # same formula, reordered
        assert_array_equal(data.xfrc_applied[i, 3:], 0.0)  # a pure force at the CoM
    assert_array_equal(data.xfrc_applied[0], 0.0)
    assert_array_equal(data.ctrl, [0.010, -0.015, 0.008])


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_jit)])
def test_external_torque_is_body_fixed(compiled):
    tau_B = np.array([0.2, -0.3, 0.4])  # [N m] scenarioCompareTorque
    sc = make_spacecraft(panels=False)
    engine = free_engine(make_case(sc, torques=(0.0, 0.0, 0.0), external_torque_B=tau_B, omega0_B=np.zeros(3)))
    y = engine.initial_state()
    q = np.array([0.3, -0.5, 0.7, 0.4])
    y[3:7] = q / np.linalg.norm(q)  # an arbitrary attitude: the torque must follow the hub
    ydot = engine.state_derivative(0.0, y, compiled=compiled)
    nq = engine.model.nq
    # at rest the frictionless wheels do not follow the hub about their spin axes, so
    # (I_hub + sum wheel tensors - sum js g g^T) omega_dot = tau (physics.md section 3, "Check")
    inertia = sc.bsm_hub_inertia - sum(w.js * np.outer(w.spin_axis_B, w.spin_axis_B) for w in sc.wheels)
    solve_tol = 64 * EPS  # two different LDL/LU solves of a well-conditioned 3x3 system
    assert_allclose(ydot[nq + 3 : nq + 6], np.linalg.solve(inertia, tau_B), rtol=solve_tol)
    assert_allclose(ydot[nq : nq + 3], 0.0, atol=1e-18)


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_jit)])
def test_compact_matches_balanced_wheel_equations(compiled):
    """Hub + wheels, spinning and tumbling, against physics.md section 3's closed form:
    ``([I] - sum js g g^T) omega_dot = -omega x [I] omega - sum js Omega omega x g - sum g u``
    and ``Omega_dot = u / js - g . omega_dot``, ``[I]`` = core + the wheel tensors."""
    sc = make_spacecraft(panels=False)
    omega = np.array([0.3, -0.2, 0.25])  # [rad/s]
    case = make_case(sc, wheel_speeds=(30.0, -20.0, 25.0), omega0_B=omega)
    engine = free_engine(case)
    y = engine.initial_state()
    q = np.array([0.3, -0.5, 0.7, 0.4])
    y[3:7] = q / np.linalg.norm(q)
    ydot = engine.state_derivative(0.0, y, compiled=compiled)
    nq = engine.model.nq
    inertia = sc.bsm_hub_inertia
    rhs = -np.cross(omega, inertia @ omega)
    lhs = inertia.copy()
    speeds, motor = case.initial.wheel_speeds, case.inputs.wheel_torque.at(0.0)
    for w, Omega, u in zip(sc.wheels, speeds, motor):
        g = w.spin_axis_B
        lhs -= w.js * np.outer(g, g)
        rhs -= w.js * Omega * np.cross(omega, g) + g * u
    omega_dot = np.linalg.solve(lhs, rhs)
    wheel_dot = [u / w.js - w.spin_axis_B @ omega_dot for w, u in zip(sc.wheels, motor)]
    # the 3e-6 kg wheel masses sit at the hub origin and change nothing; what is left is
    # round-off of two different 3x3 solves (measured 6e-15 relative)
    model_tol = 1e-13
    assert_allclose(ydot[nq + 3 : nq + 6], omega_dot, rtol=model_tol)
    assert_allclose(ydot[nq + 6 : nq + 9], wheel_dot, rtol=model_tol)
    assert_allclose(ydot[nq : nq + 3], 0.0, atol=1e-15)  # no force: the hub origin (= CoM) does not accelerate


# --------------------------------------------------------------------------------------
# fast path against reference path


@needs_jit
def test_fast_path_equals_reference_in_orbit():
    engine = orbit_engine()
    n_steps, h = 1000, 0.1  # [s]
    fast = run(engine, h, n_steps, 100, compiled=True)
    ref = run(engine, h, n_steps, 100, compiled=False)
    # same C functions, same operation order: identical, allow 1e-12 relative for compilers
    scale = np.maximum(np.abs(ref).max(axis=0), 1e-300)
    assert np.all(np.abs(fast - ref) <= 1e-12 * scale)


@needs_jit
def test_point_mass_fast_equals_reference_and_kepler():
    case = compare_orbit.cases(compare_orbit.validate_parameters())["main"]
    # two orbits at dt = 10 s, sampled every 60 s (scenarioCompareOrbit)
    assert (case.grid.dt, case.grid.n_steps, case.grid.record_every) == (10.0, 1164, 6)
    assert case.spacecraft.hub.mass == 750.0 and np.array_equal(np.diag(case.spacecraft.hub.inertia_Bc_B), [900.0, 800.0, 600.0])
    r, v = elements_to_rv(MU_EARTH, DEFAULT_ORBIT)
    assert np.array_equal(case.initial.r_CN_N, r) and np.array_equal(case.initial.v_CN_N, v)
    engine = MujocoPointMassEngine(case)
    fast = engine.propagate(compiled=True)
    ref = engine.propagate(compiled=False)
    assert_allclose(fast.r_CN_N, ref.r_CN_N, rtol=1e-12)
    truth_r, _ = KeplerOrbit.from_classical(MU_EARTH, *dataclasses.astuple(DEFAULT_ORBIT)).states(fast.t_s)
    err = np.linalg.norm(fast.r_CN_N - truth_r, axis=1).max()
    # RK4 truncation at dt = 10 s; Basilisk's MJScene gives 3.0468e-2 m (scenarios.md)
    assert_allclose(err, 3.0468e-2, rtol=1e-3)
    assert fast.sigma_BN is None and fast.omega_BN_B is None


# --------------------------------------------------------------------------------------
# free floating: conservation, unit quaternion, convergence order


def energy_and_momentum(engine, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total mechanical energy [J] and angular momentum about the system CoM [N m s] (N),
    from the bodies (``MujocoMultibodyEngine.invariants``)."""
    H, E, _ = engine.invariants(states)
    return E, H


def free_floating(motors: bool = False) -> MujocoMultibodyEngine:
    """scenarioCompareRwPanels' spacecraft without damping, wheels spinning, at rest in space."""
    torques = (0.010, -0.015, 0.008) if motors else (0.0, 0.0, 0.0)  # [N m]
    sc = make_spacecraft(damping=0.0)
    return free_engine(make_case(sc, torques=torques, wheel_speeds=(30.0, -20.0, 25.0)))  # [rad/s]


# Conservation tolerance of momentum and CoM over 120 s at dt = 0.02 s: RK4 truncation is
# ~1e-10 (measured 9e-11 for momentum, scaling as dt^4), round-off ~1e-14.
CONSERVATION_TOL = 1e-9
# Energy: RK4 is dissipative on the ~1.3 rad/s panel modes, per step 1 - (omega dt)^6 / 72,
# i.e. a drift linear in time and in dt^5. Measured 2.6e-9 relative over 120 s (3e-8 with the
# wheels at rest, where the total energy is smaller); a modelling error would be O(1).
ENERGY_TOL = 1e-8
PANEL_ARM = 2.0  # [m] hub origin to panel CoM, the length scale of CoM round-off


@needs_jit
@pytest.mark.parametrize("motors", [False, True])
def test_free_floating_conservation(motors):
    """scenarioCompareRwPanels without damping: dt 0.02 s, 120 s."""
    engine = free_floating(motors)
    states = run(engine, 0.02, 6000, 250, compiled=True)
    energy, momentum = energy_and_momentum(engine, states)
    # cross-check the body sum against MuJoCo's own subtree momentum at t = 0
    m, d = engine.model, mujoco.MjData(engine.model)
    d.qpos[:], d.qvel[:] = states[0, : m.nq], states[0, m.nq :]
    mujoco.mj_fwdPosition(m, d)
    mujoco.mj_fwdVelocity(m, d)
    mujoco.mj_subtreeVel(m, d)
    assert_allclose(d.subtree_angmom[1], momentum[0], rtol=1e-12)
    # motor torques are internal: momentum is conserved with or without them
    assert np.abs(momentum - momentum[0]).max() <= CONSERVATION_TOL * np.linalg.norm(momentum[0])
    if not motors:  # motor torques do work on the wheels
        assert np.abs(energy - energy[0]).max() <= ENERGY_TOL * abs(energy[0])
    assert_allclose(np.linalg.norm(states[:, 3:7], axis=1), 1.0, rtol=0, atol=4 * EPS)
    traj = engine.outputs(np.zeros(len(states)), states)
    # no external force: the system CoM stays at rest at the origin
    assert np.abs(traj.r_CN_N).max() <= CONSERVATION_TOL * PANEL_ARM


@needs_jit
def test_energy_error_is_rk4_truncation():
    """The energy drift shrinks as dt^5 (RK4's dissipation on oscillatory modes)."""
    engine = free_floating()
    drift = []
    for h in (0.02, 0.01):  # [s]
        n = int(round(120.0 / h))
        energy, _ = energy_and_momentum(engine, run(engine, h, n, n // 12, compiled=True))
        drift.append(np.abs(energy - energy[0]).max())
    assert 4.5 <= math.log2(drift[0] / drift[1]) <= 5.5  # measured 5.0


@needs_jit
def test_fourth_order_convergence():
    """Halving dt divides the error against a fine-step solution by ~2^4, quaternion included."""
    sc = make_spacecraft(damping=0.0)
    engine = free_engine(make_case(sc, torques=(0.0, 0.0, 0.0), wheel_speeds=(30.0, -20.0, 25.0),
                                   omega0_B=np.array([0.3, -0.2, 0.25])))  # [rad/s] brisk, for measurable errors
    t_end = 8.0  # [s] about 1.6 panel periods
    fine = run(engine, t_end / 1600, 1600, 0, compiled=True)[0]
    errors = {}
    for h in (0.1, 0.05):
        y = run(engine, h, int(round(t_end / h)), 0, compiled=True)[0]
        errors[h] = np.abs(y - fine)
    nq = engine.model.nq
    for block in (slice(None), slice(3, 7), slice(nq, None)):
        order = math.log2(errors[0.1][block].max() / errors[0.05][block].max())
        assert 3.6 <= order <= 4.4, (block, order)  # observed 4.0-4.1 at these steps


# --------------------------------------------------------------------------------------
# the shortened smooth-dynamics pipeline


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_jit)])
@pytest.mark.parametrize("panels", [True, False])
def test_shortened_pipeline_equals_mj_forward(compiled, panels):
    """The kernels' stages (kinematics, CoM frames, mass matrix, transmission, velocities,
    passive and bias forces, actuation, acceleration) give the accelerations of MuJoCo's full
    ``mj_forward`` with the same loads, bit for bit, at a generic state with wheel motors on."""
    engine = orbit_engine(make_spacecraft(panels=panels))
    rhs, _, args = engine.kernels(compiled)
    rng = np.random.default_rng(7)
    y = engine.initial_state()
    m = engine.model
    y[m.nq:] += 0.05 * rng.standard_normal(m.nv)  # rates, wheel speeds, hinge rates
    ydot = np.empty_like(y)
    rhs(0.0, y, args, ydot)
    data = args._data if compiled else args.data
    full = mujoco.MjData(m)
    full.qpos[:] = data.qpos
    full.qvel[:] = data.qvel
    full.ctrl[:] = data.ctrl
    full.xfrc_applied[:] = data.xfrc_applied
    full.qfrc_applied[:] = data.qfrc_applied
    mujoco.mj_forward(m, full)
    assert m.nu > 0 and np.any(full.qfrc_actuator != 0.0)  # the actuation path is exercised
    assert_array_equal(ydot[m.nq:], full.qacc)


def test_shortened_pipeline_refuses_models_it_would_get_wrong():
    from dyncompare.engines.mujoco.kernels import check_smooth_only  # noqa: PLC0415

    engine = orbit_engine()
    check_smooth_only(engine.model)  # the generated model is accepted
    spec = mujoco.MjSpec.from_string(
        "<mujoco><worldbody><body><freejoint/><geom size='1'/></body></worldbody></mujoco>")
    with pytest.raises(ValueError, match="constraints enabled.*contacts enabled"):
        check_smooth_only(spec.compile())


@pytest.mark.parametrize("diag", [(900.0, 800.0, 600.0), (600.0, 800.0, 900.0), (1200.0, 2000.0, 1900.0)])
def test_body_inertia_in_any_order_compiles_to_the_tensor(diag):
    """A diagonal inertia in any order compiles to that tensor (MuJoCo sorts the moments and
    rotates the inertial frame; the rotation is lost if ipos is unset, which is refused).
    Tolerance: the 90-degree rotation quaternion (entries 1/sqrt(2)) rounds, 8e-15 relative
    measured."""
    from dyncompare.engines.mujoco.spec_parts import _new_spec, set_body_inertia  # noqa: PLC0415

    spec = _new_spec("t")
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.explicitinertial = True
    body.mass = 1.0
    with pytest.raises(ValueError, match="ipos"):
        set_body_inertia(body, np.diag(diag))
    body.ipos = [0.0, 0.0, 0.0]
    set_body_inertia(body, np.diag(diag))
    tol = dict(rtol=0.0, atol=2e-14 * max(diag))
    assert_allclose(body_tensor(spec.compile(), 1), np.diag(diag), **tol)
    hub = Hub(600.0, np.diag(diag))
    model = MujocoMultibodyEngine(make_case(Spacecraft(hub, (), ()))).model
    assert_allclose(body_tensor(model, 1), np.diag(diag), **tol)
