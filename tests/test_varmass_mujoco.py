"""The MuJoCo variable-mass engine (dyncompare.engines.mujoco.varmass) against the variable-mass
BSM (dyncompare.engines.bsm.varmass) and against physics.

Tolerances are named where they are used; the measured values are in the docstrings
(dt 0.05 s, RK4, series.md spacecraft)."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.engines.mujoco.varmass import (PENDULUM_BODY, PENDULUM_JOINTS, TANK_BODY, VarMassMujoco,
                                               varmass_model)
from dyncompare.orbits import MU_EARTH
from dyncompare.spacecraft.propulsion import Thruster, series_spacecraft

from varmass_helpers import series_initial_state

DT = 0.05
Z = np.zeros(3)
EPS = np.finfo(float).eps
#: rows of VarMassBsm's state: sigma_BN, omega_BN_B, slosh coordinates and rates
SIGMA, OMEGA = slice(6, 9), slice(9, 12)
SLOSH = [13, 14, 15, 16, 18, 19, 21, 22, 24, 25]


def _pair(sc, mu=0.0, **kw):
    """The two engines on the same description and options."""
    bsm_kw = {k: v for k, v in kw.items() if k in ("update_only", "first_stage_zero_flow", "tank_inertia_rate")}
    return VarMassBsm(sc, mu, **bsm_kw), VarMassMujoco(sc, mu, **kw)


def _max_diff(mj, bsm, s_mj, s_bsm):
    """Largest |difference| of attitude, rate, slosh states and masses over the records."""
    d = np.abs(mj.to_bsm_layout(s_mj) - s_bsm)
    return {"sigma": d[:, SIGMA].max(), "omega": d[:, OMEGA].max(), "slosh": d[:, SLOSH].max(),
            "mass": d[:, bsm.mass_index()].max(), "r_B": d[:, 0:3].max(), "v_B": d[:, 3:6].max()}


# ------------------------------------------------------------------------------------ model


def test_model_matches_description():
    """Bodies, masses, inertias and joints from the description; the point masses' placeholder
    inertia is exactly 0 in the compiled model; the pendulum's bob sits at the BSM's
    ``d + [P0] L (c_phi c_theta, s_phi c_theta, -s_theta)`` for any (phi, theta) (to the
    composition of two axis rotations: 8 eps of the 1.1 m lever)."""
    sc = series_spacecraft()
    m = varmass_model(sc)
    hub = m.body("hub").id
    assert m.body_mass[hub] == sc.dry_mass
    np.testing.assert_array_equal(m.body_inertia[hub], sc.dry_inertia_B)
    np.testing.assert_array_equal(m.body_iquat[hub], [1.0, 0.0, 0.0, 0.0])
    tank = m.body(TANK_BODY).id
    assert m.body_mass[tank] == sc.load_mass and m.body_dofnum[tank] == 0
    np.testing.assert_allclose(m.body_inertia[tank], 0.4 * sc.load_mass * 0.75**2, rtol=EPS)
    pend = m.body(PENDULUM_BODY).id
    assert m.body_mass[pend] == sc.pendulum.mass
    for i, s in enumerate(sc.smds):
        b = m.body(f"smd{i}").id
        j = m.joint(f"smd{i}_rho").id
        assert m.body_mass[b] == s.mass and m.jnt_stiffness[j] == s.k and m.dof_damping[m.jnt_dofadr[j]] == s.c
        np.testing.assert_array_equal(m.body_inertia[b], 0.0)
    np.testing.assert_array_equal(m.body_inertia[pend], 0.0)
    d = mujoco.MjData(m)
    qa = m.jnt_qposadr[m.joint(PENDULUM_JOINTS[0]).id]
    rng = np.random.default_rng(3)
    for phi, theta in rng.uniform(-1.2, 1.2, size=(5, 2)):
        d.qpos[:] = m.qpos0
        d.qpos[qa:qa + 2] = phi, theta
        mujoco.mj_kinematics(m, d)
        l_P0 = sc.pendulum.length * np.array([math.cos(phi) * math.cos(theta), math.sin(phi) * math.cos(theta),
                                               -math.sin(theta)])
        expect = sc.tank.r_TB_B + sc.pendulum.dcm_B_P0 @ l_P0
        np.testing.assert_allclose(d.xipos[pend], expect, rtol=0, atol=8 * EPS * 1.2)


def test_rewritten_mass_properties_equal_mj_setConst():
    """After one evaluation at depleted masses the model's body_mass, body_inertia and
    body_subtreemass are those of a model compiled at these masses (and body_subtreemass that
    mj_setConst computes), and the derivative is that of such a model: the cheap in-place
    rewrite leaves nothing stale that the forward dynamics reads."""
    sc = series_spacecraft()
    mj = VarMassMujoco(sc, MU_EARTH, frame="com_relative")
    y = mj.initial_state(*series_initial_state(MU_EARTH))
    y[mj.o_mass:mj.o_mass + 5] *= np.array([0.7, 0.6, 0.5, 0.4, 0.3])
    rhs, _, args, _ = mj.kernels(False)
    rhs(0.0, y, args, np.zeros_like(y))
    masses = y[mj.o_mass:mj.o_mass + 5]
    scaled = dataclasses.replace(sc, tank=dataclasses.replace(sc.tank, propellant_mass=float(masses.sum())),
                                 pendulum=dataclasses.replace(sc.pendulum, mass=float(masses[1])),
                                 smds=tuple(dataclasses.replace(s, mass=float(x)) for s, x in zip(sc.smds, masses[2:])))
    fresh = varmass_model(scaled)
    model = mj.model
    np.testing.assert_allclose(model.body_mass, fresh.body_mass, rtol=4 * EPS)
    np.testing.assert_allclose(model.body_inertia, fresh.body_inertia, rtol=4 * EPS)
    np.testing.assert_allclose(model.body_subtreemass, fresh.body_subtreemass, rtol=4 * EPS)
    copy = model.__copy__()
    mujoco.mj_setConst(copy, mujoco.MjData(copy))
    np.testing.assert_allclose(model.body_subtreemass, copy.body_subtreemass, rtol=4 * EPS)
    # and the derivative equals that of an engine compiled at the depleted masses (every
    # mj_setConst constant fresh): measured bit-identical, bound 4 eps of each component's scale
    ydot = np.zeros_like(y)
    rhs(0.0, y, VarMassMujoco(sc, MU_EARTH, frame="com_relative").args(False), ydot)
    fresh_engine = VarMassMujoco(scaled, MU_EARTH, frame="com_relative")
    ydot_fresh = np.zeros_like(y)
    rhs(0.0, y, fresh_engine.args(False), ydot_fresh)
    np.testing.assert_allclose(ydot, ydot_fresh, rtol=4 * EPS, atol=4 * EPS * np.abs(ydot).max())


def test_pendulum_damping_is_the_bob_force():
    """The pendulum's generalized damping force equals J^T (-d J q') with J the bob's
    position Jacobian in the hub frame from MuJoCo's own mj_jac (hub at rest): the BSM's
    damping force -d l' on the bob, exactly (to 16 eps of the force)."""
    sc = series_spacecraft()
    mj = VarMassMujoco(sc, 0.0)
    y = mj.initial_state(Z, Z, Z, Z)
    nq = mj.model.nq
    y[mj.pend_qpos:mj.pend_qpos + 2] = 0.3, -0.5
    y[nq + mj.pend_dof:nq + mj.pend_dof + 2] = 0.05, -0.07
    y[nq:nq + 6] = 0.0
    rhs, _, a, _ = mj.kernels(False)
    rhs(0.0, y, a, np.zeros_like(y))
    m, d = a._model, a._data
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, None, d.xipos[m.body(PENDULUM_BODY).id], m.body(PENDULUM_BODY).id)
    J = jacp[:, mj.pend_dof:mj.pend_dof + 2]
    q_dot = y[nq + mj.pend_dof:nq + mj.pend_dof + 2]
    Q = J.T @ (-sc.pendulum.damping * (J @ q_dot))
    got = d.qfrc_applied[mj.pend_dof:mj.pend_dof + 2]
    np.testing.assert_allclose(got, Q, rtol=0, atol=16 * EPS * np.abs(Q).max())


