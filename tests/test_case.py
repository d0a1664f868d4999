"""The Case: what the redesign added.

* validation: a bad case is a ``ValueError`` naming the field, when it is built;
* the cost check (memory, wall time) and the RK4 stability check refuse a case before any
  propagation, with the numbers;
* inputs the engines did not have before: an initial attitude on MuJoCo, an external force
  (inertial or body axes), hinge motor torques, wheel torque limits, piecewise-constant
  schedules; and a hub inertia given as Basilisk gives it (wheel tensors folded in).

Truths used: Newton's second law for a constant force (RK4 integrates a quadratic exactly),
the rotating-force closed form for a body spinning about a principal axis, the static
balance ``k theta = u`` of a damped hinge under a constant motor torque, the wheel speed
``u / Js`` integrated piecewise for a hub too heavy to react, and the other engine.
"""

from __future__ import annotations

import inspect
import math
import re
import time

import numpy as np
import pytest

from dyncompare.case import Case, InitialState, Inputs, TimeGrid, as_gravity, modes
from dyncompare.case.cost import rk4_step_limit
from dyncompare.integrator import propagate_fixed_step
from dyncompare.metrics import attitude_difference
from dyncompare.orbits import MU_EARTH
from dyncompare.runner import build_engine, run_case
from dyncompare.scenarios import compare_orbit as orbit
from dyncompare.scenarios import compare_rw_panels as rw
from dyncompare.scenarios.spacecraft_models import build_spacecraft, initial_state, inputs
from dyncompare.spacecraft import Hub, ReactionWheel, Spacecraft

EPS = np.finfo(float).eps
OUTPUTS = ("r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta", "panel_theta_dot")

#: the integrator's pre-step hook (input latch at every step start) is what schedules need
HAS_PRE_STEP = "pre_step" in inspect.signature(propagate_fixed_step).parameters
needs_pre_step = pytest.mark.xfail(not HAS_PRE_STEP, strict=True, reason="needs the integrator pre-step hook")


def rigid_hub(r_BcB_B=(0.0, 0.0, 0.0)) -> Spacecraft:
    """scenarioCompareTorque's body: 750 kg, principal inertia 900, 800, 600 kg m^2."""
    return Spacecraft(Hub(750.0, np.diag([900.0, 800.0, 600.0]), np.asarray(r_BcB_B, float)))


def rw_spacecraft(**overrides):
    """``(params, spacecraft)`` of scenarioCompareRwPanels (hub, 3 wheels, 2 panels)."""
    p = rw.validate_parameters(**overrides)
    return p, build_spacecraft(p, True)


def identical(a, b) -> bool:
    """Every output of two trajectories bit-identical."""
    return all(np.array_equal(getattr(a, k), getattr(b, k)) for k in OUTPUTS)


# ------------------------------------------------------------------------------ validation


def test_default_inputs_are_zero_and_sized_for_the_spacecraft():
    _, sc = rw_spacecraft()
    case = Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(0.02, 10, 1))
    assert case.inputs.wheel_torque.size == 3 and case.inputs.hinge_torque.size == 2
    assert case.inputs.is_constant and case.inputs.wheel_torque.is_zero and case.inputs.force.is_zero
    assert case.initial.wheel_speeds.shape == (3,) and case.initial.hinge_theta.shape == (2,)
    assert case.mu == 0.0 and case.gravity is None


@pytest.mark.parametrize(
    "field, initial",
    [
        ("wheel_speeds", dict(wheel_speeds=[1.0, 2.0])),  # 3 wheels
        ("wheel_speeds", dict(wheel_speeds=[1.0, 2.0, 3.0, 4.0])),
        ("wheel_speeds", dict(wheel_speeds=[1.0, math.nan, 3.0])),
        ("hinge_theta", dict(hinge_theta=[0.1])),  # 2 panels
        ("hinge_theta_dot", dict(hinge_theta_dot=[0.0, 0.0, 0.0])),
        ("sigma_BN", dict(sigma_BN=[0.1, 0.2])),
        ("omega_BN_B", dict(omega_BN_B=[0.0, math.inf, 0.0])),
    ],
)
def test_bad_initial_state_is_a_value_error_naming_the_field(field, initial):
    _, sc = rw_spacecraft()
    with pytest.raises(ValueError, match=field):
        Case(sc, InitialState(np.zeros(3), np.zeros(3), **initial), TimeGrid(0.02, 10, 1))


