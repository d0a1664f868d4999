"""The work-precision study sweepOrbitDt: slope fitter and round-off detector on synthetic
data, a tiny sweep in this process and on dask workers, bad parameters, notebook in sync."""

import ast
import json
import math

import numpy as np
import pytest

from dyncompare.paths import NOTEBOOKS_DIR
from dyncompare.studies import sweep_dt as sw

NAN = float("nan")

#: a tiny sweep: every case, a few seconds in one process (kernels compile once)
TINY = dict(
    compare_workers=[], timing_trials=1, reference_divisor=2,
    orbit_dts=[20.0, 40.0, 80.0, 160.0],
    free_floating_dts=[0.1, 0.2, 0.4], free_floating_tf=4.0,
    orbit_multibody_dts=[0.1, 0.2, 0.4], orbit_multibody_tf=4.0,
)
#: the orbit case only (two kernels to compile in a fresh worker process)
TINY_ORBIT = dict(compare_workers=[], timing_trials=1, orbit_dts=[40.0, 80.0, 160.0], free_floating_dts=[],
                  orbit_multibody_dts=[])


# ----------------------------------------------------------------------------- fitter, detector
def test_fit_slope_recovers_a_power_law():
    dt = np.array([0.1, 0.2, 0.4, 0.8])
    p, c = sw.fit_slope(dt, 3.0e-2 * dt**4)
    assert p == pytest.approx(4.0, abs=1e-12)
    assert c == pytest.approx(3.0e-2, rel=1e-10)
    with pytest.raises(ValueError):
        sw.fit_slope([1.0], [1.0])


def test_pure_truncation_has_no_roundoff():
    dt = 0.0125 * 2.0 ** np.arange(6)
    out = sw.detect_roundoff(dt, 2.0 * dt**4)
    assert out["fitted_slope"] == pytest.approx(4.0, abs=1e-10)
    assert out["roundoff_dt"] is None and out["roundoff_floor"] is None
    assert all(out["fit_mask"]) and not any(out["roundoff_mask"])
    assert out["best_dt"] == dt[0]


def test_roundoff_that_grows_as_the_step_shrinks_is_detected():
    """err = C dt^4 + eps * N (round-off accumulating over N = T/dt steps)."""
    dt = 0.15625 * 2.0 ** np.arange(11)
    T = 5760.0
    err = 1.5e-6 * dt**4 + 2e-11 * (T / dt)
    out = sw.detect_roundoff(dt, err, factor=3.0)
    cross = (2e-11 * T / 1.5e-6) ** 0.2  # truncation = round-off at ~1.9 s
    assert out["roundoff_dt"] is not None and out["roundoff_dt"] < cross
    assert out["fitted_slope"] == pytest.approx(4.0, abs=0.1)
    ro = np.array(out["roundoff_mask"])
    fit = np.array(out["fit_mask"])
    assert not (ro & fit).any()
    assert ro[dt <= out["roundoff_dt"]].all() and not ro[dt > out["roundoff_dt"]].any()
    assert out["best_dt"] > dt[0]  # the smallest step is not the most accurate
    assert out["roundoff_floor"] == pytest.approx(np.median(err[ro]))


def test_a_flat_floor_is_caught_by_the_deviation_from_the_line():
    """A constant floor: the error still decreases, but leaves the fitted line by > 3x."""
    dt = 0.01 * 2.0 ** np.arange(8)
    err = dt**4 + 1e-7
    out = sw.detect_roundoff(dt, err, factor=3.0)
    assert out["roundoff_reason"] is not None and "fitted line" in out["roundoff_reason"]
    assert out["roundoff_dt"] == 0.01  # 1.01e-7 where the line says 1e-8; at 0.02 it is 1.6x
    # dt = 0.02 (1.6x above the line, inside the factor) stays in the fit and pulls it a little
    assert out["fitted_slope"] == pytest.approx(4.0, abs=0.1)


def test_detector_ignores_order_and_unstable_points():
    rng = np.random.default_rng(1)
    dt = 0.05 * 2.0 ** np.arange(7)
    err = 1e-2 * dt**4 * (1.0 + 0.2 * rng.standard_normal(dt.size))
    err[0] = 5e-5  # round-off floor at the smallest step
    ref = sw.detect_roundoff(dt, err)
    perm = rng.permutation(dt.size)
    dt2 = np.append(dt[perm], [6.4, 12.8])
    err2 = np.append(err[perm], [np.inf, NAN])  # unstable largest steps
    out = sw.detect_roundoff(dt2, err2)
    assert out["fitted_slope"] == pytest.approx(ref["fitted_slope"], abs=1e-12)
    assert out["roundoff_dt"] == ref["roundoff_dt"] == dt[0]
    assert out["fit_mask"][-2:] == [False, False] and out["roundoff_mask"][-2:] == [False, False]
    assert 3.5 < out["fitted_slope"] < 4.5


