"""Scenario modules: parameters validated in one place, notebooks in sync with them,
files written together and only after validation."""

import ast
import json
import math

import pytest

from dyncompare.case import Case
from dyncompare.gravity_torque import case_rate_estimate
from dyncompare.scenarios import SCENARIOS
from dyncompare.scenarios.registry import notebooks
from dyncompare.scenarios import compare_orbit as orbit
from dyncompare.scenarios import compare_orbit_multibody as mb

NAN = float("nan")

#: bad inputs and the parameter each must name; tested (once) by
#: test_robustness.py::test_existing_bad_input_is_a_clear_value_error_and_writes_nothing
BAD_INPUTS = [
    (orbit, {"dt": 0.0}, "dt"),
    (orbit, {"dt": -1.0}, "dt"),
    (orbit, {"dt": NAN}, "dt"),
    (orbit, {"dt": math.inf}, "dt"),
    (orbit, {"dt": "10"}, "dt"),
    (orbit, {"record_dt": 55.0}, "record_dt"),
    (orbit, {"eccentricity": 1.0}, "eccentricity"),
    (orbit, {"eccentricity": -0.1}, "eccentricity"),
    (orbit, {"mass": 0.0}, "mass"),
    (orbit, {"mass": -750.0}, "mass"),
    (orbit, {"inertia_diag": [900.0, 800.0]}, "inertia_diag"),
    (orbit, {"inertia_diag": [900.0, 100.0, 100.0]}, "inertia_diag"),
    (orbit, {"semi_major_axis_m": -7e6}, "semi_major_axis_m"),
    (orbit, {"n_orbits": 0.0}, "n_orbits"),
    (orbit, {"timing_trials": 0}, "timing_trials"),
    (orbit, {"save_timing": "yes"}, "save_timing"),
    (orbit, {"dtt": 10.0}, "dtt"),
    (mb, {"rw_torque": [0.01, 0.02]}, "rw_torque"),
    (mb, {"omega0_B": [0.0, 0.0, NAN]}, "omega0_B"),
    (mb, {"hub_core_inertia": [-400.0, 380.0, 360.0]}, "hub_core_inertia"),
    (mb, {"hub_core_inertia": [400.0, 100.0, 100.0]}, "hub_core_inertia"),
    (mb, {"panel_inertia": [30.0, 5.0, 5.0]}, "panel_inertia"),
    (mb, {"panel_k": -1.0}, "panel_k"),
    (mb, {"panel_c": -0.1}, "panel_c"),
    (mb, {"panel_d": 0.0}, "panel_d"),
    (mb, {"panel_mass": 0.0}, "panel_mass"),
    (mb, {"rw_js": 0.1, "rw_jt": 0.04}, "rw_js"),
    (mb, {"rw_mass": 0.0}, "rw_mass"),
    (mb, {"hub_mass": NAN}, "hub_mass"),
    (mb, {"record_dt": 0.25}, "record_dt"),
    (mb, {"panel_theta0_deg": 120.0}, "panel_theta0_deg"),
    (mb, {"eccentricity": 0.999999, "semi_major_axis_m": 7e6, "n_orbits": 1e-12}, "n_orbits"),
    (mb, {"wheel_count": 4}, "wheel_count"),
]


def test_every_scenario_module_exposes_the_api():
    for info in SCENARIOS.values():
        mod = info.load()
        assert mod.NAME == info.name
        # the Case API: parameters -> cases -> summary -> figures -> physics checks
        for attr in ("PARAMETERS", "validate_parameters", "cases", "summarize", "figures", "check", "run", "bench",
                     "TIMED", "TIMING_HEADER"):
            assert hasattr(mod, attr), (info.name, attr)
        for attr in ("validate_parameters", "cases", "summarize", "figures", "check", "run", "bench"):
            assert callable(getattr(mod, attr)), (info.name, attr)
        cases = mod.cases(mod.validate_parameters())
        assert cases and all(isinstance(c, Case) for c in cases.values()), info.name
        assert set(mod.TIMED) <= set(cases), info.name  # every timed row is a case of the scenario


def _parameters_cell(path):
    nb = json.loads(path.read_text())
    cells = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(cells) == 1, "exactly one cell tagged 'parameters'"
    values = {}
    for node in ast.parse("".join(cells[0]["source"])).body:
        assert isinstance(node, ast.Assign), "the parameters cell holds only assignments"
        values[node.targets[0].id] = ast.literal_eval(node.value)
    return nb, values