def test_inputs_for_another_spacecraft_are_refused():
    _, sc = rw_spacecraft()
    with pytest.raises(ValueError, match="inputs"):
        Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(0.02, 10, 1), inputs=Inputs.build(2, 2))


def test_unknown_engine_name_is_refused_by_the_case_and_the_runner():
    _, sc = rw_spacecraft()
    with pytest.raises(ValueError, match="engines"):
        Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(0.02, 10, 1), engines=("bsm", "simulink"))
    with pytest.raises(ValueError, match="engines"):
        Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(0.02, 10, 1), engines=())
    case = Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(0.02, 10, 1))
    with pytest.raises(ValueError, match="engine = 'simulink'"):
        build_engine(case, "simulink")
    with pytest.raises(ValueError, match="engine = 'simulink'"):
        run_case(case, ["simulink"])


def test_translational_only_refuses_wheels_and_inputs():
    _, sc = rw_spacecraft()
    with pytest.raises(ValueError, match="translational_only"):
        Case(sc, InitialState(np.full(3, 7e6), np.zeros(3)), TimeGrid(10.0, 10, 1), as_gravity(MU_EARTH),
             translational_only=True)
    with pytest.raises(ValueError, match="translational_only"):
        Case(rigid_hub(), InitialState(np.full(3, 7e6), np.zeros(3)), TimeGrid(10.0, 10, 1), as_gravity(MU_EARTH),
             Inputs.build(0, 0, force={"t": [0.0, 5.0], "values": [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]}),
             translational_only=True)
    with pytest.raises(ValueError, match="translational_only"):  # a CoM offset is not a point mass either
        Case(rigid_hub([0.1, 0.0, 0.0]), InitialState(np.full(3, 7e6), np.zeros(3)), TimeGrid(10.0, 10, 1),
             as_gravity(MU_EARTH), translational_only=True)


