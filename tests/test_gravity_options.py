"""Engine options: MuJoCo's uniform gravity and CoM-relative frame, the BSM's gravity-gradient torque.

Truths used: Newton's point-mass field (the per-body and uniform forces of a body at the
system CoM are the same force); the gravity-gradient torque of a rigid body,
``3 mu / r^3 (r_hat x [I] r_hat)`` (Basilisk's GravityGradientEffector, Schaub & Junkins
section 4.2), computed by hand for a diagonal inertia; its point-mass limit (the torque of
point masses tends to the formula with their point-mass inertia as ``d / r -> 0``); the
Kepler orbit of the system CoM; Galilean invariance (free floating, the translating frame
changes nothing); and the engines' reference paths (the compiled paths must agree).

The full-orbit comparisons reuse the scenario's cases at its defaults (58285 steps each).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dyncompare import metrics
from dyncompare.case import Case, InitialState, Inputs, TimeGrid, as_gravity
from dyncompare.case.options import EngineOptions
from dyncompare.engines.bsm import gravity_gradient as gg
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco.engine import MujocoMultibodyEngine
from dyncompare.jit import JIT_ENABLED
from dyncompare.orbits import MU_EARTH
from dyncompare.runner import run_case
from dyncompare.scenarios import compare_orbit, compare_orbit_multibody as mb, compare_rw_panels as rwp
from dyncompare.scenarios.common import kepler_truth, orbit_elements
from dyncompare.spacecraft import Hub, Spacecraft

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="the fast path needs numba (JIT disabled)")

#: the compact regime's cross-engine attitude bound of the scenario check [rad] (its floor is ~1e-4)
COMPACT_BOUND_RAD = 1e-3


def att(a, b) -> np.ndarray:
    return metrics.attitude_difference(a.sigma_BN, b.sigma_BN)


# ---------------------------------------------------------------------- options and the case
def test_options_are_validated_naming_the_option():
    assert EngineOptions().is_default
    for name, bad in (("mujoco_gravity", "per-body"), ("mujoco_frame", "rotating"), ("bsm_gravity_gradient", True)):
        with pytest.raises(ValueError, match=name):
            EngineOptions(**{name: bad})
    case = mb.cases(mb.validate_parameters(n_orbits=0.02))["compact"]
    with pytest.raises(ValueError, match="options"):
        case.replace(options="uniform")
    with pytest.raises(ValueError, match="mujoco_gravity"):
        mb.validate_parameters(mujoco_gravity="center")
    assert case.options == EngineOptions() and case.replace(options=EngineOptions("uniform")).options.mujoco_gravity == "uniform"


def test_translational_only_bsm_refuses_a_gradient_torque():
    case = compare_orbit.cases(compare_orbit.validate_parameters())["main"]
    with pytest.raises(ValueError, match="bsm_gravity_gradient"):
        BsmEngine(case.replace(options=EngineOptions(bsm_gravity_gradient="bodies")))


# ---------------------------------------------------------------------- the gradient torque, static
def _bare_hub_case(inertia, r_CN_N, sigma_BN=(0.0, 0.0, 0.0), gradient="system_inertia") -> Case:
    sc = Spacecraft(Hub(500.0, np.diag(inertia)))  # [kg]
    v = np.array([0.0, 7.5e3, 0.0])  # [m/s]
    return Case(sc, InitialState(np.asarray(r_CN_N, float), v, sigma_BN=np.asarray(sigma_BN, float)),
                TimeGrid(0.1, 1, 1), as_gravity(MU_EARTH), options=EngineOptions(bsm_gravity_gradient=gradient))


def test_system_inertia_torque_is_the_gravity_gradient_effector_formula():
    """Hand computation: I = diag(A, B, C), r_hat = (1, 1, 0)/sqrt(2) in B gives
    3 mu / r^3 (r_hat x I r_hat) = 3 mu / r^3 (0, 0, (B - A) / 2); a 90 deg yaw of the body
    (sigma = tan(pi/8) z) swaps the B components of r_hat and the sign of the torque."""
    A, B, C = 100.0, 200.0, 300.0  # [kg m^2]
    r = 7.0e6  # [m]
    r_N = r * np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    k = 3.0 * MU_EARTH / r**3
    hand = np.array([0.0, 0.0, k * (B - A) / 2.0])  # [N m]
    got = gg.system_inertia_torque_B(MU_EARTH, r_N, np.eye(3), np.diag([A, B, C]))
    assert_allclose(got, hand, rtol=1e-14, atol=1e-14 * abs(hand[2]))
    # r_hat = (0.6, 0, 0.8): 3 mu/r^3 (0 * 0.8 (C - B), 0.6 * 0.8 (A - C), 0)
    r_N = r * np.array([0.6, 0.0, 0.8])
    hand = k * np.array([0.0, 0.48 * (A - C), 0.0])
    assert_allclose(gg.system_inertia_torque_B(MU_EARTH, r_N, np.eye(3), np.diag([A, B, C])), hand, rtol=1e-13,
                    atol=1e-13 * np.abs(hand).max())
    # through both BSM paths: for a bare hub at rest, omega_dot = I^-1 tau
    for sigma, sign in (((0.0, 0.0, 0.0), 1.0), ((0.0, 0.0, math.tan(math.pi / 8.0)), -1.0)):
        case = _bare_hub_case([A, B, C], r * np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), sigma)
        expect = sign * k * (B - A) / 2.0 / C  # [rad/s^2] about z
        for compiled in (False, True):
            e = BsmEngine(case)
            wdot = e.state_derivative(0.0, e.initial_state(), compiled)[9:12]
            assert_allclose(wdot, [0.0, 0.0, expect], rtol=1e-12, atol=1e-12 * abs(expect))


def test_bodies_torque_tends_to_the_point_mass_inertia_formula():
    """Point masses a few metres apart at 7000 km: sum (r_i - c) x m_i g(r_i) equals
    3 mu / r^3 (r_hat x [I_pm] r_hat) with their point-mass inertia about the CoM, up to the
    next term of the expansion, relative order d / r ~ 1e-6."""
    rng = np.random.default_rng(12)  # fixed seed
    m = np.array([600.0, 50.0, 50.0])  # [kg]
    pts = rng.normal(scale=2.0, size=(3, 3))  # [m] from B
    c = (m[:, None] * pts).sum(axis=0) / m.sum()
    I_pm = sum(mi * ((p - c) @ (p - c) * np.eye(3) - np.outer(p - c, p - c)) for mi, p in zip(m, pts))
    BN = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])  # a proper rotation
    r_C = np.array([3.1e6, -5.2e6, 3.6e6])  # [m]
    r_B = r_C - BN.T @ c
    tau = gg.bodies_torque_B(MU_EARTH, r_B, BN, m, pts, c)
    formula = gg.system_inertia_torque_B(MU_EARTH, r_C, BN, I_pm)
    assert_allclose(tau, formula, rtol=0, atol=1e-5 * np.linalg.norm(formula))


@pytest.mark.parametrize("gradient", ["bodies", "system_inertia"])
def test_bsm_gradient_torque_compiled_matches_reference(gradient):
    case = mb.cases(mb.validate_parameters(n_orbits=0.02))["extended"].replace(
        options=EngineOptions(bsm_gravity_gradient=gradient))
    e = BsmEngine(case)
    y = e.initial_state()
    y[9:12] += [0.03, -0.01, 0.02]  # [rad/s] a generic state
    y[12 + 3] += 0.1  # [rad] deflect the +x panel
    ref, fast = e.state_derivative(0.0, y, False), e.state_derivative(0.0, y, True)
    none = BsmEngine(case.replace(options=EngineOptions())).state_derivative(0.0, y, False)
    assert np.abs(ref[9:12] - none[9:12]).max() > 1e-9  # the torque is there (~1e-7 rad/s^2)
    assert_allclose(fast, ref, rtol=1e-12, atol=1e-18)
    if JIT_ENABLED:
        tr = {c: BsmEngine(case).propagate(case.grid.every_step(), compiled=c) for c in (False, True)}
        assert att(tr[False], tr[True]).max() < 1e-12


# ---------------------------------------------------------------------- MuJoCo: both paths
@pytest.mark.parametrize("gravity, frame", [("uniform", "inertial"), ("per_body", "com_relative"),
                                            ("uniform", "com_relative")])
def test_mujoco_options_compiled_matches_reference(gravity, frame):
    case = mb.cases(mb.validate_parameters(n_orbits=0.002, record_dt=0.1))["extended"].replace(
        options=EngineOptions(gravity, frame))
    e = MujocoMultibodyEngine(case)
    y = e.initial_state()
    assert y.size == e.model.nq + e.model.nv + (6 if frame == "com_relative" else 0) == len(e.state_names())
    np.testing.assert_array_equal(e.state_derivative(0.0, y, False), e.state_derivative(0.0, y, True))
    if JIT_ENABLED:
        ref, fast = e.propagate(compiled=False), e.propagate(compiled=True)
        np.testing.assert_array_equal(ref.sigma_BN, fast.sigma_BN)
        np.testing.assert_array_equal(ref.r_CN_N, fast.r_CN_N)


def test_uniform_gravity_is_per_body_gravity_when_every_mass_is_at_the_com():
    """Compact regime at t = 0: every body CoM at the hub origin, the system CoM there too,
    so the two gravity models apply the same forces (to the last bits of the CoM sum)."""
    case = mb.cases(mb.validate_parameters(n_orbits=0.02))["compact"]
    a, b = (MujocoMultibodyEngine(case.replace(options=EngineOptions(g))) for g in ("per_body", "uniform"))
    ya, yb = a.state_derivative(0.0, a.initial_state()), b.state_derivative(0.0, b.initial_state())
    nq = a.model.nq
    assert_allclose(yb[nq:nq + 3], ya[nq:nq + 3], rtol=1e-14)  # [m/s^2] hub linear acceleration
    assert np.abs(yb[nq + 3:] - ya[nq + 3:]).max() < 1e-15  # [rad/s^2] no torque from either


# ---------------------------------------------------------------------- one orbit, the experiment
@pytest.fixture(scope="module")
def orbit_runs():
    """The scenario's two regimes at the defaults on both engines, and the option runs."""
    p = mb.validate_parameters()
    cases = mb.cases(p)
    out = {r: run_case(c) for r, c in cases.items()}
    for regime, engine, o in [("compact", "mujoco", EngineOptions("uniform")),
                              ("compact", "mujoco", EngineOptions(mujoco_frame="com_relative")),
                              ("extended", "mujoco", EngineOptions("uniform")),
                              ("extended", "mujoco", EngineOptions(mujoco_frame="com_relative")),
                              ("extended", "bsm", EngineOptions(bsm_gravity_gradient="bodies")),
                              ("extended", "bsm", EngineOptions(bsm_gravity_gradient="system_inertia"))]:
        out[(regime, engine, o)] = run_case(cases[regime].replace(options=o, engines=(engine,)))[engine]
    out["params"] = p
    return out