@pytest.mark.parametrize("name", list(notebooks()))
def test_notebook_parameters_match_the_library(name):
    info = notebooks()[name]
    nb, values = _parameters_cell(info.notebook)
    spec = {p.name: p.default for p in info.load().PARAMETERS}
    assert list(values) == list(spec), "same names, same order"
    for k, v in spec.items():
        assert values[k] == v, k
    assert not any(c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"), "stored without outputs"


@pytest.mark.parametrize("name", list(notebooks()))
def test_notebook_cells_have_unique_ids(name):
    """nbformat 4.5: every cell carries an id, unique in its notebook (a missing one is a
    warning of nbformat today and an error in its future versions)."""
    nb = json.loads(notebooks()[name].notebook.read_text())
    assert (nb["nbformat"], nb["nbformat_minor"]) >= (4, 5)
    ids = [c.get("id") for c in nb["cells"]]
    assert None not in ids, [i for i, x in enumerate(ids) if x is None]
    assert len(set(ids)) == len(ids)


def test_orbit_run_writes_the_contract_files(tmp_path):
    result = orbit.run(save_json=True, results_dir=tmp_path, dt=20.0)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(["scenarioCompareOrbit.json", "scenarioCompareOrbit_trajectory.svg",
                            "scenarioCompareOrbit_accuracy.svg", "scenarioCompareOrbit_crossError.svg"])
    data = json.loads((tmp_path / "scenarioCompareOrbit.json").read_text())
    for key in ("scenario", "parameters", "n_samples", "requested_tf_s", "tf_s", "orbit_period_s", "bsm_vs_kepler_max_m",
                "mujoco_vs_kepler_max_m", "cross_engine_position_max_m", "bsm_energy_drift", "mujoco_energy_drift",
                "final_state"):
        assert key in data, key
    assert data["parameters"]["dt"] == 20.0
    assert set(data["final_state"]) == {"bsm", "mujoco"}
    assert set(data["final_state"]["bsm"]) == {"t_s", "r_N_m", "v_N_mps"}
    assert data["provenance"]["versions"]["mujoco"] == "3.11.0"
    assert result.summary["n_samples"] == 195


def test_orbit_defaults_reproduce_basilisk_figures():
    """scenarios.md [Basilisk]: 3.0468e-2 m vs Kepler (within 1 %), cross-engine <= 1e-6 m,
    energy drift <= 1e-10, 195 samples, tf 11640 s."""
    s = orbit.run().summary
    assert s["n_samples"] == 195 and s["tf_s"] == 11640.0
    assert s["bsm_vs_kepler_max_m"] == pytest.approx(3.0468e-2, rel=0.01)
    assert s["mujoco_vs_kepler_max_m"] == pytest.approx(3.0468e-2, rel=0.01)
    assert s["cross_engine_position_max_m"] <= 1e-6
    assert s["bsm_energy_drift"] <= 1e-10 and s["mujoco_energy_drift"] <= 1e-10


def test_multibody_seed_api(default_params, orbit_rv):
    import numpy as np

    from dyncompare.engines.mujoco.model import multibody_model
    from dyncompare.runner import build_engine
    from dyncompare.scenarios.common import orbit_elements
    from dyncompare.scenarios.spacecraft_models import panel_root_dcm

    cases = mb.cases(default_params)
    compact, extended = cases["compact"], cases["extended"]
    np.testing.assert_allclose(np.diag(compact.spacecraft.bsm_hub_inertia), [400.16, 380.16, 360.16])
    m, r = extended.spacecraft.body_mass_distribution(extended.initial.hinge_theta)
    np.testing.assert_allclose(m, [600.0, 50.0, 50.0])
    # the MuJoCo free joint carries the hub origin: r_BN_N = r_CN_N - c (c with the wheel masses)
    y0 = build_engine(extended, "mujoco").initial_state()
    r_B = y0[0:3]
    np.testing.assert_array_equal(extended.initial.r_CN_N, orbit_rv[0])
    c = (np.array([600.0, 50.0, 50.0, 3e-6])[:, None] * np.vstack([r, np.zeros(3)])).sum(0) / (700.0 + 3e-6)
    np.testing.assert_allclose(orbit_rv[0] - r_B, c, atol=1e-9)
    np.testing.assert_allclose(panel_root_dcm(0.8), np.diag([-1.0, -1.0, 1.0]))
    np.testing.assert_allclose(panel_root_dcm(-0.8), np.eye(3))
    assert multibody_model(extended.spacecraft).nbody == 7  # world, hub, 3 wheels, 2 panels
    gg = case_rate_estimate(extended, orbit_elements(default_params).a)
    assert 1e-6 < gg < 3e-6  # 3 n^2 dI / I_mean with dI ~ 2 m_p (x_h + d)^2
    assert mb.horizon(default_params) == pytest.approx(5828.5, abs=1e-9)