@pytest.mark.parametrize(
    "schedule",
    [
        {"t": [1.0, 5.0], "values": [[0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]},  # does not start at 0
        {"t": [0.0, 5.0, 5.0], "values": [[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]},  # not increasing
        {"t": [0.0, 5.0, 3.0], "values": [[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]},  # decreasing
        {"t": [0.0, 5.0], "values": [[0.1, 0.0, 0.0]]},  # one value for two pieces
        {"t": [0.0, math.nan], "values": [[0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]},
        {"t": [0.0], "values": [[0.1, 0.0]]},  # 2 components for 3 wheels
        {"times": [0.0], "values": [[0.1, 0.0, 0.0]]},  # unknown key
    ],
)
def test_bad_schedule_is_a_value_error_naming_the_input(schedule):
    with pytest.raises(ValueError, match="wheel_torque"):
        Inputs.build(3, 2, wheel_torque=schedule)
    with pytest.raises(ValueError, match="force"):
        Inputs.build(3, 2, force=schedule)


@pytest.mark.parametrize("limit", [[-0.1, 0.1, 0.1], [0.0, 0.1, 0.1], [0.1, 0.1], [math.nan, 0.1, 0.1]])
def test_bad_wheel_torque_limit_is_a_value_error_naming_it(limit):
    with pytest.raises(ValueError, match="wheel_torque_max"):
        Inputs.build(3, 2, wheel_torque_max=limit)


def test_bad_force_frame_is_refused():
    with pytest.raises(ValueError, match="force_frame"):
        Inputs.build(0, 0, force=[1.0, 0.0, 0.0], force_frame="H")


def test_a_schedule_holds_each_value_from_its_switch_time():
    s = Inputs.build(3, 0, wheel_torque={"t": [0.0, 5.0], "values": [[0.1, -0.05, 0.02], [-0.04, 0.03, 0.0]]}).wheel_torque
    assert not s.is_constant
    np.testing.assert_array_equal(s.at(0.0), [0.1, -0.05, 0.02])
    np.testing.assert_array_equal(s.at(4.999), [0.1, -0.05, 0.02])
    np.testing.assert_array_equal(s.at(5.0), [-0.04, 0.03, 0.0])
    np.testing.assert_array_equal(s.at(1e9), [-0.04, 0.03, 0.0])


# ------------------------------------------------------------------------------ cost and stability


def _no_propagation(*args, **kwargs):
    raise AssertionError("a refused case was propagated")


@pytest.mark.parametrize(
    "overrides, named",
    [({"n_orbits": 1e9}, "n_orbits"), ({"dt": 1e-9, "record_dt": 1e-9}, "record_dt")],
    ids=["n_orbits", "record_dt"],
)
def test_cost_check_refuses_a_huge_orbit_run_before_propagating(monkeypatch, tmp_path, overrides, named):
    """scenarioCompareOrbit with a billion orbits, or sampled every nanosecond: refused when
    the case is built (no kernel runs), in well under 2 s, naming the parameter, the sample
    count and the memory limit."""
    import dyncompare.engines.base as base

    monkeypatch.setattr(base, "propagate_fixed_step", _no_propagation)
    p = orbit.validate_parameters(**overrides)
    requested, tf = orbit.horizon(p)
    n_samples = int(round(tf / p["record_dt"])) + 1  # the state at t = 0 and one per record_dt
    start = time.perf_counter()
    with pytest.raises(ValueError) as info:
        orbit.run(save_json=True, results_dir=tmp_path, **overrides)
    elapsed = time.perf_counter() - start
    message = str(info.value)
    assert elapsed < 2.0, elapsed
    assert f"'{named}'" in message, message
    assert f"{n_samples:.4g} samples" in message, message
    assert "limit is 4 GiB" in message, message
    assert list(tmp_path.iterdir()) == []


def test_cost_check_refuses_too_long_a_run():
    """Memory within budget (final state only), wall time not: the horizon is named with the
    step count."""
    case = orbit.cases(orbit.validate_parameters())["main"]
    n = 10**13
    with pytest.raises(ValueError, match=r"'n_orbits' \(or 'dt'\) gives 1e\+13 steps"):
        case.replace(grid=TimeGrid(case.grid.dt, n, 0, "n_orbits"))


def test_stability_check_refuses_a_stiff_hinge_and_passes_the_defaults():
    """panel_k = 1e12 N m/rad: the hinge mode is ~1.5e5 rad/s, far beyond RK4's reach at
    dt = 0.02 s. The refusal names dt, the hinge mode, its period and the step limit; the
    numbers are checked against the hinge physics: the frequency lies between
    sqrt(k / I_hinge) (hub held) and sqrt(k (1/I_s2 + 1/I_hub,min)), and the limit is RK4's
    imaginary-axis bound 2 sqrt(2) / omega, i.e. period * sqrt(2) / pi (damping ratio ~1e-6)."""
    p = rw.validate_parameters(panel_k=1e12)
    start = time.perf_counter()
    with pytest.raises(ValueError) as info:
        rw.cases(p)
    assert time.perf_counter() - start < 2.0
    message = str(info.value)
    assert "'dt' = 0.02" in message and "hinge mode of panel_" in message, message
    match = re.search(r"period ([0-9.e+-]+) s\): expected dt <= ([0-9.e+-]+) s", message)
    assert match, message
    period, limit = float(match.group(1)), float(match.group(2))
    k, i_s2, m, d = p["panel_k"], p["panel_inertia"][1], p["panel_mass"], p["panel_d"]
    i_hub_min = min(build_spacecraft(p, True).bsm_hub_inertia.diagonal())
    omega_low, omega_high = math.sqrt(k / (i_s2 + m * d * d)), math.sqrt(k * (1.0 / i_s2 + 1.0 / i_hub_min))
    assert 2 * math.pi / omega_high <= period <= 2 * math.pi / omega_low, period
    assert limit == pytest.approx(period * math.sqrt(2.0) / math.pi, rel=2e-3)  # 4 printed digits
    assert limit < p["dt"]
    # the defaults (k = 150 N m/rad) pass, with every mode's limit far above the step
    case = rw.cases(rw.validate_parameters())["main"]
    limits = [md.dt_limit for md in modes(case)]
    assert limits and min(limits) > 50 * case.grid.h


def test_a_new_grid_is_checked_again():
    case = rw.cases(rw.validate_parameters())["main"]
    limit = min(md.dt_limit for md in modes(case))
    with pytest.raises(ValueError, match="'dt'"):
        case.with_grid(dt=1.01 * limit, n_steps=10)
    assert case.with_grid(dt=0.99 * limit, n_steps=10).grid.n_steps == 10


def test_rk4_step_limit_on_the_axes():
    """|R(z)| = 1 of classic RK4 at z = i 2 sqrt(2) (|R(iy)|^2 = 1 - y^6/72 + y^8/576) and,
    on the negative real axis (R > 0 there), at R(z) = 1: the real root of
    1 + z/2 + z^2/6 + z^3/24 = 0 (z = -2.785...)."""
    assert rk4_step_limit(1j) == pytest.approx(2.0 * math.sqrt(2.0), abs=1e-9)
    assert rk4_step_limit(-10j) == pytest.approx(2.0 * math.sqrt(2.0) / 10.0, abs=1e-10)
    roots = np.roots([1 / 24, 1 / 6, 1 / 2, 1.0])  # (R(z) - 1) / z = 0
    real = min(-r.real for r in roots if abs(r.imag) < 1e-12)
    assert rk4_step_limit(-1.0) == pytest.approx(real, abs=1e-9)
    assert rk4_step_limit(0.0) == math.inf


# ------------------------------------------------------------------------------ initial attitude


@pytest.mark.parametrize("r_BcB_B", [(0.0, 0.0, 0.0), (0.1, -0.05, 0.2)], ids=["centred", "offset-com"])
def test_initial_attitude_on_mujoco(r_BcB_B):
    """A rigid hub at sigma_BN = (0.1, -0.2, 0.3), tumbling, torque-free, free floating: both
    engines start from the given attitude and system CoM and agree on the attitude to
    < 1e-9 rad over 60 s at dt = 0.05 s (RK4 on MRPs and on quaternions: truncation of
    order (|omega| dt)^4, far below; measured 1.3e-14 rad)."""
    sigma0, omega0 = np.array([0.1, -0.2, 0.3]), np.array([0.02, -0.01, 0.03])
    r0, v0 = np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.0, 0.0])
    case = Case(rigid_hub(r_BcB_B), InitialState(r0, v0, sigma_BN=sigma0, omega_BN_B=omega0), TimeGrid(0.05, 1200, 20))
    out = run_case(case)
    b, m = out["bsm"], out["mujoco"]
    for tr in (b, m):
        np.testing.assert_allclose(tr.sigma_BN[0], sigma0, rtol=0, atol=4 * EPS)
        np.testing.assert_allclose(tr.r_CN_N[0], r0, rtol=0, atol=16 * EPS * 3.0)
        np.testing.assert_allclose(tr.v_CN_N[0], v0, rtol=0, atol=16 * EPS)
    assert attitude_difference(b.sigma_BN, m.sigma_BN).max() < 1e-9
    assert attitude_difference(b.sigma_BN[:1], b.sigma_BN[-1:])[0] > 1.0  # it did turn (2.2 rad)


# ------------------------------------------------------------------------------ external force


def test_constant_inertial_force_accelerates_the_com_by_f_over_m():
    """F = (3, -2, 1) N in N on a free 750 kg hub, tumbling, force through the CoM:
    r_C = r0 + v0 t + F t^2 / 2m exactly (RK4 integrates a quadratic without truncation;
    the bound is round-off, n_steps eps |r|), and the attitude is that of the force-free run
    (BSM bit-identical: with c = 0 the hub blocks decouple exactly; MuJoCo to round-off)."""
    m, F = 750.0, np.array([3.0, -2.0, 1.0])
    r0, v0 = np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.0, -0.05])
    init = InitialState(r0, v0, sigma_BN=np.array([0.1, -0.2, 0.3]), omega_BN_B=np.array([0.02, -0.01, 0.03]))
    grid = TimeGrid(0.05, 1200, 20)
    free = run_case(Case(rigid_hub(), init, grid))
    forced = run_case(Case(rigid_hub(), init, grid, inputs=Inputs.build(0, 0, force=F)))
    t = forced["bsm"].t_s[:, None]
    r_exact, v_exact = r0 + v0 * t + 0.5 * F / m * t**2, v0 + F / m * t
    for e, tr in forced.items():
        assert np.abs(tr.r_CN_N - r_exact).max() <= grid.n_steps * EPS * np.abs(r_exact).max(), e
        assert np.abs(tr.v_CN_N - v_exact).max() <= grid.n_steps * EPS * np.abs(v_exact).max(), e
        assert attitude_difference(tr.sigma_BN, free[e].sigma_BN).max() < 1e-13, e
    assert np.array_equal(forced["bsm"].sigma_BN, free["bsm"].sigma_BN)
    assert np.array_equal(forced["bsm"].omega_BN_B, free["bsm"].omega_BN_B)
    assert np.abs(forced["bsm"].r_CN_N - free["bsm"].r_CN_N).max() > 1.0  # the force did act (9 m)


