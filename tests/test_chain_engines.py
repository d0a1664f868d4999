"""Hinged chains inside both engines, built from a Case: a free-floating hub with the two
FlexPanels arrays (series.md) runs on the BSM engine (reference and compiled paths) and on
the MuJoCo engine, and they agree."""

import math

import numpy as np
import pytest

from dyncompare.attitude import mrp_to_dcm, principal_angle_between
from dyncompare.case import Case, InitialState, TimeGrid
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco.engine import MujocoMultibodyEngine
from dyncompare.runner import run_case
from dyncompare.spacecraft import Hub, Spacecraft
from dyncompare.spacecraft.chain import HingedChain

OMEGA0 = np.array([0.010, -0.020, 0.015])


def flex_case(n, tf=1.0, dt=1e-3, c=5.0, record_dt=0.1, theta_dot0=None) -> Case:
    """Hub 600 kg diag(400, 380, 360) with two 60 kg, 3 m arrays of ``n`` segments on root
    hinges at (+-0.8, 0, 0), dcm_HB = I (both toward -x), k = 600, root angle 8 deg."""
    theta0 = np.zeros(n)
    theta0[0] = math.radians(8.0)
    chains = tuple(
        HingedChain.from_array(name, n, 60.0, 3.0, 600.0, c, (x, 0.0, 0.0), np.eye(3), theta0=theta0,
                               theta_dot0=None if theta_dot0 is None else theta_dot0[i])
        for i, (name, x) in enumerate((("plus", 0.8), ("minus", -0.8)))
    )
    sc = Spacecraft(Hub(600.0, np.diag([400.0, 380.0, 360.0])), chains=chains)
    grid = TimeGrid.from_horizon(dt, tf, record_dt)
    return Case(sc, InitialState(np.zeros(3), np.zeros(3), omega_BN_B=OMEGA0), grid, name=f"flex{n}")


def max_attitude_difference(a, b) -> float:
    return max(principal_angle_between(mrp_to_dcm(s1), mrp_to_dcm(s2)) for s1, s2 in zip(a.sigma_BN, b.sigma_BN))


@pytest.mark.parametrize("n", [1, 4])
def test_hub_with_two_chains_agrees_across_engines(n):
    """1 s at dt = 1e-3, free floating, damped: the hub attitudes of BSM (compiled O(N)
    chain kernel) and MuJoCo (nested hinge bodies) differ by < 1e-12 rad at every sample,
    the joint angles by < 1e-11 rad, and the system CoM (both start it at rest at the
    origin) stays there in both to 1e-10 m."""
    traj = run_case(flex_case(n), ("bsm", "mujoco"), compiled=True)
    b, m = traj["bsm"], traj["mujoco"]
    assert b.n_samples == m.n_samples == 11
    assert max_attitude_difference(b, m) < 1e-12
    np.testing.assert_allclose(b.extras["chain_theta"], m.extras["chain_theta"], rtol=0, atol=1e-11)
    np.testing.assert_allclose(b.extras["chain_theta_dot"], m.extras["chain_theta_dot"], rtol=0, atol=1e-10)
    assert b.extras["chain_theta"].shape == (11, 2 * n)
    # the chains do move (a test that cannot fail is a defect): 8 deg initial root angle
    assert np.ptp(b.extras["chain_theta"][:, 0]) > 1e-2
    for t in (b, m):
        np.testing.assert_allclose(t.r_CN_N, 0.0, rtol=0, atol=1e-10)