def _floor(runs) -> float:
    return float(att(runs["compact"]["bsm"], runs["compact"]["mujoco"]).max())


def test_uniform_gravity_removes_part_b(orbit_runs):
    """Uniform MuJoCo gravity: on the compact spacecraft the same as per body to the floor;
    on the extended one the 0.79 rad falls below 100 x the compact floor (measured 5e-5 rad,
    below the compact floor itself)."""
    r = orbit_runs
    floor = _floor(r)
    assert floor < COMPACT_BOUND_RAD
    compact_uniform = r[("compact", "mujoco", EngineOptions("uniform"))]
    assert att(compact_uniform, r["compact"]["mujoco"]).max() < COMPACT_BOUND_RAD
    assert att(compact_uniform, r["compact"]["bsm"]).max() < COMPACT_BOUND_RAD
    part_b = att(r["extended"]["bsm"], r["extended"]["mujoco"]).max()
    uniform = att(r["extended"]["bsm"], r[("extended", "mujoco", EngineOptions("uniform"))]).max()
    print(f"Part B {part_b:.4g} rad; with uniform MuJoCo gravity {uniform:.3g} rad; compact floor {floor:.3g} rad")
    assert part_b > 0.5
    assert uniform < 100.0 * floor


def test_bodies_gradient_torque_brings_the_bsm_to_mujoco(orbit_runs):
    """The BSM plus the bodies' gravity-gradient torque against MuJoCo's per-body gravity
    (measured 1.6e-5 rad over the orbit); the full-inertia torque of GravityGradientEffector
    also turns each body's own inertia, which MuJoCo's per-body forces do not resolve: it
    stays far from MuJoCo (measured 0.14 rad)."""
    r = orbit_runs
    floor = _floor(r)
    mj = r["extended"]["mujoco"]
    bodies = att(r[("extended", "bsm", EngineOptions(bsm_gravity_gradient="bodies"))], mj).max()
    system = att(r[("extended", "bsm", EngineOptions(bsm_gravity_gradient="system_inertia"))], mj).max()
    print(f"BSM + bodies' torque vs MuJoCo {bodies:.3g} rad; BSM + system-inertia torque vs MuJoCo {system:.3g} rad")
    assert bodies < 100.0 * floor
    assert system > 100.0 * bodies