def test_body_frame_force_rotates_with_the_hub():
    """F = 2 N along body x on a hub spinning at 0.1 rad/s about its principal z axis: the
    force turns with the hub, v_C = F / (m w) (sin wt, 1 - cos wt, 0), r_C its integral
    (RK4 truncation ~1e-12 m here); BSM and MuJoCo agree < 1e-9, also for a tumbling hub
    with an offset CoM (the force at B then also torques the hub)."""
    m, w, F = 750.0, 0.1, 2.0
    init = InitialState(np.zeros(3), np.zeros(3), omega_BN_B=np.array([0.0, 0.0, w]))
    out = run_case(Case(rigid_hub(), init, TimeGrid(0.05, 1200, 20),
                        inputs=Inputs.build(0, 0, force=[F, 0.0, 0.0], force_frame="B")))
    t = out["bsm"].t_s
    a = F / (m * w)
    v_exact = a * np.column_stack([np.sin(w * t), 1.0 - np.cos(w * t), np.zeros_like(t)])
    r_exact = a * np.column_stack([(1.0 - np.cos(w * t)) / w, t - np.sin(w * t) / w, np.zeros_like(t)])
    for e, tr in out.items():
        assert np.abs(tr.v_CN_N - v_exact).max() < 1e-9 * np.abs(v_exact).max(), e
        assert np.abs(tr.r_CN_N - r_exact).max() < 1e-9 * np.abs(r_exact).max(), e
    assert np.abs(out["bsm"].r_CN_N - out["mujoco"].r_CN_N).max() < 1e-9
    assert np.abs(out["bsm"].v_CN_N - out["mujoco"].v_CN_N).max() < 1e-9
    # tumbling, CoM offset from B: force and torque follow the hub in both engines
    tumbling = InitialState(np.zeros(3), np.zeros(3), sigma_BN=np.array([0.1, -0.2, 0.3]),
                            omega_BN_B=np.array([0.02, -0.01, 0.03]))
    forces = Inputs.build(0, 0, force=[3.0, -2.0, 1.0], force_frame="B")
    out = run_case(Case(rigid_hub([0.1, -0.05, 0.2]), tumbling, TimeGrid(0.05, 1200, 20), inputs=forces))
    b, mj = out["bsm"], out["mujoco"]
    assert np.abs(b.r_CN_N - mj.r_CN_N).max() < 1e-9 and np.abs(b.v_CN_N - mj.v_CN_N).max() < 1e-9
    assert attitude_difference(b.sigma_BN, mj.sigma_BN).max() < 1e-9
    inertial = run_case(Case(rigid_hub([0.1, -0.05, 0.2]), tumbling, TimeGrid(0.05, 1200, 20),
                             inputs=Inputs.build(0, 0, force=[3.0, -2.0, 1.0], force_frame="N")), ["bsm"])["bsm"]
    assert np.abs(inertial.r_CN_N - b.r_CN_N).max() > 0.1  # the frame matters