def test_bsm_reference_and_compiled_paths_agree_with_chains():
    """The engine's dense reference effectors and the compiled kernel: same trajectory to
    round-off (0.2 s, N = 8 per chain, all joints excited)."""
    rng = np.random.default_rng(3)
    case = flex_case(8, tf=0.2, record_dt=0.05, theta_dot0=0.3 * rng.normal(size=(2, 8)))
    engine = BsmEngine(case)
    fast = engine.propagate(compiled=True)
    ref = engine.propagate(compiled=False)
    assert max_attitude_difference(fast, ref) < 1e-14
    np.testing.assert_allclose(fast.extras["chain_theta"], ref.extras["chain_theta"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(fast.r_CN_N, ref.r_CN_N, rtol=0, atol=1e-13)


def test_engines_conserve_momentum_with_undamped_chains():
    """c = 0: the BSM engine's own diagnostics (momentum_and_energy, chain branch) and the
    MuJoCo engine's invariants both hold H about the CoM to 1e-9 relative and agree on H."""
    rng = np.random.default_rng(4)
    case = flex_case(4, tf=0.5, c=0.0, record_dt=0.1, theta_dot0=0.3 * rng.normal(size=(2, 4)))
    bsm, mj = BsmEngine(case), MujocoMultibodyEngine(case)
    y0 = bsm.initial_state()
    H0, E0 = bsm.momentum_and_energy(y0)
    H_mj, E_mj, _ = mj.invariants(mj.initial_state())
    np.testing.assert_allclose(H_mj[0], H0, rtol=1e-12)
    assert E_mj[0] == pytest.approx(E0, rel=1e-12)
    rhs, post, args = bsm.kernels(True)
    from dyncompare.integrator import propagate_fixed_step

    _, states, _, _ = propagate_fixed_step(rhs, post, y0.copy(), case.grid.h, case.grid.n_steps, 100, args, compiled=True)
    for y in states:
        H, E = bsm.momentum_and_energy(y)
        assert np.linalg.norm(H - H0) / np.linalg.norm(H0) < 1e-9
        assert abs(E - E0) / E0 < 1e-7


def test_case_counts_chain_states_and_checks_their_stability():
    """State sizes include 2 N per chain; a step beyond RK4's limit for the stiffest chain
    mode is refused when the case is built."""
    case = flex_case(4, tf=0.01)
    assert case.state_size == {"bsm": 12 + 16, "mujoco": 13 + 16}
    assert BsmEngine(case).n_state == 28
    with pytest.raises(ValueError, match="dt"):
        flex_case(32, tf=0.1, dt=0.01, record_dt=None)


def test_chain_initial_state_from_the_case_equals_the_descriptions():
    """The chains' initial joint states given in the case's InitialState (chain_theta,
    chain_theta_dot) give the trajectories of the same states given in the description,
    bit for bit, on both engines; a wrong length is refused naming the field."""
    n = 3
    rates = [np.array([0.01, -0.02, 0.03]), np.array([0.0, 0.04, -0.01])]
    by_description = flex_case(n, tf=0.2, dt=1e-3, record_dt=0.1, theta_dot0=rates)
    plain = flex_case(n, tf=0.2, dt=1e-3, record_dt=0.1)
    theta = np.concatenate([c.theta0 for c in by_description.spacecraft.chains]) + 0.0
    theta[4] = math.radians(-3.0)  # another angle than the description's: the case's must win
    by_case = plain.replace(initial=InitialState(np.zeros(3), np.zeros(3), omega_BN_B=OMEGA0, chain_theta=theta,
                                                 chain_theta_dot=np.concatenate(rates)))
    chains = tuple(type(c).from_array(c.name, n, 60.0, 3.0, 600.0, 5.0, tuple(c.r_HB_B), np.eye(3),
                                      theta0=theta[i * n:(i + 1) * n], theta_dot0=rates[i])
                   for i, c in enumerate(plain.spacecraft.chains))
    described = plain.replace(spacecraft=type(plain.spacecraft)(plain.spacecraft.hub, chains=chains))
    a, b = run_case(by_case), run_case(described)
    for e in ("bsm", "mujoco"):
        np.testing.assert_array_equal(a[e].sigma_BN, b[e].sigma_BN)
        np.testing.assert_array_equal(a[e].extras["chain_theta"], b[e].extras["chain_theta"])
    assert np.array_equal(by_case.chain_initial(1)[0], theta[n:]) and by_case.chain_state0[1][0] == 0.01
    with pytest.raises(ValueError, match="chain_theta"):
        plain.replace(initial=InitialState(np.zeros(3), np.zeros(3), chain_theta=np.zeros(n)))


@pytest.mark.parametrize("n", [1, 8])
def test_mujoco_stages_alone_are_the_engines_derivative_on_a_case_without_loads(n):
    """The timing instrument ``mujoco_stages`` (MuJoCo's C stages without the loads the engine
    writes) propagates a free-floating chain case to the same states as the MuJoCo engine,
    bit for bit: on such a case the loads are zeros, so timing it measures MuJoCo's share of
    the engine's work at the engine's own states."""
    from dyncompare.jit import JIT_ENABLED  # noqa: PLC0415

    if not JIT_ENABLED:
        pytest.skip("NOT CHECKED: the stages-alone kernel is compiled only (numba disabled)")
    traj = run_case(flex_case(n, tf=0.5), ("mujoco", "mujoco_stages"), compiled=True)
    ours, stages = traj["mujoco"], traj["mujoco_stages"]
    assert ours.n_samples == stages.n_samples == 6
    np.testing.assert_array_equal(stages.sigma_BN, ours.sigma_BN)
    np.testing.assert_array_equal(stages.extras["chain_theta"], ours.extras["chain_theta"])
    assert np.ptp(ours.extras["chain_theta"][:, 0]) > 1e-3  # the chains move


@pytest.mark.input_validation
def test_mujoco_stages_alone_refuse_a_case_with_loads():
    """Gravity or a nonzero input would make the stages-alone derivative another dynamics:
    refused before any propagation, naming the engine and the load."""
    from dataclasses import replace  # noqa: PLC0415

    from dyncompare.case import Inputs, as_gravity  # noqa: PLC0415
    from dyncompare.runner import build_engine  # noqa: PLC0415

    case = flex_case(2)
    build_engine(case, "mujoco_stages")  # accepted without loads
    with pytest.raises(ValueError, match=r"engine = 'mujoco_stages'.*gravity"):
        build_engine(replace(case, gravity=as_gravity(3.986004418e14),
                             initial=replace(case.initial, r_CN_N=np.array([7e6, 0.0, 0.0]),
                                             v_CN_N=np.array([0.0, 7.5e3, 0.0]))), "mujoco_stages")
    torque = Inputs.build(0, 0, torque_B=(0.0, 0.0, 1e-3))
    with pytest.raises(ValueError, match=r"engine = 'mujoco_stages'.*nonzero inputs"):
        build_engine(replace(case, inputs=torque), "mujoco_stages")
