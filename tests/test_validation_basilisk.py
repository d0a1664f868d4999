"""Our BSM and MuJoCo engines against Basilisk's, sample by sample (the validation issue).

Each case builds our engines through the scenario module and Basilisk's engines from the
same ``PlannedRun.engine`` data (:mod:`dyncompare.reference.validation`), at the defaults
and at randomized parameter sets (fixed seed), on horizons short enough for CI; one
case runs the full default orbit. Tolerances: our BSM vs Basilisk's BSM -- hub attitude,
wheel speeds, hinge angles <= 1e-9, CoM <= 1e-6 m; our MuJoCo vs MJScene -- CoM <= 1e-6 m,
wheel speeds <= 1e-6 rad/s, hub attitude within MuJoCo's round-off floor in orbit (named
constants of the module, with their measurements) and <= 1e-12 rad free floating.

Needs PyPI ``bsk==2.12.1`` (``pip install -e .[basilisk]``); skipped otherwise.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk validation tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare import metrics  # noqa: E402
from dyncompare.engines.mujoco import capi  # noqa: E402,F401  (our libmujoco loaded first, RTLD_LOCAL)
from dyncompare.reference import basilisk as B  # noqa: E402
from dyncompare.reference import validation as V  # noqa: E402
from dyncompare.runner import run_case  # noqa: E402
from dyncompare.scenarios import compare_orbit, compare_orbit_multibody, compare_torque  # noqa: E402

pytestmark = pytest.mark.basilisk

SEED = 2026
N_RANDOM = 3
#: short horizons [s] per scenario (None: the scenario's own, 2 orbits at dt >= 5 s)
HORIZON = {
    "scenarioCompareOrbit": None,
    "scenarioCompareOrbitMultibody": 600.0,
    "scenarioCompareTorque": 600.0,
    "scenarioCompareRwPanels": 60.0,
    "scenarioCompareFlexPanels": 60.0,  # chain cases take their sample-by-sample window (V.CHAIN_WINDOW_CAP_S)
}
#: ours vs Basilisk's distance to the truth, BSM: both carry the same truncation error
BSM_TRUTH_SLACK_M = 1e-8
CASE_IDS = [V.case_label(s, r).replace(" / ", "-") for s, r in V.CASES]


def _run(scenario, regime, **overrides):
    return V.run_case(scenario, regime, horizon_s=HORIZON[scenario], **overrides)


def _default_case(scenario, regime):
    """The scenario's default case of ``regime`` (the case our engines and Basilisk's run)."""
    module = V._module(scenario)
    return module.cases(module.validate_parameters())[regime]


def _assert_passes(res):
    failures = V.check_tolerances(res)
    assert not failures, "\n".join(failures)


# ------------------------------------------------------------------------------------
# one process, two libmujoco
# ------------------------------------------------------------------------------------


def test_mjscene_runs_in_process_after_our_engines():
    """Our MuJoCo C-API bridge loads libmujoco RTLD_LOCAL (imported above, before the
    adapter), so Basilisk's own libmujoco imports in the same process: MJScene runs here,
    interleaved with our MuJoCo engine, bit-identical to a fresh worker process."""
    if os.environ.get("DYNCOMPARE_BASILISK_ISOLATE", "0") == "1":
        pytest.skip("DYNCOMPARE_BASILISK_ISOLATE=1 forces the worker subprocess")
    assert not B._libmujoco_in_global_scope()
    assert B.mjscene_in_process(), B._MJ_UNAVAILABLE
    case = V.with_horizon(_default_case("scenarioCompareOrbitMultibody", "extended"), 200.0)
    before = run_case(case, ["mujoco"])["mujoco"]
    here = B.run_mjscene(case)
    after = run_case(case, ["mujoco"])["mujoco"]
    there = B._run_in_worker("build_mjscene", (case, None), {})
    for name in ("t_s", "r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta"):
        np.testing.assert_array_equal(getattr(here, name), getattr(there, name))
        np.testing.assert_array_equal(getattr(before, name), getattr(after, name))
    assert metrics.attitude_difference(here.sigma_BN, before.sigma_BN).max() < 1e-5


# ------------------------------------------------------------------------------------
# defaults
# ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def default_results():
    return {case: _run(*case) for case in V.CASES}


@pytest.mark.parametrize("case", V.CASES, ids=CASE_IDS)
def test_defaults_sample_by_sample(default_results, case):
    res = default_results[case]
    _assert_passes(res)
    assert res.mjscene_in_process == (os.environ.get("DYNCOMPARE_BASILISK_ISOLATE", "0") != "1")
    m = res.metrics()
    b = m["bsm_vs_basilisk"]
    # the same formulation and the same RK4: far inside the tolerances
    assert b["com_position_m"] < 1e-8
    if "attitude_rad" in b:
        assert b["attitude_rad"] < 1e-12
    if not res.orbiting:
        # free floating / at rest, the MuJoCo implementations agree to round-off too
        mj = m["mujoco_vs_mjscene"]
        assert mj["attitude_rad"] < 1e-13 and mj["com_position_m"] < 1e-12
        assert mj.get("wheel_speed_radps", 0.0) < 1e-12 and mj.get("hinge_theta_rad", 0.0) < 1e-13
    # each engine and its Basilisk counterpart are the same distance from the truth
    t = m["vs_truth"]
    assert abs(t["bsm"] - t["basilisk_bsm"]) <= BSM_TRUTH_SLACK_M + 1e-12 * t["basilisk_bsm"]
    assert abs(t["mujoco"] - t["basilisk_mjscene"]) <= 1e-6


def test_default_orbit_bit_identical(default_results):
    """scenarioCompareOrbit at the defaults (two orbits, dt = 10 s): our engines are
    bit-identical to Basilisk's, so the cross-engine figure is Basilisk's to the digit."""
    res = default_results[("scenarioCompareOrbit", None)]
    assert res.n_grid == 195 and res.tf_s == 11640.0
    d = res.differences(include_final=True)
    assert d["bsm_vs_basilisk"]["com_position_m"].max() == 0.0
    assert d["mujoco_vs_mjscene"]["com_position_m"].max() == 0.0
    m = res.metrics()
    assert m["cross_engine_ours"]["com_position_m"] == m["cross_engine_basilisk"]["com_position_m"]
    assert abs(m["cross_engine_basilisk"]["com_position_m"] / 5.2e-8 - 1) < 0.02  # scenarios.md
    assert abs(m["vs_truth"]["bsm"] / 3.0468e-2 - 1) < 2e-4


def test_measured_floor_is_basilisks_own(default_results):
    """The in-orbit MuJoCo attitude floor measured on our engine (1-ulp changes of
    omega0) is the floor of MJScene against itself: same order, and ours vs MJScene is
    inside it (compact, 600 s)."""
    res = default_results[("scenarioCompareOrbitMultibody", "compact")]
    ours_floor = res.mujoco_floor[: res.n_grid]
    case = V.with_horizon(compare_orbit_multibody.cases(res.params)["compact"], 600.0)
    assert case.grid.n_steps == res.n_steps and case.grid.record_every == res.record_every
    w = np.array(case.initial.omega_BN_B)
    w[0] = np.nextafter(w[0], np.inf)
    mjs = res.trajectories["basilisk_mjscene"]
    mjs2 = B.run_mjscene(case.replace(initial=dataclasses.replace(case.initial, omega_BN_B=w)))
    spread = metrics.attitude_difference(mjs.sigma_BN[: res.n_grid], mjs2.sigma_BN).max()
    ours = res.metrics()["mujoco_vs_mjscene"]["attitude_rad"]
    assert 1e-7 < spread < 1e-4 and 1e-7 < ours_floor.max() < 1e-4
    assert 0.1 < spread / ours_floor.max() < 10
    assert ours < V.MUJOCO_FLOOR_FACTOR * ours_floor.max()
    # and the default-orbit constant bounds all of them at 600 s
    assert max(spread, ours, ours_floor.max()) < V.MUJOCO_ORBIT_ATTITUDE_FLOOR_K * 600.0**1.5


# ------------------------------------------------------------------------------------
# randomized parameter sets (fixed seed)
# ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def random_sets():
    rng = np.random.default_rng(SEED)
    return [V.random_parameter_set(rng) for _ in range(N_RANDOM)]


@pytest.mark.parametrize("index", range(N_RANDOM))
@pytest.mark.parametrize("case", V.CASES, ids=CASE_IDS)
def test_randomized_sample_by_sample(random_sets, case, index):
    scenario, regime = case
    res = _run(scenario, regime, **random_sets[index][scenario])
    _assert_passes(res)
    if "dt" in random_sets[index][scenario]:  # (FlexPanels: the step follows its step rule)
        assert res.dt == random_sets[index][scenario]["dt"]
    if res.orbiting and res.mujoco_floor is not None:
        # MuJoCo differs from MJScene by no more than it differs from itself under 1 ulp
        mj = res.metrics()["mujoco_vs_mjscene"]["attitude_rad"]
        assert mj < V.MUJOCO_FLOOR_FACTOR * res.metrics()["mujoco_roundoff_floor_rad"]


def test_random_parameter_sets_are_valid_and_reproducible():
    a = [V.random_parameter_set(np.random.default_rng(SEED)) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(SEED)
    sets = [V.random_parameter_set(rng) for _ in range(N_RANDOM)]
    assert sets[0] != sets[1]
    for ps in sets:
        for scenario, overrides in ps.items():
            V._module(scenario).validate_parameters(**overrides)  # triangle inequality etc.
        mb = ps["scenarioCompareOrbitMultibody"]
        for key in ("hub_core_inertia", "panel_inertia"):
            v = sorted(mb[key])
            assert v[2] < v[0] + v[1]


# ------------------------------------------------------------------------------------
# the full default orbit, extended regime: the model difference, side by side
# ------------------------------------------------------------------------------------


def test_extended_full_orbit_side_by_side():
    """One orbit of the default extended spacecraft (58285 steps): ours and Basilisk's
    cross-engine attitude difference are both the 0.7944 rad of scenarios.md; our BSM
    matches Basilisk's to 1.4e-12 rad; our MuJoCo sits inside MJScene's round-off floor
    (the CoM needs the t**2.5 orbit growth term beyond 1e-6 m: 1.77e-6 m measured)."""
    res = V.run_case("scenarioCompareOrbitMultibody", "extended")
    _assert_passes(res)
    m = res.metrics()
    ours, bsk = m["cross_engine_ours"], m["cross_engine_basilisk"]
    assert abs(ours["attitude_rad"] - 0.7944) < 1e-3 and abs(bsk["attitude_rad"] - 0.7944) < 1e-3
    assert abs(ours["attitude_rad"] - bsk["attitude_rad"]) < 1e-4
    assert abs(ours["wheel_speed_radps"] / bsk["wheel_speed_radps"] - 1) < 1e-3
    assert m["bsm_vs_basilisk"]["attitude_rad"] < 1e-11
    assert m["bsm_vs_basilisk"]["hinge_theta_rad"] < 1e-13
    rows = dict(((r[0], r[2]), r) for r in V.cross_engine_rows([res])[1])
    row = rows[("scenarioCompareOrbitMultibody / extended", "hub attitude [rad]")]
    assert row[6] == 0.7944  # the [Basilisk] figure, shown because the case is the default


# ------------------------------------------------------------------------------------
# conventions and API
# ------------------------------------------------------------------------------------


def test_step_convention_explains_the_30s_residual():
    """Basilisk steps with h = dt_ns * 1e-9: for dt = 30 s that is 30.000000000000004, one
    ulp off 30. Our runs use the same convention (the case's TimeGrid.h, applied by the
    runner), and with it our BSM is bit-identical to Basilisk's; stepping with h = 30
    exactly leaves ~1e-7 m."""
    from dyncompare.case import tick_step
    from dyncompare.integrator import propagate_fixed_step
    from dyncompare.runner import build_engine, plan

    assert tick_step(30.0) == 30.000000000000004 and tick_step(10.0) == 10.0
    case = compare_orbit.cases(compare_orbit.validate_parameters(dt=30.0, n_orbits=0.5))["main"]
    assert case.grid.h == 30.000000000000004
    bsk = plan(case, "basilisk_bsm").execute()
    ours = plan(case, "bsm").execute()
    engine = build_engine(case, "bsm")
    rhs, post, args = engine.kernels(True)
    g = case.grid
    _, states, _, _ = propagate_fixed_step(rhs, post, engine.initial_state(), 30.0, g.n_steps, g.record_every, args,
                                           compiled=True)
    np.testing.assert_array_equal(ours.r_CN_N, bsk.r_CN_N)
    assert 0 < np.abs(states[:, 0:3] - bsk.r_CN_N).max() < 1e-6


def test_all_four_engines_come_from_one_case():
    """Basilisk's runs are the runner's engines of the very case ours run: same grid."""
    case = compare_orbit_multibody.cases(compare_orbit_multibody.validate_parameters(n_orbits=0.02))["extended"]
    runs = V.basilisk_runs(case)
    assert runs["bsm"].engine.case is case and runs["mujoco"].engine.case is case
    assert runs["bsm"].grid == runs["mujoco"].grid == case.grid


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown scenario"):
        V.run_case("scenarioNope")
    with pytest.raises(ValueError, match="regimes"):
        V.run_case("scenarioCompareOrbitMultibody", "both")
    with pytest.raises(ValueError, match="regimes"):
        V.run_case("scenarioCompareOrbit", "compact")
    with pytest.raises(ValueError, match="horizon_s"):
        V.run_case("scenarioCompareTorque", "orbiting", horizon_s=-1.0)
    with pytest.raises(ValueError, match="unknown parameter"):
        V.run_case("scenarioCompareOrbit", hub_mass=1.0)


def test_horizon_overrides_land_on_the_grid():
    res = V.run_case("scenarioCompareOrbitMultibody", "compact", horizon_s=200.0, dt=0.2, record_dt=10.0,
                     measure_floor=False)
    assert res.n_steps == 1000 and res.tf_s == pytest.approx(200.0) and res.n_grid == 21
    assert res.mujoco_floor is None
    res = V.run_case("scenarioCompareOrbit", horizon_s=600.0)
    assert res.tf_s == 600.0 and res.n_grid == 11
    torque = compare_torque.cases(compare_torque.validate_parameters(record_dt=1.0))["orbiting"]
    assert V.with_horizon(torque, 119.6).grid.n_steps * torque.grid.dt == pytest.approx(120.0)


def test_tables_and_summary(default_results):
    results = list(default_results.values())
    header, rows = V.three_way_rows(results)
    assert len(rows) == 2 * len(results) and all(len(r) == len(header) for r in rows)
    kinds = {r[3] for r in rows}
    assert kinds == {"Kepler", "uniform motion"}
    header, rows = V.cross_engine_rows(results)
    assert all(len(r) == len(header) for r in rows)
    compact = [r for r in rows if r[0] == "scenarioCompareOrbitMultibody / compact"]
    assert {r[2] for r in compact} == {"CoM position [m]", "hub attitude [rad]", "wheel speeds [rad/s]"}
    assert all(r[6] == "-" for r in compact)  # 600 s, not the default horizon: no [Basilisk] figure
    s = V.summary(results)
    assert s["basilisk_version"] == "2.12.1" and len(s["cases"]) == len(results)
    assert all(c["tolerance_failures"] == [] for c in s["cases"])
    assert all(v < 1 for c in s["cases"] for pair in c["tolerance_margins"].values() for v in pair.values())