# ------------------------------------------------------------------------------ hinge motor torque


def test_hinge_motor_torque_engines_agree():
    """Hinge torques (2, -1.5) N m on the RwPanels spacecraft (wheels driven too, near-massless
    MuJoCo wheel bodies), free floating, 10 s at dt = 0.01 s: the hinge angles agree to
    < 1e-9 rad (measured 7e-16) and the torque moved them (2.4e-2 rad from the unforced run)."""
    p, sc = rw_spacecraft(rw_mass=1e-12)
    base = Case(sc, initial_state(p, sc, np.zeros(3), np.zeros(3)), TimeGrid(0.01, 1000, 10), None, inputs(p, sc))
    driven = base.replace(inputs=Inputs.build(3, 2, wheel_torque=p["rw_torque"], hinge_torque=[2.0, -1.5]))
    out = run_case(driven)
    b, m = out["bsm"], out["mujoco"]
    assert np.abs(b.panel_theta - m.panel_theta).max() < 1e-9
    assert np.abs(b.panel_theta_dot - m.panel_theta_dot).max() < 1e-9
    assert attitude_difference(b.sigma_BN, m.sigma_BN).max() < 1e-9
    assert np.abs(b.omega_BN_B - m.omega_BN_B).max() < 1e-9
    assert np.abs(b.wheel_speeds - m.wheel_speeds).max() < 1e-9
    unforced = run_case(base, ["bsm"])["bsm"]
    assert np.abs(b.panel_theta - unforced.panel_theta).max() > 1e-2


