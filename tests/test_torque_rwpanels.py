"""scenarioCompareTorque and scenarioCompareRwPanels: API, parameter checks, the physics on
short horizons, and the notebooks in sync with the modules."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from dyncompare import metrics
from dyncompare.attitude.momentum import analytic_momentum, inertial_angular_momentum
from dyncompare.case import Case
from dyncompare.runner import plan, run_case
from dyncompare.scenarios import SCENARIOS
from dyncompare.scenarios import compare_rw_panels as rw
from dyncompare.scenarios import compare_torque as tq
from dyncompare.scenarios import compare_torque_analysis
from dyncompare.scenarios.spacecraft_models import wheel_mass_fraction

NAN = float("nan")
EPS = np.finfo(float).eps
SERIES = ["scenarioCompareOrbit", "scenarioCompareTorque", "scenarioCompareRwPanels", "scenarioCompareOrbitMultibody"]


# ---------------------------------------------------------------- registry and API


def test_registry_series_order_and_regimes():
    names = list(SCENARIOS)
    assert [n for n in names if n in SERIES] == SERIES
    assert SCENARIOS["scenarioCompareTorque"].regimes == ("orbiting", "at_rest")
    assert SCENARIOS["scenarioCompareRwPanels"].regimes == ()
    assert SCENARIOS["scenarioCompareTorque"].load() is tq
    assert SCENARIOS["scenarioCompareRwPanels"].load() is rw


@pytest.mark.parametrize("module", [tq, rw], ids=["torque", "rwpanels"])
def test_module_api(module):
    for attr in ("NAME", "PARAMETERS", "validate_parameters", "cases", "summarize", "figures", "check", "bench", "run",
                 "TIMED", "TIMING_HEADER"):
        assert hasattr(module, attr), attr
    cases = module.cases(module.validate_parameters())
    assert all(isinstance(c, Case) for c in cases.values())
    assert set(module.TIMED) <= set(cases)
    names = [p.name for p in module.PARAMETERS]
    assert len(names) == len(set(names))
    assert names[:12] == ["results_dir", "save_timing", "timing_trials", "mu", "semi_major_axis_m", "eccentricity",
                          "inclination_deg", "raan_deg", "arg_periapsis_deg", "true_anomaly_deg", "dt", "record_dt"]


def test_parameter_defaults():
    p = tq.validate_parameters()
    assert (p["dt"], p["record_dt"], p["tf"], p["mass"]) == (0.1, 1.0, 600.0, 750.0)
    assert p["inertia_diag"] == [900.0, 800.0, 600.0]
    assert p["torque_B"] == [0.2, -0.3, 0.4] and p["omega0_B"] == [0.02, -0.01, 0.03]
    assert [q.name for q in tq.PARAMETERS][12:] == ["mass", "inertia_diag", "torque_B", "omega0_B", "tf"]
    q = rw.validate_parameters()
    assert (q["dt"], q["record_dt"], q["tf"]) == (0.02, 0.5, 120.0)
    from dyncompare.scenarios.spacecraft_models import SPACECRAFT_PARAMETERS

    assert [x.name for x in rw.PARAMETERS][12:] == ["tf"] + [x.name for x in SPACECRAFT_PARAMETERS]


BAD = [
    (tq, {"dt": 0.0}, "dt"),
    (tq, {"dt": NAN}, "dt"),
    (tq, {"record_dt": 0.15}, "record_dt"),
    (tq, {"tf": 0.0}, "tf"),
    (tq, {"tf": 600.5}, "tf"),
    (tq, {"mass": -1.0}, "mass"),
    (tq, {"inertia_diag": [900.0, 800.0]}, "inertia_diag"),
    (tq, {"inertia_diag": [900.0, 100.0, 100.0]}, "inertia_diag"),
    (tq, {"torque_B": [0.2, -0.3]}, "torque_B"),
    (tq, {"torque_B": [0.2, NAN, 0.4]}, "torque_B"),
    (tq, {"omega0_B": [0.0, math.inf, 0.0]}, "omega0_B"),
    (tq, {"omega0": [0.0, 0.0, 0.0]}, "omega0"),
    (tq, {"eccentricity": 1.0}, "eccentricity"),
    (rw, {"tf": 0.3}, "tf"),
    (rw, {"tf": -120.0}, "tf"),
    (rw, {"record_dt": 0.03}, "record_dt"),
    (rw, {"rw_js": 0.1, "rw_jt": 0.04}, "rw_js"),
    (rw, {"panel_k": -1.0}, "panel_k"),
    (rw, {"omega0_B": [0.01, 0.02]}, "omega0_B"),
    (rw, {"n_orbits": 1.0}, "n_orbits"),
]


@pytest.mark.parametrize("module, bad, name", BAD, ids=[f"{m.NAME}-{n}-{i}" for i, (m, _, n) in enumerate(BAD)])
def test_bad_parameter_is_a_value_error_naming_it_and_writes_nothing(tmp_path, module, bad, name):
    with pytest.raises(ValueError) as info:
        module.run(save_json=True, results_dir=tmp_path, **bad)
    message = str(info.value)
    assert repr(name) in message or message.startswith(f"{name} "), message
    assert list(tmp_path.iterdir()) == []


def test_bench_regimes_are_checked():
    with pytest.raises(ValueError, match="regime"):
        tq.bench(None)
    with pytest.raises(ValueError, match="regime"):
        tq.bench("compact")
    with pytest.raises(ValueError, match="regime"):
        rw.bench("orbiting")
    # the diagnostic case is a case of the scenario but not a timed regime
    assert "coasting" in tq.cases(tq.validate_parameters())
    with pytest.raises(ValueError, match="regime"):
        tq.bench("coasting")


def test_bench_returns_the_contract_keys():
    out = tq.bench("at_rest", trials=1, tf=1.0)
    assert set(out) == {"scenario", "regime", "steps", "trials", "bsm_s", "mujoco_s"}
    assert out["steps"] == 10 and out["regime"] == "at_rest"


# ---------------------------------------------------------------- scenarioCompareTorque physics


def torque_cases(**params):
    return tq.cases(tq.validate_parameters(**params))


@pytest.fixture(scope="module")
def torque_short():
    """Both engines, both cases, 30 s."""
    cases = torque_cases(tf=30.0)
    return {case: run_case(cases[case]) for case in tq.CASES}


def test_engines_get_the_same_description_and_initial_conditions():
    cases = torque_cases()
    c = cases["at_rest"]
    assert c.mu == 0.0 and c.gravity is None and not c.initial.r_CN_N.any() and not c.initial.v_CN_N.any()
    c = cases["orbiting"]
    r, v = c.initial.r_CN_N, c.initial.v_CN_N
    assert c.mu == pytest.approx(3.98600436e14) and np.linalg.norm(r) > 6.9e6
    c = cases["coasting"]
    assert c.mu == 0.0 and not c.initial.r_CN_N.any() and np.array_equal(c.initial.v_CN_N, v)
    b = plan(cases["orbiting"], "bsm").engine
    assert not b.translational_only and np.array_equal(b.tau_B, [0.2, -0.3, 0.4])
    m = plan(cases["orbiting"], "mujoco").engine
    assert m.layout.torque_body == m.model.body("hub").id
    n_in = m.layout.wheel_act.size + m.layout.hinge_dof.size  # the torque follows the wheel and hinge inputs
    assert np.array_equal(m.layout.inp[n_in + 3 : n_in + 6], [0.2, -0.3, 0.4])
    np.testing.assert_allclose(m.model.body_inertia[m.layout.torque_body], [900.0, 800.0, 600.0])


def test_mujoco_applies_the_body_torque_in_world_axes():
    """At rest, omega = 0, a non-identity attitude: qacc (body-frame angular) = I^-1 L_B."""
    run = plan(torque_cases(omega0_B=[0.0, 0.0, 0.0])["at_rest"], "mujoco")
    eng = run.engine
    y = eng.initial_state()
    angle = 0.7
    y[3:7] = [math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0]  # 0.7 rad about y
    ydot = eng.state_derivative(0.0, y)
    np.testing.assert_allclose(ydot[eng.model.nq + 3 : eng.model.nq + 6], np.array([0.2, -0.3, 0.4]) / [900.0, 800.0, 600.0],
                               rtol=1e-12)
    np.testing.assert_allclose(ydot[eng.model.nq : eng.model.nq + 3], 0.0, atol=1e-15)


def test_bsm_attitude_is_bit_identical_orbiting_and_at_rest(torque_short):
    o, a = torque_short["orbiting"]["bsm"], torque_short["at_rest"]["bsm"]
    assert np.array_equal(o.sigma_BN, a.sigma_BN)
    assert np.array_equal(o.omega_BN_B, a.omega_BN_B)
    assert np.linalg.norm(o.r_CN_N[-1] - o.r_CN_N[0]) > 1e5  # it did fly the orbit


def test_mujoco_attitude_differs_by_round_off_only(torque_short):
    o, a = torque_short["orbiting"]["mujoco"], torque_short["at_rest"]["mujoco"]
    d = metrics.attitude_difference(o.sigma_BN, a.sigma_BN).max()
    assert 1e-12 < d < 1e-6, d  # 2.3e-8 rad after 30 s


def test_at_rest_cross_engine_rates_agree_to_round_off(torque_short):
    b, m = torque_short["at_rest"]["bsm"], torque_short["at_rest"]["mujoco"]
    assert metrics.vector_difference(b.omega_BN_B, m.omega_BN_B).max() < 1e3 * EPS * 0.05


def test_analytic_momentum_quadrature_against_closed_form():
    """Spin about z at a constant rate w with a torque along body x:
    integral_0^t [NB] L dt = L (sin wt, 1 - cos wt, 0) / w."""
    w, L, dt = 0.4, 0.3, 0.1
    t = np.arange(0.0, 60.0 + dt / 2, dt)
    sigma = np.column_stack([np.zeros_like(t), np.zeros_like(t), np.tan(w * t / 4)])  # MRP of a rotation wt about z
    H = analytic_momentum(t, sigma, np.zeros(3), [L, 0.0, 0.0])
    exact = L / w * np.column_stack([np.sin(w * t), 1.0 - np.cos(w * t), np.zeros_like(t)])
    np.testing.assert_allclose(H, exact, rtol=0.0, atol=1e-7)  # fourth order: 5.9e-8 here
    # and it is fourth order: halving the spacing divides the error by ~16
    errors = []
    for h in (0.2, 0.1):
        tt = np.arange(0.0, 60.0 + h / 2, h)
        exact_end = L / w * np.array([np.sin(w * tt[-1]), 1.0 - np.cos(w * tt[-1]), 0.0])
        sig = np.column_stack([np.zeros_like(tt), np.zeros_like(tt), np.tan(w * tt / 4)])
        errors.append(np.abs(analytic_momentum(tt, sig, np.zeros(3), [L, 0.0, 0.0])[-1] - exact_end).max())
    assert 12.0 < errors[0] / errors[1] < 20.0, errors


def test_inertial_angular_momentum_identity_and_rotation():
    inertia = np.diag([900.0, 800.0, 600.0])
    H = inertial_angular_momentum(np.zeros((1, 3)), [[0.02, -0.01, 0.03]], inertia)
    np.testing.assert_allclose(H[0], [18.0, -8.0, 18.0])
    sigma_90z = [[0.0, 0.0, math.tan(math.pi / 8)]]  # B rotated 90 deg about z: body x is inertial y
    np.testing.assert_allclose(inertial_angular_momentum(sigma_90z, [[1.0, 0.0, 0.0]], inertia)[0], [0.0, 900.0, 0.0],
                               atol=1e-12)


@pytest.fixture(scope="module")
def momentum_60s():
    """The momentum check of the scenario on 60 s: its every-step runs, on the record_dt grid."""
    p = tq.validate_parameters(tf=60.0)
    cases = tq.cases(p)
    fine = {f"{m}_fine": run_case(cases[f"{m}_fine"]) for m in tq.CASES}
    assert all(cases[k].grid.record_every == 1 for k in fine)
    return compare_torque_analysis.momentum(p, fine)


@pytest.mark.parametrize("case", list(tq.CASES))
@pytest.mark.parametrize("engine", ["bsm", "mujoco"])
def test_angular_momentum_follows_the_analytic_history(case, engine, momentum_60s):
    """60 s: BSM and MuJoCo at rest ~5e-12 (RK4 truncation), MuJoCo orbiting ~9e-8 (the
    orbital-speed round-off floor)."""
    t, err = momentum_60s[case][engine]
    assert t.size == 61 and err[0] == 0.0
    bound = 1e-6 if (engine, case) == ("mujoco", "orbiting") else 1e-10
    assert err.max() < bound, err.max()


def test_torque_run_writes_the_contract_files(tmp_path):
    result = tq.run(save_json=True, results_dir=tmp_path, tf=20.0)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(["scenarioCompareTorque.json"] + [f"scenarioCompareTorque_{f}.svg"
                                                               for f in ("rate", "motionAttError", "attError", "momentum")])
    data = json.loads((tmp_path / "scenarioCompareTorque.json").read_text())
    assert data["scenario"] == "scenarioCompareTorque" and data["parameters"]["tf"] == 20.0
    assert data["bsm_motion_attitude_max_rad"] == 0.0 and data["bsm_motion_identical"] is True
    assert 0.0 < data["mujoco_motion_attitude_max_rad"] < 1e-4
    assert list(data["mujoco_motion_attitude_max_rad_by_dt"]) == ["0.1", "0.05", "0.025"]
    for case in ("orbiting", "at_rest"):
        block = data[case]
        assert block["n_samples"] == 21
        for key in ("cross_engine_attitude_max_rad", "cross_engine_rate_max_radps", "bsm_momentum_error_max",
                    "mujoco_momentum_error_max"):
            assert math.isfinite(block[key]), key
        assert set(block["final_state"]) == {"bsm", "mujoco"}
        assert block["final_state"]["bsm"]["t_s"] == 20.0
    assert {"orbiting", "at_rest", "coasting"} <= set(result.trajectories) == set(tq.cases(result.params))
    assert set(result.trajectories["coasting"]) == {"mujoco"}


# ---------------------------------------------------------------- scenarioCompareRwPanels physics


@pytest.fixture(scope="module")
def rw_short():
    # the round-off levels below were measured with the panels outboard (the layout before
    # panel_layout existed); toward -x, the default since, scenarioCompareRwPanels.check holds
    # the measured levels of both
    return rw.run(tf=10.0, panel_layout="outboard")


def rw_case(**params):
    return rw.cases(rw.validate_parameters(**params))["main"]


def test_rwpanels_is_free_floating():
    for engine in ("bsm", "mujoco"):
        planned = plan(rw_case(tf=10.0), engine)
        assert planned.n_steps == 500 and planned.record_every == 25
    case = rw_case()
    b = plan(case, "bsm").engine
    assert b.mu == 0.0 and not b.case.initial.r_CN_N.any() and not b.case.initial.v_CN_N.any()
    assert len(b.spacecraft.wheels) == 3 and len(b.spacecraft.panels) == 2
    m = plan(case, "mujoco").engine
    assert m.layout.mu == 0.0 and not m.case.initial.r_CN_N.any() and not m.case.initial.v_CN_N.any()
    assert wheel_mass_fraction(case.spacecraft) == pytest.approx(3e-6 / 700.000003)


def test_rwpanels_engines_agree_to_round_off(rw_short):
    s = rw_short.summary
    # default wheel mass: the 4e-9 model difference sets the hinge level (4e-10 rad after 10 s)
    assert s["cross_engine_attitude_max_rad"] < 1e-11
    assert s["cross_engine_rate_max_radps"] < 5e-12
    assert s["cross_engine_wheel_speed_max_radps"] < 5e-12
    assert s["cross_engine_panel_theta_max_rad"] < 3 * s["wheel_mass_fraction"] * math.radians(12.0)
    # near-massless wheels: round-off
    nm = s["near_massless_wheels"]
    assert nm["cross_engine_attitude_max_rad"] < 1e2 * EPS
    assert nm["cross_engine_rate_max_radps"] < 1e2 * EPS
    assert nm["cross_engine_wheel_speed_max_radps"] < 1e3 * EPS
    assert nm["cross_engine_panel_theta_max_rad"] < 1e2 * EPS
    assert s["cross_engine_panel_theta_max_rad"] > 1e4 * nm["cross_engine_panel_theta_max_rad"]


def test_bsm_ignores_the_wheel_mass():
    a = run_case(rw_case(tf=2.0), ["bsm"])["bsm"]
    b = run_case(rw_case(tf=2.0, rw_mass=1e-12), ["bsm"])["bsm"]
    assert np.array_equal(a.sigma_BN, b.sigma_BN) and np.array_equal(a.panel_theta, b.panel_theta)


def test_rwpanels_run_writes_the_contract_files(tmp_path):
    rw.run(save_json=True, results_dir=tmp_path, tf=2.0)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(["scenarioCompareRwPanels.json"] + [f"scenarioCompareRwPanels_{f}.svg"
                                                                 for f in ("rate", "panels", "attError")])
    data = json.loads((tmp_path / "scenarioCompareRwPanels.json").read_text())
    for key in ("n_samples", "cross_engine_attitude_max_rad", "cross_engine_rate_max_radps",
                "cross_engine_wheel_speed_max_radps", "cross_engine_panel_theta_max_rad", "final_state"):
        assert key in data, key
    assert data["n_samples"] == 5
    assert len(data["final_state"]["mujoco"]["panel_theta_rad"]) == 2
    assert len(data["final_state"]["bsm"]["wheel_speeds_radps"]) == 3


# ---------------------------------------------------------------- notebooks


def _notebook(name):
    return json.loads(SCENARIOS[name].notebook.read_text())


@pytest.mark.parametrize("name, module", [("scenarioCompareTorque", tq), ("scenarioCompareRwPanels", rw)])
def test_notebook_parameters_cell_equals_the_defaults(name, module):
    import ast

    nb = _notebook(name)
    [cell] = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    values = {}
    for node in ast.parse("".join(cell["source"])).body:
        values[node.targets[0].id] = ast.literal_eval(node.value)
    assert values == {p.name: p.default for p in module.PARAMETERS}
    assert list(values) == [p.name for p in module.PARAMETERS]
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in nb["cells"] if c["cell_type"] == "code")
    assert [c["id"] for c in nb["cells"]] == [f"cell-{i:02d}" for i in range(len(nb["cells"]))]


@pytest.mark.parametrize("name", ["scenarioCompareTorque", "scenarioCompareRwPanels"])
def test_notebook_links_the_next_comparison_of_the_series(name):
    nb = _notebook(name)
    last = "".join(nb["cells"][-1]["source"])
    following = SERIES[SERIES.index(name) + 1]
    assert last.startswith("**Next comparison:**") and f"({following}.ipynb)" in last