def test_com_relative_frame_agrees_with_the_inertial_frame_in_orbit(orbit_runs):
    """Same physics, other frame: on the extended regime the two MuJoCo frames agree within
    the inertial frame's compact floor (measured 1.4e-5 rad); on the compact one the
    com_relative MuJoCo agrees with the BSM far below it (measured 2.7e-8 rad: RK4
    truncation, MRP against quaternion), while the inertial one sits at the floor."""
    r = orbit_runs
    floor = _floor(r)
    cr = {g: r[(g, "mujoco", EngineOptions(mujoco_frame="com_relative"))] for g in ("compact", "extended")}
    assert att(cr["extended"], r["extended"]["mujoco"]).max() < floor
    assert abs(att(cr["extended"], r["extended"]["bsm"]).max() - att(r["extended"]["mujoco"], r["extended"]["bsm"]).max()) < floor
    compact = att(cr["compact"], r["compact"]["bsm"]).max()
    print(f"compact floor: inertial {floor:.3g} rad, com_relative {compact:.3g} rad")
    assert compact < 1e-3 * floor


def test_com_relative_orbit_follows_kepler(orbit_runs):
    """The frame origin is integrated by the same RK4: the system CoM follows Kepler to the
    RK4 bound of the scenario check (2e-7 m over an orbit at dt = 0.1 s)."""
    p = orbit_runs["params"]
    cr = orbit_runs[("compact", "mujoco", EngineOptions(mujoco_frame="com_relative"))]
    truth = kepler_truth(p["mu"], orbit_elements(p), cr.t_s)
    err = metrics.position_difference(cr.r_CN_N, truth.r_CN_N).max()
    bsm = metrics.position_difference(orbit_runs["compact"]["bsm"].r_CN_N, truth.r_CN_N).max()
    print(f"com_relative CoM vs Kepler {err:.3g} m (BSM {bsm:.3g} m)")
    assert err < 2e-7
    # the extras are inertial too: hub origin = CoM - [NB] c
    assert np.abs(cr.extras["r_BN_N"] - cr.r_CN_N).max() < 1e-6  # [m] compact: c is the wheels' 3e-6 kg at B