def test_hinge_motor_torque_static_deflection_is_u_over_k():
    """From rest, undeflected, a constant hinge torque u on each damped hinge (c = 100 N m s/rad):
    the hinge torque is internal, the system comes to rest, and k theta = u. The residual
    after T = 40 s is bounded by the slowest damped mode, 10 |u/k| exp(Re(lambda) T)
    (Re(lambda) from the case's own modes), plus round-off."""
    p, sc = rw_spacecraft(panel_c=100.0, omega0_B=[0.0, 0.0, 0.0], panel_theta0_deg=0.0)
    u = np.array([2.0, -1.5])
    case = Case(sc, initial_state(p, sc, np.zeros(3), np.zeros(3)), TimeGrid(0.01, 4000, 100),
                inputs=Inputs.build(3, 2, hinge_torque=u))
    hinge_modes = [md for md in modes(case) if md.name.startswith("hinge")]
    decay = min(-md.eigenvalue.real for md in hinge_modes)  # [1/s] slowest
    fastest = max(abs(md.eigenvalue) for md in hinge_modes)  # [1/s]
    static = u / p["panel_k"]
    bound = 10.0 * np.abs(static).max() * math.exp(-decay * case.grid.tf) + 64 * EPS * np.abs(static).max()
    for e, tr in run_case(case).items():
        assert np.abs(tr.panel_theta[-1] - static).max() <= bound, (e, tr.panel_theta[-1], static, bound)
        assert np.abs(tr.panel_theta_dot[-1]).max() <= bound * fastest, e  # rate ~ |lambda| x amplitude
        assert np.abs(tr.panel_theta).max() > 0.9 * np.abs(static).max(), e  # it did deflect


# ------------------------------------------------------------------------------ wheel torque limit


def test_wheel_command_above_the_limit_equals_the_limit():
    """Commands (0.5, -0.5, 0.008) N m with a 0.01 N m limit: bit-identical to commanding
    (0.01, -0.01, 0.008) on both engines (the clamp is the only difference), and not the
    unclamped run."""
    case = rw.cases(rw.validate_parameters(tf=10.0))["main"]
    limit = np.full(3, 0.01)
    clamped = run_case(case.replace(inputs=Inputs.build(3, 2, wheel_torque=[0.5, -0.5, 0.008], wheel_torque_max=limit)))
    at_limit = run_case(case.replace(inputs=Inputs.build(3, 2, wheel_torque=[0.01, -0.01, 0.008])))
    unclamped = run_case(case.replace(inputs=Inputs.build(3, 2, wheel_torque=[0.5, -0.5, 0.008])), ["bsm"])
    for e in ("bsm", "mujoco"):
        assert identical(clamped[e], at_limit[e]), e
    assert np.abs(clamped["bsm"].wheel_speeds - unclamped["bsm"].wheel_speeds).max() > 1.0
    # commands within their limits are untouched: the scenario's (0.010, -0.015, 0.008) N m
    within = Inputs.build(3, 2, wheel_torque=[0.010, -0.015, 0.008], wheel_torque_max=[0.010, 0.02, 0.02])
    assert identical(run_case(case.replace(inputs=within), ["bsm"])["bsm"], run_case(case, ["bsm"])["bsm"])


