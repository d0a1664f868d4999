"""The back-substitution engine: conservation laws, shadow switching, convergence, and the
compiled kernel against the numpy reference path."""

import math

import numpy as np
import pytest

from conftest import make_case, make_spacecraft
from dyncompare.attitude import mrp_to_dcm, principal_angle_between
from dyncompare.case import Case, InitialState, TimeGrid, as_gravity
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.integrator import propagate_fixed_step
from dyncompare.orbits import MU_EARTH


def free_engine(with_panels=True, damping=False, torques=False, **kw):
    return BsmEngine(make_case(with_panels, damping=damping, torques=torques, **kw))


def orbit_engine(orbit_rv):
    """The extended spacecraft (panels, damping, motor torques) on the default orbit."""
    return BsmEngine(make_case(True, mu=MU_EARTH, r_CN_N=orbit_rv[0], v_CN_N=orbit_rv[1]))


def _run(engine, h, n, every, compiled=True):
    rhs, post, args = engine.kernels(compiled)
    y0 = engine.initial_state()
    return propagate_fixed_step(rhs, post, y0, h, n, every, args, compiled=compiled)


def test_hub_inertia_folds_wheel_tensors():
    sc = make_spacecraft(False)
    np.testing.assert_allclose(sc.bsm_hub_inertia, np.diag([400.16, 380.16, 360.16]), rtol=0, atol=1e-12)


def test_initial_com_and_panel_geometry(default_params):
    engine = free_engine()
    y = engine.initial_state()
    m, c, c_prime, _, _ = engine.mass_properties(y)
    assert m == pytest.approx(700.0)
    np.testing.assert_allclose(c, [0.0, 0.0, 0.035642], atol=5e-7)  # physics.md section 4
    _, points = engine.spacecraft.body_mass_distribution(engine.case.initial.hinge_theta)
    np.testing.assert_allclose(points[1], [1.973777, 0.0, 0.249494], atol=5e-7)
    np.testing.assert_allclose(points[2], [-1.973777, 0.0, 0.249494], atol=5e-7)


@pytest.mark.parametrize("with_panels", [False, True])
def test_free_floating_conserves_momentum(with_panels):
    """No gravity, no damping, no motor torque: H about the CoM and linear momentum are
    invariants; RK4 keeps H to ~1e-11 relative over 120 s at dt = 0.02 s."""
    engine = free_engine(with_panels)
    y0 = engine.initial_state()
    H0, E0 = engine.momentum_and_energy(y0)
    _, states, final, _ = _run(engine, 0.02, 6000, 600)
    for y in states:
        H, _ = engine.momentum_and_energy(y)
        assert np.linalg.norm(H - H0) / np.linalg.norm(H0) < 1e-9
    out = engine.outputs(np.zeros(len(states)), states)
    # linear momentum: the CoM at rest stays at rest, to the RK4 truncation of the hub
    # motion that the panels induce (v_C = v_B + [NB] c_dot mixes integrated and algebraic terms)
    np.testing.assert_allclose(out.v_CN_N, 0.0, atol=1e-9)
    np.testing.assert_allclose(out.r_CN_N, 0.0, atol=1e-9)


def test_free_floating_energy_drift_is_rk4_truncation():
    """Rotational energy is conserved up to RK4's dissipation, which scales as dt^5 per
    unit time for the ~1.3 rad/s panel mode: 3e-8 relative over 120 s at dt = 0.02 s, below
    1e-9 at dt = 0.01 s. (The 1e-9 bound of the issue at dt = 0.02 s is below what RK4 can
    give for this oscillator: (omega dt)^6/144 per step x 6000 steps.)"""
    engine = free_engine(True)
    _, E0 = engine.momentum_and_energy(engine.initial_state())
    drift = {}
    for h in (0.02, 0.01):
        _, _, final, _ = _run(engine, h, int(round(120 / h)), 0)
        drift[h] = abs(engine.momentum_and_energy(final)[1] - E0) / abs(E0)
    assert drift[0.02] < 1e-7
    assert drift[0.01] < 1e-9
    assert 25 < drift[0.02] / drift[0.01] < 40  # fifth order in dt


def test_compact_energy_conserved_to_round_off():
    engine = free_engine(False)
    _, E0 = engine.momentum_and_energy(engine.initial_state())
    _, _, final, _ = _run(engine, 0.02, 6000, 0)
    assert abs(engine.momentum_and_energy(final)[1] - E0) / E0 < 1e-12


def test_compiled_kernel_matches_reference_path(orbit_rv):
    """Fast path (numba) against the numpy reference, in orbit with panels, damping and torques."""
    engine = orbit_engine(orbit_rv)
    y = engine.initial_state()
    np.testing.assert_allclose(engine.state_derivative(0.0, y, True), engine.state_derivative(0.0, y, False),
                               rtol=1e-13, atol=1e-15)
    _, _, fast, _ = _run(engine, 0.1, 1000, 0, compiled=True)
    _, _, ref, _ = _run(engine, 0.1, 1000, 0, compiled=False)
    np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-12)


def test_shadow_switch_keeps_short_set_and_attitude():
    """A fast spin crosses |sigma| = 1 many times: after every step |sigma| <= 1 and the
    attitude is continuous (same DCM as integrating without switching, to round-off)."""
    engine = free_engine(False, omega0_B=[0.3, -0.2, 0.5])
    rhs, post, args = engine.kernels(True)
    y0 = engine.initial_state()
    _, states, _, switches = propagate_fixed_step(rhs, post, y0, 0.01, 3000, 10, args, compiled=True)
    assert switches >= 2
    norms = np.linalg.norm(states[:, 6:9], axis=1)
    assert norms.max() <= 1.0 + 1e-15
    # the same propagation (reference path) with the switch as a no-op
    _, raw, _, _ = propagate_fixed_step(lambda t, y, a, yd: engine.derivative_reference(y, yd), lambda y, a: 0, y0,
                                        0.01, 600, 10, None, compiled=False)
    assert np.linalg.norm(raw[:, 6:9], axis=1).max() > 1.0  # it did leave the unit sphere
    for a, b in zip(states[:61], raw):
        assert principal_angle_between(mrp_to_dcm(a[6:9]), mrp_to_dcm(b[6:9])) < 1e-9


def test_fourth_order_convergence_against_fine_step(orbit_rv):
    """Halving dt divides the error against a fine-step solution by ~16 (attitude, hinge)."""
    engine = orbit_engine(orbit_rv)
    T = 20.0
    finals = {h: _run(engine, h, int(round(T / h)), 0)[2] for h in (0.4, 0.2, 0.1, 0.00625)}
    ref = finals[0.00625]
    err = {h: np.abs(finals[h][6:] - ref[6:]).max() for h in (0.4, 0.2, 0.1)}
    assert 12 < err[0.4] / err[0.2] < 20, err
    assert 12 < err[0.2] / err[0.1] < 20, err


def test_translational_only_refuses_effectors():
    # the case refuses it now (engines are built from validated cases only)
    with pytest.raises(ValueError, match="translational_only"):
        Case(make_spacecraft(False), InitialState(np.ones(3) * 7e6, np.zeros(3), wheel_speeds=np.zeros(3)),
             TimeGrid(10.0, 10, 1), as_gravity(MU_EARTH), translational_only=True)