def test_all_roundoff_gives_no_slope_and_bad_inputs_raise():
    out = sw.detect_roundoff([0.1, 0.2, 0.4], [3e-7, 2e-7, 1e-7])  # error grows as dt shrinks
    assert out["fitted_slope"] is None and out["roundoff_dt"] == 0.2
    with pytest.raises(ValueError, match="roundoff_factor"):
        sw.detect_roundoff([1.0, 2.0, 4.0], [1.0, 16.0, 256.0], factor=1.0)
    with pytest.raises(ValueError):
        sw.detect_roundoff([1.0, 2.0], [1.0])


# ----------------------------------------------------------------------------- tiny sweeps
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    stale = out / sw.CASES_DIR / "orbit_bsm_999"
    stale.mkdir(parents=True)
    (stale / sw.CASE_FILE).write_text("{}")
    kept = out / sw.CASES_DIR / "notes"
    kept.mkdir()
    (kept / "README").write_text("not a task folder")
    result = sw.run(save_json=True, results_dir=out, n_workers=0, **TINY)
    return out, result


def test_tiny_sweep_writes_the_contract_files(tiny):
    out, result = tiny
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["sweepOrbitDt.json", "sweepOrbitDt.csv", "sweepOrbitDt_workPrecision.svg",
                            "sweepOrbitDt_errorVsDt.svg", sw.CASES_DIR])
    data = json.loads((out / "sweepOrbitDt.json").read_text())
    assert data["scenario"] == "sweepOrbitDt"
    assert list(data["parameters"]) == [p.name for p in sw.PARAMETERS]
    assert set(data["cases"]) == {"orbit", "freeFloating", "orbitMultibody"}
    for case, block in data["cases"].items():
        for engine in ("bsm", "mujoco"):
            e = block["engines"][engine]
            for key in ("dt", "error", "runtime", "fitted_slope", "roundoff_dt"):
                assert key in e, (case, engine, key)
            assert e["dt"] == sorted(TINY[sw._DT_PARAM[case]])
            assert len(e["error"]) == len(e["runtime"]) == len(e["dt"])
            assert all(r > 0 for r in e["runtime"])
            assert 3.5 < e["fitted_slope"] < 4.6, (case, engine, e["fitted_slope"])
    assert data["wall_time_s_by_workers"].keys() == {"in_process"}
    assert data["errors_identical_across_worker_counts"] is None  # nothing to compare with
    assert data["execution"]["mode"] == "in_process"

    rows = (out / "sweepOrbitDt.csv").read_text().splitlines()
    assert rows[0] == "case,engine,dt,error,runtime"
    assert len(rows) - 1 == 2 * (4 + 3 + 3)
    case, engine, dt, err, rt = rows[1].split(",")
    assert (case, engine, float(dt)) == ("orbit", "bsm", 20.0)
    assert float(err) == pytest.approx(data["cases"]["orbit"]["engines"]["bsm"]["error"][0], rel=1e-6)


def test_tiny_sweep_writes_one_folder_per_task(tiny):
    out, result = tiny
    cases_dir = out / sw.CASES_DIR
    expected = {sw.folder_name(c, e, dt) for c in ("orbit", "freeFloating", "orbitMultibody") for e in sw.ENGINES
                for dt in TINY[sw._DT_PARAM[c]]}
    expected |= {sw.folder_name(c, e, 0.05) for c in ("freeFloating", "orbitMultibody") for e in sw.ENGINES}
    assert {p.name for p in cases_dir.iterdir()} == expected | {"notes"}  # the stale task folder is gone
    assert (cases_dir / "notes" / "README").exists()
    rec = json.loads((cases_dir / "freeFloating_mujoco_0.1" / sw.CASE_FILE).read_text())
    assert rec["role"] == "sweep" and rec["dt_s"] == 0.1 and rec["n_steps"] == 40
    assert rec["error"] == max(rec["error_components"]["attitude_rad"], rec["error_components"]["hinge_rad"])
    assert rec["reference"] == "same engine, dt = 0.05 s"
    ref = json.loads((cases_dir / "freeFloating_mujoco_0.05" / sw.CASE_FILE).read_text())
    assert ref["role"] == "reference" and "error" not in ref
    assert sorted(result.summary["case_folders"]) == sorted(f"{sw.CASES_DIR}/{f}" for f in expected)