def test_compiled_matches_reference_bitwise():
    """The compiled kernel runs the same pieces as the plain path: bit-identical states."""
    sc = series_spacecraft()
    for kw in (dict(frame="com_relative", gravity="uniform", update_only=False), dict(frame="inertial")):
        mj = VarMassMujoco(sc, MU_EARTH, first_stage_zero_flow=True, **kw)
        y0 = mj.initial_state(*series_initial_state(MU_EARTH))
        _, ref = mj.propagate(y0, DT, 20, 5, compiled=False)
        _, fast = mj.propagate(y0, DT, 20, 5, compiled=True)
        np.testing.assert_array_equal(ref, fast)


def test_outputs_are_the_bsm_quantities():
    """outputs(): the system CoM of the initial state is the one asked for (measured exact;
    bounds 1e-8 m of 7000 km, 1e-11 m/s) and over 10 s of the burn equals the BSM's com_state
    (measured 3.3e-9 m, 8e-12 m/s; bounds 1e-7 m, 1e-9 m/s); the slosh and mass columns are the
    BSM's states."""
    sc = series_spacecraft()
    bsm, mj = _pair(sc, MU_EARTH, gravity="uniform", frame="com_relative")
    state = series_initial_state(MU_EARTH)
    t, s_b = bsm.propagate(bsm.initial_state(*state), DT, 200, 50)
    t, s_m = mj.propagate(mj.initial_state(*state), DT, 200, 50, compiled=True)
    out = mj.outputs(t, s_m)
    np.testing.assert_allclose(out["r_CN_N"][0], state[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(out["v_CN_N"][0], state[1], rtol=0, atol=1e-11)
    com_b = [bsm.com_state(y) for y in s_b]
    np.testing.assert_allclose(out["r_CN_N"], [r for r, _ in com_b], rtol=0, atol=1e-7)
    np.testing.assert_allclose(out["v_CN_N"], [v for _, v in com_b], rtol=0, atol=1e-9)
    np.testing.assert_allclose(out["rho"], s_b[:, [18, 21, 24]], rtol=0, atol=1e-13)
    np.testing.assert_array_equal(out["m_smd"], s_b[:, [20, 23, 26]])
    np.testing.assert_allclose(out["phi"], s_b[:, 13], rtol=0, atol=1e-13)
    assert out["m_total"][-1] == pytest.approx(sc.wet_mass - sc.mass_flow * t[-1], abs=1e-10)


# ------------------------------------------------------------------------------ mass budget


@pytest.mark.parametrize("lag, use_thruster", [(False, True), (True, True), (False, False)])
def test_mass_budget_identical_to_bsm(lag, use_thruster):
    """Every mass state is bit-identical to the BSM's (the same depletion law, the same
    arithmetic, the same RK4), with the thrust or the series' leak variant, and the total mass
    is the initial mass minus the integral of the flow (one missing first stage, mdot dt / 6,
    with the lag) to 1e-10 kg; the leak variant's attitude and slosh agree to round-off
    (bounds as test_burn_agrees_with_bsm_uniform_gravity)."""
    sc = series_spacecraft(use_thruster=use_thruster)
    bsm, mj = _pair(sc, MU_EARTH, first_stage_zero_flow=lag, gravity="uniform", frame="com_relative")
    state = series_initial_state(MU_EARTH)
    n = 200
    t, s_b = bsm.propagate(bsm.initial_state(*state), DT, n, 20)
    _, s_m = mj.propagate(mj.initial_state(*state), DT, n, 20, compiled=True)
    np.testing.assert_array_equal(mj.to_bsm_layout(s_m)[:, bsm.mass_index()], s_b[:, bsm.mass_index()])
    used = sc.mass_flow * (t - (DT / 6.0 if lag else 0.0) * (t > 0))
    total = np.array([mj.total_mass(y) for y in s_m])
    assert np.abs(total - (sc.wet_mass - used)).max() < 1e-10
    if not use_thruster:
        d = _max_diff(mj, bsm, s_m, s_b)
        assert d["sigma"] < 5e-13 and d["omega"] < 1e-13 and d["slosh"] < 1e-12


# ------------------------------------------------------------------- no flow: conservation


def _no_flow(damped: bool):
    sc0 = series_spacecraft()
    pend = sc0.pendulum if damped else dataclasses.replace(sc0.pendulum, damping=0.0)
    smds = sc0.smds if damped else tuple(dataclasses.replace(s, c=0.0) for s in sc0.smds)
    return dataclasses.replace(sc0, thruster=None, pendulum=pend, smds=smds)


def test_no_flow_conserves_momentum_and_energy():
    """Thruster off, zero flow, free space: a rigid spacecraft with slosh. MuJoCo's own
    invariants (subtree angular momentum about the CoM, kinetic energy about the CoM + springs)
    equal the BSM's at the same state (measured 1e-16, 3e-16 relative; bound 1e-12) and,
    undamped, are conserved to RK4 truncation over 60 s (measured: momentum 1.5e-11, energy
    8.6e-9 relative, both the BSM's own drift to three digits; bound 1e-8 as the BSM's test);
    damped, the momentum is conserved and the energy decreases at every record."""
    omega0 = np.array([0.01, -0.02, 0.015])
    for damped in (False, True):
        sc = _no_flow(damped)
        bsm, mj = _pair(sc, 0.0)
        _, s = mj.propagate(mj.initial_state(Z, Z, Z, omega0), DT, 1200, 100, compiled=True)
        _, _, H, E = mj.com_and_invariants(s)
        H_b, E_b = bsm.momentum_and_energy(mj.to_bsm_layout(s)[0])
        np.testing.assert_allclose(H[0], H_b, rtol=1e-12, atol=1e-12 * np.linalg.norm(H_b))
        assert E[0] == pytest.approx(E_b, rel=1e-12)
        assert np.linalg.norm(H - H[0], axis=1).max() / np.linalg.norm(H[0]) < 1e-8
        if damped:
            assert np.all(np.diff(E) < 0.0)
        else:
            assert np.abs(E - E[0]).max() / E[0] < 1e-8
        assert mj.total_mass(s[-1]) == sc.wet_mass


def test_no_flow_agrees_with_bsm():
    """Thruster off, zero flow, free space, 20 s: the two engines agree to the round-off floor
    (measured: sigma 2.5e-16, omega 1.7e-18 rad/s, slosh 2.2e-16; bounds 400x the measured
    sigma: far below the quaternion-vs-MRP truncation difference a spinning case shows, see
    test_off_axis_thrust_torque_agrees_with_bsm)."""
    sc = _no_flow(True)
    bsm, mj = _pair(sc, 0.0)
    state = (Z, Z, Z, np.array([0.01, -0.02, 0.015]))
    _, s_b = bsm.propagate(bsm.initial_state(*state), DT, 400, 40)
    _, s_m = mj.propagate(mj.initial_state(*state), DT, 400, 40, compiled=True)
    d = _max_diff(mj, bsm, s_m, s_b)
    assert d["sigma"] < 1e-13 and d["omega"] < 1e-14 and d["slosh"] < 1e-13 and d["mass"] == 0.0


# --------------------------------------------------------------------------- with the burn


@pytest.mark.parametrize("update_only", [True, False])
def test_burn_agrees_with_bsm_uniform_gravity(update_only):
    """The series.md burn in orbit, 20 s, gravity at the system CoM (the BSM's model) and the
    com_relative frame: the engines agree to the round-off floor with the mass-rate terms off
    (update_only) and on (MuJoCo: as generalized forces). Measured: sigma 2e-15 / 5e-15,
    omega 1e-16 / 1e-15 rad/s, slosh 7e-15, r_B 7e-9 m (1e-15 of 7000 km), masses identical;
    bounds 100x. The floor is the BSM's: its uniform gravity enters as 24 kN at B and
    c x F_g that its Schur solve cancels (its omega_dot with and without mu differ by 6.5e-11
    relative, the same as the engines' difference)."""
    sc = series_spacecraft()
    bsm, mj = _pair(sc, MU_EARTH, update_only=update_only, gravity="uniform", frame="com_relative")
    state = series_initial_state(MU_EARTH)
    _, s_b = bsm.propagate(bsm.initial_state(*state), DT, 400, 40)
    _, s_m = mj.propagate(mj.initial_state(*state), DT, 400, 40, compiled=True)
    d = _max_diff(mj, bsm, s_m, s_b)
    assert d["sigma"] < 5e-13 and d["omega"] < 1e-13 and d["slosh"] < 1e-12 and d["mass"] == 0.0
    assert d["r_B"] < 1e-6 and d["v_B"] < 1e-9


def test_off_axis_thrust_torque_agrees_with_bsm():
    """A thruster off the CoM axis (0.3 m, 0.1 m offsets, tilted): the thrust applied as a force
    at its location (xfrc_applied: force + its moment about the hub CoM) gives the BSM's
    r_Th x F torque; free space, 10 s, the spacecraft spins up to 0.6 rad/s. Rates and slosh
    agree to round-off (measured 1e-16; bound 1e-14); the attitudes differ by the RK4
    truncation of the two attitude parameterizations (quaternion, MRP): measured 2.3e-10 at
    dt 0.05 s and 1.4e-11 at 0.025 s, the dt^4 ratio 16 (bound: ratio in [12, 20])."""
    sc = dataclasses.replace(series_spacecraft(),
                             thruster=Thruster(445.0, 234.0, np.array([0.3, 0.1, -1.5]), np.array([0.05, 0.0, 1.0])))
    d_sigma = []
    for dt, n in ((DT, 200), (DT / 2, 400)):
        bsm, mj = _pair(sc, 0.0)
        _, s_b = bsm.propagate(bsm.initial_state(Z, Z, Z, Z), dt, n, n // 10)
        _, s_m = mj.propagate(mj.initial_state(Z, Z, Z, Z), dt, n, n // 10, compiled=True)
        d = _max_diff(mj, bsm, s_m, s_b)
        assert np.abs(s_b[-1, OMEGA]).max() > 0.5
        assert d["omega"] < 1e-14 and d["slosh"] < 1e-14
        d_sigma.append(d["sigma"])
    assert 12.0 < d_sigma[0] / d_sigma[1] < 20.0


def _rates_at(mj, state, mu_scale=1.0):
    """Initial derivative (omega_dot, slosh accelerations) and the state, of the series burn."""
    y = mj.initial_state(*state)
    rhs, _, a, _ = mj.kernels(False)
    dy = np.zeros_like(y)
    rhs(0.0, y, a, dy)
    nq = mj.model.nq
    return dy[nq + 3:nq + mj.model.nv], y, a


def test_per_body_gravity_difference_is_the_tidal_field():
    """MuJoCo's default per-body gravity against the BSM's uniform field differs by the tidal
    field T = mu / r^3 (3 r r^T - I) (its first order; the next is size / r ~ 1e-7 smaller):
    (a) at the first evaluation each damper's acceleration differs by p_i . T (x_i - c)
    (4.6e-8, 2.3e-8, 8.0e-7 m/s^2; measured within 1.1 %, bound 3 %: the tidal loads on the
    other masses change the hub's acceleration at the 1e-10 m/s^2 level); (b) the whole difference (omega_dot, slosh) scales as r^-3: at twice the
    radius, same body-frame state, 1/8 of it to 1e-5 relative. Integrated over the 900 s burn this
    is the gravity-gradient torque growing as the attitude leaves the velocity frame (measured:
    sigma 1.1e-2, pitch-rate retention 0.605 against the BSM's 0.710)."""
    sc = series_spacecraft()
    r, v, sigma, omega = series_initial_state(MU_EARTH)
    diffs = []
    for scale in (1.0, 2.0):
        state = (scale * r, v / math.sqrt(scale), sigma, omega)
        uni = VarMassMujoco(sc, MU_EARTH, gravity="uniform", frame="com_relative")
        per = VarMassMujoco(sc, MU_EARTH, gravity="per_body", frame="com_relative")
        d_uni, y, _ = _rates_at(uni, state)
        d_per, _, a = _rates_at(per, state)
        diffs.append(d_per - d_uni)
        if scale == 1.0:
            r_C = per.com_and_invariants(y)[0][0]
            rn = np.linalg.norm(r_C)
            T = MU_EARTH / rn**3 * (3.0 * np.outer(r_C, r_C) / rn**2 - np.eye(3))
            c_N = a._data.subtree_com[0]
            R = a._data.xmat[per.hub_id].reshape(3, 3)
            for i, s in enumerate(sc.smds):
                x_i = a._data.xipos[per.mass_body[2 + i]]
                expect = (R @ s.axis) @ T @ (x_i - c_N)
                got = diffs[0][5 + i]
                assert got == pytest.approx(expect, rel=3e-2)
    np.testing.assert_allclose(diffs[1], diffs[0] / 8.0, rtol=1e-5, atol=1e-5 * np.abs(diffs[0]).max() / 8.0)


# ------------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("make, word", [
    (lambda: VarMassMujoco(series_spacecraft(), gravity="field"), "gravity"),
    (lambda: VarMassMujoco(series_spacecraft(), frame="rotating"), "frame"),
    (lambda: VarMassMujoco(series_spacecraft(), mu=-1.0), "mu"),
    (lambda: VarMassMujoco(series_spacecraft(), tank_inertia_rate="x"), "tank_inertia_rate"),
    (lambda: VarMassMujoco("spacecraft"), "sc"),
])
def test_bad_input(make, word):
    with pytest.raises(ValueError, match=word):
        make()