def test_com_relative_point_mass_orbit():
    """The orbit scenario's point mass in the com_relative frame: the slides stay at the
    origin, the frame carries the orbit, which matches the inertial MuJoCo run and Kepler
    (3e-2 m over two orbits at dt = 10 s, RK4 truncation)."""
    p = compare_orbit.validate_parameters()
    case = compare_orbit.cases(p)["main"]
    inertial = run_case(case, ["mujoco"])["mujoco"]
    cr = run_case(case.replace(options=EngineOptions(mujoco_frame="com_relative")), ["mujoco"])["mujoco"]
    truth = kepler_truth(p["mu"], orbit_elements(p), cr.t_s)
    assert metrics.position_difference(cr.r_CN_N, inertial.r_CN_N).max() < 1e-6
    assert metrics.position_difference(cr.r_CN_N, truth.r_CN_N).max() < 0.05


@pytest.mark.parametrize("v_N", [(0.0, 0.0, 0.0), (12.0, -5.0, 3.0)])
def test_free_floating_frames_agree_bit_for_bit_close(v_N):
    """No gravity: the translating frame only removes a constant velocity (Galilean
    invariance). At rest the two runs are the same arithmetic; drifting at 13 m/s the inertial
    bias forces see the drift, far too slowly to matter: below 1e-12 rad over the horizon.
    The diagnostics (CoM, energy, angular momentum about the CoM) are inertial in both."""
    case = rwp.cases(rwp.validate_parameters(tf=30.0))["main"]
    case = case.replace(initial=dataclasses.replace(case.initial, v_CN_N=np.array(v_N)))
    moving = case.replace(options=EngineOptions(mujoco_frame="com_relative"))
    inertial = run_case(case, ["mujoco"])["mujoco"]
    cr = run_case(moving, ["mujoco"])["mujoco"]
    assert att(inertial, cr).max() < 1e-12
    assert np.abs(inertial.panel_theta - cr.panel_theta).max() < 1e-12
    assert np.abs(inertial.omega_BN_B - cr.omega_BN_B).max() < 1e-12
    assert metrics.position_difference(inertial.r_CN_N, cr.r_CN_N).max() < 1e-9
    e_i, e_c = MujocoMultibodyEngine(case), MujocoMultibodyEngine(moving)
    (H_i, E_i, C_i), (H_c, E_c, C_c) = (e.invariants(e.initial_state()[None, :]) for e in (e_i, e_c))
    assert_allclose(C_c, C_i, rtol=0, atol=1e-12)  # [m]
    assert_allclose(E_c, E_i, rtol=1e-12)  # [J]
    assert_allclose(H_c, H_i, rtol=1e-12, atol=1e-15)  # [kg m^2/s]