# ------------------------------------------------------------------------------ hub inertia as Basilisk


def test_hub_inertia_including_the_wheels_is_bit_identical_on_the_bsm():
    """Basilisk's IHubPntBc_B for balanced wheels is the core plus every wheel tensor. Given so
    (``hub_inertia_includes_wheels=True``), the BSM run is bit-identical to the default
    description with the bare core (the sum formed in the same order, wheel by wheel)."""
    case = rw.cases(rw.validate_parameters(tf=10.0))["main"]
    sc = case.spacecraft
    folded = sc.hub.inertia_Bc_B.copy()
    for w in sc.wheels:
        folded = folded + w.inertia_B
    basilisk = Spacecraft(Hub(sc.hub.mass, folded, sc.hub.r_BcB_B), sc.wheels, sc.panels, hub_inertia_includes_wheels=True)
    assert np.array_equal(basilisk.bsm_hub_inertia, sc.bsm_hub_inertia)
    np.testing.assert_allclose(basilisk.core_inertia, sc.core_inertia, rtol=0, atol=1e-12 * np.abs(folded).max())
    given = run_case(case.replace(spacecraft=basilisk), ["bsm"])["bsm"]
    default = run_case(case, ["bsm"])["bsm"]
    assert identical(given, default)


def test_hub_inertia_including_the_wheels_must_leave_a_physical_core():
    wheels = [ReactionWheel(f"rw{i}", axis, js=0.08, jt=0.04) for i, axis in enumerate(np.eye(3))]
    with pytest.raises(ValueError, match="without the wheel tensors"):
        Spacecraft(Hub(600.0, np.diag([0.1, 0.1, 0.1])), wheels, hub_inertia_includes_wheels=True)


# ------------------------------------------------------------------------------ schedules


JS = 0.08  # [kg m^2] wheel axial inertia
U1 = np.array([0.1, -0.05, 0.02])  # [N m] before the switch
U2 = np.array([-0.04, 0.03, 0.0])  # [N m] after


def heavy_hub_case(switch_s: float, dt: float = 0.1, tf: float = 10.0) -> Case:
    """Three wheels on a hub of 1e12 kg m^2, all at rest; wheel torques U1 then U2 from
    ``switch_s``; every step recorded."""
    wheels = [ReactionWheel(f"rw{i}", axis, js=JS, jt=0.04) for i, axis in enumerate(np.eye(3))]
    sc = Spacecraft(Hub(600.0, np.diag([1e12, 1e12, 1e12])), wheels)
    schedule = {"t": [0.0, switch_s], "values": [U1, U2]}
    return Case(sc, InitialState(np.zeros(3), np.zeros(3)), TimeGrid(dt, int(round(tf / dt)), 1),
                inputs=Inputs.build(3, 0, wheel_torque=schedule))


@needs_pre_step
@pytest.mark.parametrize("switch_s", [5.0, 0.3], ids=["t5", "t0.3-float-grid"])
def test_wheel_torque_schedule_gives_the_piecewise_linear_wheel_speed(switch_s):
    """Omega(t) = U1 / Js t until the switch, then + U2 / Js (t - switch): RK4 integrates a
    piecewise-constant rate exactly when the switch is a step start (0.3 s is 3 x 0.1 =
    0.30000000000000004 in floating point: still the third step start). The hub's reaction
    enters as g . omega_dot <= |u| / I_hub over the horizon; round-off as eps |Omega| per step."""
    case = heavy_hub_case(switch_s)
    t = case.grid.h * np.arange(case.grid.n_steps + 1)[:, None]
    exact = U1 / JS * np.minimum(t, switch_s) + U2 / JS * np.maximum(t - switch_s, 0.0)
    bound = 10 * np.abs(U1).max() / 1e12 * case.grid.tf + case.grid.n_steps * EPS * np.abs(exact).max()
    for e, tr in run_case(case).items():
        assert np.abs(tr.wheel_speeds - exact).max() <= bound, (e, np.abs(tr.wheel_speeds - exact).max(), bound)


