"""scenarioCompareVariableMass: the case type and its engines through the runner, the
parameters, the summary and every physics check of ``check`` (each one made to fail)."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from dyncompare.case import InitialState, TimeGrid, as_gravity
from dyncompare.case.varmass import VarMassCase
from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.engines.mujoco.varmass import VarMassMujoco
from dyncompare.runner import run_case
from dyncompare.scenarios import compare_variable_mass as vm
from dyncompare.scenarios.common import CheckFailed
from dyncompare.spacecraft import Hub, Spacecraft
from dyncompare.spacecraft.propulsion import series_spacecraft

from varmass_helpers import series_initial_state

#: a short burn: 400 steps, every one recorded (the checks that need no 900 s run)
SHORT = {"duration_s": 20.0}


@pytest.fixture(scope="module")
def short_run():
    result = vm.run(**SHORT)
    return result.summary, result.params


def test_initial_state_is_the_series_one():
    """The scenario's orbit and velocity-aligned attitude are series.md's (the test helper's
    independent construction): same CoM state to the ulp, same attitude, omega = (0, n, 0)."""
    p = vm.validate_parameters()
    s = vm.initial_state(p)
    r, v, sigma, omega = series_initial_state(p["mu"])
    np.testing.assert_allclose(s.r_CN_N, r, rtol=0, atol=1e-8)
    np.testing.assert_allclose(s.v_CN_N, v, rtol=0, atol=1e-11)
    np.testing.assert_allclose(s.sigma_BN, sigma, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.omega_BN_B, omega, rtol=1e-15)
    assert s.omega_BN_B[1] == pytest.approx(1.0780076e-3, rel=1e-7)  # series.md's n


def test_runner_engines_are_the_models():
    """run_case on a VarMassCase gives exactly the states of the two models propagated
    directly (compiled paths, 200 steps, every 20th recorded): the adapters add nothing."""
    p = vm.validate_parameters(duration_s=10.0, record_dt=1.0)
    case = vm.cases(p)["main"]
    traj = run_case(case)
    r, v, sigma, omega = (case.initial.r_CN_N, case.initial.v_CN_N, case.initial.sigma_BN, case.initial.omega_BN_B)
    bsm = VarMassBsm(case.spacecraft, case.mu, first_stage_zero_flow=True)
    _, s_b = bsm.propagate(bsm.initial_state(r, v, sigma, omega), case.grid.h, 200, 20, compiled=True)
    mj = VarMassMujoco(case.spacecraft, case.mu, gravity="per_body", frame="com_relative", first_stage_zero_flow=True)
    _, s_m = mj.propagate(mj.initial_state(r, v, sigma, omega), case.grid.h, 200, 20, compiled=True)
    h_b, h_m = traj["bsm"].extras["history"], traj["mujoco"].extras["history"]
    np.testing.assert_array_equal(h_b.sigma_BN, s_b[:, 6:9])
    np.testing.assert_array_equal(h_b.m_tank, s_b[:, 12])
    np.testing.assert_array_equal(h_m.sigma_BN, mj.to_bsm_layout(s_m)[:, 6:9])
    np.testing.assert_array_equal(h_m.m_total, h_b.m_total)  # the same depletion arithmetic


@pytest.mark.parametrize("change, word", [
    ({"spacecraft": Spacecraft(Hub(100.0, np.eye(3)))}, "VarMassSpacecraft"),
    ({"engines": ("bsm", "basilisk_mjscene")}, "engines"),
    ({"integrator": "rk2"}, "integrator"),
])
def test_varmass_case_refuses(change, word):
    base = dict(spacecraft=series_spacecraft(), initial=InitialState(np.array([7e6, 0, 0]), np.array([0, 7.5e3, 0])),
                grid=TimeGrid.from_horizon(0.05, 1.0, 0.05), gravity=as_gravity(3.986e14))
    with pytest.raises(ValueError, match=word):
        VarMassCase(**{**base, **change})


@pytest.mark.parametrize("params, word", [
    ({"duration_s": 900.5, "record_dt": 1.0}, "duration_s"),
    ({"duration_s": -1.0}, "duration_s"),
    ({"dt": -0.05}, "dt"),
    ({"record_dt": 0.07}, "record_dt"),
    ({"mujoco_gravity": "tidal"}, "mujoco_gravity"),
    ({"use_thruster": "yes"}, "use_thruster"),
    ({"first_stage_zero_flow": 1}, "first_stage_zero_flow"),
    ({"eccentricity": 1.0}, "eccentricity"),
])
def test_bad_parameters_write_nothing(tmp_path, params, word):
    """Refused before any work (the series.md bad inputs of the description, negative flow,
    a tank smaller than its load, slosh beyond the propellant, an engine without a tank, are
    refused by the description itself: tests/test_varmass_bsm.py::test_bad_input)."""
    with pytest.raises(ValueError, match=word):
        vm.run(save_json=True, results_dir=tmp_path / "out", **params)
    assert not (tmp_path / "out").exists()


def test_short_run_summary_and_checks(short_run):
    """A 20 s burn: the mass budget to round-off, identical masses, the per-body attitude
    difference far above the uniform-gravity floor (the cause), the lag's missing propellant
    exactly one RK4 first stage of flow, mdot dt / 6 (to the round-off of the budget)."""
    summary, p = short_run
    vm.check(summary, p)
    assert summary["n_samples"] == 401
    cross, exp = summary["cross_engine"], summary["experiments"]
    assert exp["other_gravity"]["attitude_max_rad"] < vm.SAME_MODEL_ATTITUDE_RAD < cross["attitude_max_rad"]
    flow = summary["mass_flow_kg_s"]
    assert exp["other_lag"]["propellant_used_kg_change"] == pytest.approx(flow * 0.05 / 6.0, abs=1e-10)


@pytest.mark.parametrize("path, value, name", [
    (("mass_budget", "bsm_residual_kg"), 2e-8, "bsm mass budget"),
    (("mass_budget", "mujoco_residual_kg"), -2e-8, "mujoco mass budget"),
    (("cross_engine", "mass_max_abs_kg"), 1e-15, "mass identical"),
    (("experiments", "other_gravity", "attitude_max_rad"), 1e-6, "uniform gravity"),
    (("n_samples",), 7, "sample count"),
])
def test_each_check_can_fail(short_run, path, value, name):
    summary, p = short_run
    bad = copy.deepcopy(summary)
    node = bad
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(CheckFailed, match=name):
        vm.check(bad, p)


def test_basilisk_figures_apply_at_the_defaults_only(short_run):
    """The comparison with series.md's Basilisk figures is made at the defaults (any physics
    parameter changed: skipped); a summary off by more than a figure's rounding fails it."""
    summary, p = short_run
    assert not vm.at_defaults(p) and vm.at_defaults(vm.validate_parameters(mujoco_gravity="uniform"))
    defaults = vm.validate_parameters()
    fake = copy.deepcopy(summary)
    fake["tf_s"] = 900.0
    fake["n_samples"] = 18001
    fake["bsm"].update({k: v for k, (v, _) in vm.BASILISK_FIGURES.items()})
    fake["bsm"]["com_shift_B_m"] = [0.0, 0.0, 0.02856]
    vm.check(fake, defaults)
    fake["bsm"]["angle_to_velocity_frame_rad"] += 1e-4
    with pytest.raises(CheckFailed, match="angle_to_velocity_frame_rad"):
        vm.check(fake, defaults)


def test_defaults_reproduce_basilisk_figures():
    """The default 900 s burn (18000 steps each engine, compiled): ``check`` passes, i.e. our
    BSM gives series.md's Basilisk figures to their quoted digits, and MuJoCo's per-body
    gravity moves the final angle to the velocity frame by the tidal-field effect (0.7455 rad
    against 0.7268, docs/design/variable_mass.md; here to 1e-3 rad)."""
    result = vm.run()
    vm.check(result.summary, result.params)
    assert result.summary["mujoco"]["angle_to_velocity_frame_rad"] == pytest.approx(0.7455, abs=1e-3)
    assert dataclasses.is_dataclass(result.trajectories["main"]["bsm"].extras["history"])


def test_documented_figures_are_the_scenarios():
    """The book's findings table reads Basilisk's documented figures
    (dyncompare.reference.documented, plain data); they are the scenario's."""
    from dyncompare.reference.documented import BASILISK_REFERENCE_FIGURES as figures  # noqa: PLC0415

    for key, value in figures["scenarioCompareVariableMass"].items():
        assert value == vm.BASILISK_FIGURES[key][0], key