def test_com_frame_carries_an_external_force_on_the_frame_origin():
    """An external force on the hub in the com_relative frame: the frame origin accelerates by
    (sum m_i g(r_i) + F) / M, which is g(r_C) + F / M to the tidal order (d / r)^2 ~ 1e-13,
    and the system CoM does not accelerate in the frame (the forces there sum to zero)."""
    import mujoco

    from dyncompare.orbits.gravity import gravity_field

    case = mb.cases(mb.validate_parameters(n_orbits=0.002, record_dt=0.1))["extended"]
    F = np.array([2.0, -1.0, 0.5])  # [N]
    case = case.replace(inputs=Inputs.build(3, 2, force=F, force_frame="N"),
                        options=EngineOptions(mujoco_frame="com_relative"))
    e = MujocoMultibodyEngine(case)
    nq, nv = e.model.nq, e.model.nv
    y = e.initial_state()
    y[nq:nq + nv] = 0.0  # at rest in the frame: the CoM acceleration is then sum m_i J_i qacc
    for compiled in (False, True):
        ydot = e.state_derivative(0.0, y, compiled)
        M = float(e.model.body_mass[1:].sum())
        assert_allclose(ydot[nq + nv + 3:], gravity_field(MU_EARTH, case.initial.r_CN_N) + F / M, rtol=1e-10)
        d = mujoco.MjData(e.model)
        d.qpos[:] = y[:nq]
        mujoco.mj_fwdPosition(e.model, d)
        jac = np.zeros((3, nv))
        a_com = np.zeros(3)
        for i in range(1, e.model.nbody):
            mujoco.mj_jacBodyCom(e.model, d, jac, None, i)
            a_com += e.model.body_mass[i] * (jac @ ydot[nq:nq + nv])
        assert np.linalg.norm(a_com) / M < 1e-12 * np.linalg.norm(F / M)