@needs_pre_step
def test_schedules_engines_agree():
    """Every input on a schedule (wheel torques, hinge torques, a body-frame force and a body
    torque, switching at different times) on the RwPanels spacecraft with near-massless
    MuJoCo wheel bodies, 10 s at dt = 0.02 s: the engines agree < 1e-9; the BSM's fast and
    reference paths agree to round-off; the run differs from the constant first values."""
    p, sc = rw_spacecraft(rw_mass=1e-12)
    schedules = Inputs.build(
        3, 2,
        wheel_torque={"t": [0.0, 2.0, 6.0], "values": [[0.01, -0.015, 0.008], [-0.02, 0.01, 0.0], [0.0, 0.0, 0.03]]},
        hinge_torque={"t": [0.0, 4.0], "values": [[0.5, 0.0], [-1.0, 0.8]]},
        force={"t": [0.0, 3.0], "values": [[1.0, 0.0, 0.0], [0.0, -2.0, 0.5]]},
        force_frame="B",
        torque_B={"t": [0.0, 7.0], "values": [[0.0, 0.0, 0.0], [0.2, -0.1, 0.05]]},
    )
    case = Case(sc, initial_state(p, sc, np.zeros(3), np.zeros(3)), TimeGrid(0.02, 500, 5), inputs=schedules)
    out = run_case(case)
    b, m = out["bsm"], out["mujoco"]
    assert attitude_difference(b.sigma_BN, m.sigma_BN).max() < 1e-9
    for k in ("r_CN_N", "v_CN_N", "omega_BN_B", "wheel_speeds", "panel_theta", "panel_theta_dot"):
        assert np.abs(getattr(b, k) - getattr(m, k)).max() < 1e-9, k
    reference = build_engine(case, "bsm").propagate(compiled=False)
    for k in ("sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta"):
        np.testing.assert_allclose(getattr(b, k), getattr(reference, k), rtol=1e-12, atol=1e-14)
    first = Inputs.build(3, 2, wheel_torque=[0.01, -0.015, 0.008], hinge_torque=[0.5, 0.0], force=[1.0, 0.0, 0.0],
                         force_frame="B")
    constant = run_case(case.replace(inputs=first), ["bsm"])["bsm"]
    assert np.abs(constant.wheel_speeds - b.wheel_speeds).max() > 0.1


@needs_pre_step
def test_a_switch_off_the_step_grid_takes_effect_at_the_next_step_start():
    """dt = 0.1 s, a switch at 5.03 s: the inputs are latched at step starts, so the run is
    bit-identical to a switch at 5.1 s and differs from a switch at 5.0 s, on both engines."""
    off, next_start, before = (run_case(heavy_hub_case(s)) for s in (5.03, 5.1, 5.0))
    for e in ("bsm", "mujoco"):
        assert identical(off[e], next_start[e]), e
        assert not np.array_equal(off[e].wheel_speeds, before[e].wheel_speeds), e
        # at 5.1 s the wheels have had U1 for 51 steps
        np.testing.assert_allclose(off[e].wheel_speeds[51], U1 / JS * 5.1, rtol=1e-12)


@pytest.mark.parametrize("frame", ["inertial", "com_relative"])
def test_state_size_is_the_engines_state_length(frame):
    """The cost estimate's state size is what the engines integrate (wheels, panels, the
    ``com_relative`` frame's six extra states)."""
    from dyncompare.runner import build_engine  # noqa: PLC0415
    from dyncompare.scenarios import compare_orbit_multibody as mb  # noqa: PLC0415

    for case in mb.cases(mb.validate_parameters()).values():
        case = case.replace(options=case.options.replace(mujoco_frame=frame))
        for engine in ("bsm", "mujoco"):
            assert case.state_size[engine] == build_engine(case, engine).initial_state().size, (case.name, engine)