def test_engines_share_the_truncation_error(tiny):
    """Same RK4 on the same equations: the two engines' errors agree far below the error itself."""
    _, result = tiny
    for case in ("orbit", "freeFloating"):
        b, m = (result.summary["cases"][case]["engines"][e]["error"] for e in ("bsm", "mujoco"))
        np.testing.assert_allclose(b, m, rtol=1e-4)


def test_a_sweep_on_one_dask_worker_matches_the_in_process_one(tmp_path, tiny):
    pytest.importorskip("distributed")
    result = sw.run(save_json=False, results_dir=tmp_path, n_workers=1, **TINY_ORBIT)
    assert result.summary["execution"]["mode"] == "local_cluster" and result.summary["execution"]["workers"] == 1
    assert set(result.summary["wall_time_s_by_workers"]) == {"1"}
    assert result.files == [] and list(tmp_path.iterdir()) == []
    in_process = tiny[1].summary["cases"]["orbit"]["engines"]["mujoco"]
    on_worker = result.summary["cases"]["orbit"]["engines"]["mujoco"]
    for dt, err in zip(on_worker["dt"], on_worker["error"]):
        assert err == in_process["error"][in_process["dt"].index(dt)]  # bit-identical across processes


def test_two_workers_against_one_compare_runs_with_the_loops_compiled(tmp_path):
    """On two workers with a one-worker re-run, the main size is re-run too, and the speedup
    beside the machine's ceiling divides the two re-runs' wall times (the first sweep may
    have compiled the loops, the re-runs load them)."""
    pytest.importorskip("distributed")
    result = sw.run(save_json=False, results_dir=tmp_path, n_workers=2, **{**TINY_ORBIT, "compare_workers": [1]})
    wall = result.summary["wall_time_s_by_workers"]
    assert set(wall) == {"2", "1", "2 (re-run)"}
    cap = result.summary["wall_time_capacity"]
    assert cap["n_threads"] == 2
    assert cap["sweep_speedup"] == pytest.approx(wall["1"] / wall["2 (re-run)"])
    if cap["measured"]:
        assert cap["sweep_speedup_of_ceiling"] == pytest.approx(cap["sweep_speedup"] / cap["speedup"])


def test_one_worker_against_two_also_compares_warm_runs(tmp_path):
    """Main size 1, re-run on 2: the one-worker size is timed again (its first sweep may
    have compiled the loops), and the speedup divides that re-run by the two-worker run."""
    pytest.importorskip("distributed")
    result = sw.run(save_json=False, results_dir=tmp_path, n_workers=1, **{**TINY_ORBIT, "compare_workers": [2]})
    wall = result.summary["wall_time_s_by_workers"]
    assert set(wall) == {"1", "2", "1 (re-run)"}
    assert result.summary["wall_time_capacity"]["sweep_speedup"] == pytest.approx(wall["1 (re-run)"] / wall["2"])