def test_bodies_torque_covers_every_massive_body_of_mujoco_with_chains():
    """A hub with two hinged chains (four segments each) in orbit: the BSM's ``bodies`` torque
    (hub and every segment CoM) equals the torque about the system CoM of MuJoCo's own
    per-body forces, ``sum (x_i - x_C) x m_i g(x_i)`` over its bodies' ``xipos``, and the
    compiled path adds the same torque as the reference path."""
    import mujoco

    from dyncompare.attitude import mrp_to_dcm
    from dyncompare.scenarios.common import initial_orbit_state
    from dyncompare.spacecraft.chain import HingedChain

    theta0 = np.array([math.radians(8.0), 0.05, -0.03, 0.02])  # [rad]
    chains = tuple(HingedChain.from_array(name, 4, 60.0, 3.0, 600.0, 5.0, (x, 0.0, 0.0), np.eye(3), theta0=theta0)
                   for name, x in (("plus", 0.8), ("minus", -0.8)))
    sc = Spacecraft(Hub(600.0, np.diag([400.0, 380.0, 360.0])), chains=chains)
    r0, v0 = initial_orbit_state()
    case = Case(sc, InitialState(r0, v0, sigma_BN=np.array([0.1, -0.2, 0.3]), omega_BN_B=np.array([0.01, -0.02, 0.015])),
                TimeGrid.from_horizon(1e-2, 0.1, 0.1), as_gravity(MU_EARTH),
                options=EngineOptions(bsm_gravity_gradient="bodies"))
    bsm = BsmEngine(case)
    y = bsm.initial_state()
    BN = mrp_to_dcm(y[6:9])
    m, c, _, inertia, _ = bsm.mass_properties(y)
    tau_B = bsm.gravity_gradient_B(y, BN, m, c, inertia)
    mj = MujocoMultibodyEngine(case.replace(options=EngineOptions()))
    d = mujoco.MjData(mj.model)
    yq = mj.initial_state()
    d.qpos[:] = yq[: mj.model.nq]
    mujoco.mj_fwdPosition(mj.model, d)
    masses = mj.model.body_mass[1:]
    x = d.xipos[1:]
    x_C = (masses[:, None] * x).sum(axis=0) / masses.sum()
    from dyncompare.orbits.gravity import gravity_field

    tau_N = sum(np.cross(xi - x_C, mi * (gravity_field(MU_EARTH, xi) - gravity_field(MU_EARTH, x_C)))
                for mi, xi in zip(masses, x))
    assert np.linalg.norm(tau_B) > 1e-4  # [N m] metres-long arrays in orbit
    assert_allclose(tau_B, BN @ tau_N, rtol=0, atol=1e-7 * np.linalg.norm(tau_B))
    ref, fast = bsm.state_derivative(0.0, y, False), bsm.state_derivative(0.0, y, True)
    none = BsmEngine(case.replace(options=EngineOptions())).state_derivative(0.0, y, True)
    assert np.abs(fast[9:12] - none[9:12]).max() > 1e-8
    assert_allclose(fast, ref, rtol=1e-11, atol=1e-17)