def test_a_sweep_on_an_existing_scheduler(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = sw.run(save_json=True, results_dir=tmp_path, scheduler=cluster.scheduler_address,
                        **{**TINY_ORBIT, "compare_workers": [1]})
    ex = result.summary["execution"]
    assert ex["mode"] == "scheduler" and ex["scheduler"] == cluster.scheduler_address and ex["workers"] == 1
    assert "skipped" in result.summary["wall_time_note"]
    assert (tmp_path / sw.CASES_DIR / "orbit_mujoco_40" / sw.CASE_FILE).exists()


def test_plan_runs_the_longest_tasks_first():
    p = sw.validate_parameters()
    specs = sw.plan(p)
    assert len(specs) == 2 * (11 + 6 + 1 + 6 + 1)
    costs = [s["cost_estimate_s"] for s in specs]
    assert costs == sorted(costs, reverse=True)
    assert specs[0]["role"] == "reference" and specs[0]["engine"] == "mujoco"
    assert len({s["folder"] for s in specs}) == len(specs)


def test_placement_keeps_kernel_groups_together_and_balances():
    specs = sw.plan(sw.validate_parameters())
    assert sw.assign_workers(specs, ["w0"]) == ["w0"] * len(specs)
    two = sw.assign_workers(specs, ["w0", "w1"])
    groups = {}
    for s, w in zip(specs, two):
        groups.setdefault(s["kernel_group"], set()).add(w)
    assert len(groups) == 4 and all(len(ws) == 1 for ws in groups.values())  # no group compiled twice
    assert {w for ws in groups.values() for w in ws} == {"w0", "w1"}
    many = sw.assign_workers(specs, [f"w{i}" for i in range(8)])
    assert len(set(many)) == 8  # big groups are split when there are more workers than groups
    load = {}
    for s, w in zip(specs, many):
        load[w] = load.get(w, 0.0) + s["cost_estimate_s"]
    assert max(load.values()) <= max(s["cost_estimate_s"] for s in specs) + sum(load.values()) / 8


# ----------------------------------------------------------------------------- bad parameters
BAD = [
    ({"orbit_dts": [10.0, 20.0]}, "orbit_dts"),
    ({"orbit_dts": [10.0, 10.0, 20.0]}, "orbit_dts"),
    ({"orbit_dts": [0.0, 10.0, 20.0]}, "orbit_dts"),
    ({"orbit_dts": [NAN, 10.0, 20.0]}, "orbit_dts"),
    ({"orbit_dts": "10, 20, 40"}, "orbit_dts"),
    ({"orbit_dts": [1e-4, 2e-4, 4e-4]}, "orbit_dts"),
    ({"orbit_dts": [7.0, 10.0, 20.0]}, "orbit_record_dt"),
    ({"orbit_n_orbits": 0.01}, "orbit_n_orbits"),
    ({"orbit_record_dt": 0.0}, "orbit_record_dt"),
    ({"free_floating_dts": [0.1, 0.2, 0.3]}, "multibody_record_dt"),
    ({"multibody_record_dt": 0.3}, "multibody_record_dt"),
    ({"free_floating_tf": 1.0}, "free_floating_tf"),
    ({"orbit_multibody_tf": -600.0}, "orbit_multibody_tf"),
    ({"orbit_dts": [], "free_floating_dts": [], "orbit_multibody_dts": []}, "orbit_dts"),
    ({"n_workers": -1}, "n_workers"),
    ({"n_workers": 1.5}, "n_workers"),
    ({"compare_workers": [0]}, "compare_workers"),
    ({"compare_workers": [1.5]}, "compare_workers"),
    ({"compare_workers": 2}, "compare_workers"),
    ({"timing_trials": -1}, "timing_trials"),
    ({"timing_budget_s": NAN}, "timing_budget_s"),
    ({"reference_divisor": 1}, "reference_divisor"),
    ({"reference_divisor": 10**6}, "reference_divisor"),
    ({"roundoff_factor": 1.0}, "roundoff_factor"),
    ({"scheduler": 8786}, "scheduler"),
    ({"scheduler": " "}, "scheduler"),
    ({"results_dir": 3}, "results_dir"),
    ({"n_orbits": 1.0}, "n_orbits"),
]


@pytest.mark.parametrize("bad, name", BAD, ids=[f"{n}-{i}" for i, (_, n) in enumerate(BAD)])
def test_bad_parameter_is_a_value_error_naming_it_and_writes_nothing(tmp_path, bad, name):
    with pytest.raises(ValueError) as info:
        sw.run(save_json=True, **{"results_dir": tmp_path, "n_workers": 0, **bad})
    assert repr(name) in str(info.value)
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- notebook
def test_notebook_parameters_match_the_study():
    nb = json.loads((NOTEBOOKS_DIR / "sweepOrbitDt.ipynb").read_text())
    cells = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(cells) == 1, "exactly one cell tagged 'parameters'"
    values = {}
    for node in ast.parse("".join(cells[0]["source"])).body:
        assert isinstance(node, ast.Assign), "the parameters cell holds only assignments"
        values[node.targets[0].id] = ast.literal_eval(node.value)
    spec = {p.name: p.default for p in sw.PARAMETERS}
    assert list(values) == list(spec), "same names, same order"
    for k, v in spec.items():
        assert values[k] == v and type(values[k]) is type(v), k
    assert not any(c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"), "stored without outputs"
    assert sw.validate_parameters(**values)["orbit_dts"] == sorted(values["orbit_dts"])
    assert all(math.isfinite(v) for v in values["orbit_dts"])
