"""The Pareto studies (scenarioCompareParetoRwPanels, scenarioCompareParetoFlexPanels):
the frontier definition on hand-made points, the order fit, configurations and bad input
(nothing written), divergence and refusal reporting, a reduced sweep in this process
against Basilisk's published figures, and task placement.

Everything runs in this process (``n_workers = 0``); the notebooks exercise dask."""

from __future__ import annotations

import json
import math
import re
import statistics

import numpy as np
import pytest

from dyncompare import metrics
from dyncompare.studies import pareto
from dyncompare.studies import pareto_flex_panels as flex
from dyncompare.studies import pareto_rw_panels as rw
from dyncompare.studies.pareto import Config

NAN = float("nan")


# ---------------------------------------------------------------- the frontier
def _pt(key, wall, err):
    return {"key": key, "wall_s": wall, "err": err}


def test_frontier_keeps_each_point_strictly_below_every_cheaper_one():
    """Hand-made points: a dominated point (b), a point of equal cost and larger error (d),
    a tie in error with a cheaper point (f), a point of equal cost and smaller error (e,
    kept: it sorts before d), and the cheapest point even though it is the least accurate."""
    pts = [_pt("a", 1.0, 1e-2), _pt("b", 2.0, 2e-2), _pt("c", 3.0, 1e-4), _pt("d", 4.0, 1e-3),
           _pt("e", 4.0, 1e-5), _pt("f", 5.0, 1e-5), _pt("g", 6.0, 1e-8), _pt("h", 0.5, 1.0)]
    front = pareto.pareto_frontier(pts, "err")
    assert [p["key"] for p in front] == ["h", "a", "c", "e", "g"]
    walls = [p["wall_s"] for p in front]
    errs = [p["err"] for p in front]
    assert walls == sorted(walls) and errs == sorted(errs, reverse=True)
    # the definition itself: each kept point beats every cheaper point; each dropped one does not
    for p in pts:
        cheaper = [q["err"] for q in pts if (q["wall_s"], q["err"]) < (p["wall_s"], p["err"])]
        assert (p in front) == all(p["err"] < e for e in cheaper), p["key"]


def test_frontier_of_one_point_and_of_none():
    assert pareto.pareto_frontier([_pt("a", 1.0, 0.0)], "err")[0]["key"] == "a"
    assert pareto.pareto_frontier([], "err") == []


@pytest.mark.parametrize("bad", [NAN, math.inf, None])
def test_frontier_refuses_a_point_without_a_finite_error(bad):
    with pytest.raises(ValueError, match="err"):
        pareto.pareto_frontier([_pt("a", 1.0, 1e-3), _pt("x", 2.0, bad)], "err")


# ---------------------------------------------------------------- the order fit
def test_order_fit_on_the_smallest_steps_above_the_floor():
    """err = 3 dt^2 (1 + 40 dt^2): the three smallest steps give 2 to 0.01, the all-points
    fit (Basilisk's way) is pulled up by the dt^4 term; errors within FLOOR_MARGIN x the
    floor are left out."""
    dt = np.array([1e-3, 2e-3, 5e-3, 1e-2, 0.05, 0.1, 0.2])
    err = 3 * dt**2 * (1 + 40 * dt**2)
    err[0] = 1e-9  # near the floor: must not count
    fit = pareto.fit_order(dt, err, floor=1e-10 / 5)
    assert fit["fit_dt"] == [2e-3, 5e-3, 1e-2]
    assert abs(fit["order"] - 2.0) < 0.01
    assert fit["order_all_points"] > 2.1
    assert len(fit["local_orders"]) == 5
    assert pareto.fit_order([0.1], [1e-3], 1e-12)["order"] is None


# ---------------------------------------------------------------- configurations, bad input
@pytest.mark.parametrize("args, name", [
    (("rk3", 0.1), "scheme"), (("RK4", 0.1), "scheme"),
    (("rkf45", 0.5, 0.0), "tol"), (("rkf45", 0.5, -1e-8), "tol"), (("rkf45", 0.5, NAN), "tol"),
    (("rkf78", 0.5, None), "tol"), (("rkf45", 0.5, True), "tol"), (("rk4", 0.1, 1e-8), "tol"),
    (("rk4", 0.0), "dt"), (("rk4", NAN), "dt"), (("rk4", -0.1), "dt"),
    (("rk4", 0.1, None, "extrapolate"), "variant"), (("rkf45", 0.5, 1e-8, "textbook"), "variant"),
])
def test_config_refuses_bad_input_value_error_naming_it(args, name):
    with pytest.raises(ValueError, match=rf"^{name} = "):
        Config(*args)


def test_horizon_must_be_a_whole_number_of_steps():
    """10 s in steps of 300 us is 33333.33 steps: refused naming dt (Basilisk runs 33333 and
    stops at 9.9999 s); 250 us gives 40000."""
    with pytest.raises(ValueError, match=r"'dt': dt = 0.0003 s .* 33333 steps at t = 9.9999 s"):
        pareto.check_horizon(10.0, 3e-4)
    assert pareto.check_horizon(10.0, 2.5e-4) == 40000
    assert pareto.check_horizon(30.0, 0.4) == 75
    with pytest.raises(ValueError, match="whole number of nanoseconds"):
        pareto.check_horizon(1.0, 1e-10)
    defect = flex.horizon_defect(flex.validate_parameters())
    assert defect["status"] == "refused" and "rk2_dts" in defect["message"]


@pytest.mark.parametrize("module, params, name", [
    (rw, {"rkf45_tols": [1e-6, 0.0]}, "rkf45_tols"),
    (rw, {"rkf78_tols": [NAN]}, "rkf78_tols"),
    (rw, {"rkf45_tols": [-1e-8]}, "rkf45_tols"),
    (rw, {"reference_tol": 0.0}, "reference_tol"),
    (rw, {"floor_tol": 1e-14}, "floor_tol"),
    (rw, {"rk4_dts": [0.4, 0.7]}, "rk4_dts"),  # 30 s is not a whole number of 0.7 s steps
    (rw, {"adaptive_dt": 0.7}, "adaptive_dt"),
    (rw, {"tf": 30.05}, "euler_dts"),  # not a whole number of 0.1 s steps
    (flex, {"rk2_dts": [1e-3, 3e-4]}, "rk2_dts"),  # Basilisk's defective point
    (rw, {"rk4_dts": [0.1, 0.1]}, "rk4_dts"),
    (rw, {"euler_dts": [], "rk2_dts": [], "rk4_dts": [], "rkf45_tols": [], "rkf78_tols": []}, "euler_dts"),
    (rw, {"compare_workers": [1.5]}, "compare_workers"),
    (rw, {"n_workers": -1}, "n_workers"),
    (rw, {"timing_trials": 0}, "timing_trials"),
    (flex, {"n_segments": 0}, "n_segments"),
    (rw, {"scheme": "rk4"}, "scheme"),  # unknown parameter
    (flex, {"basilisk_tf": 0.75}, "basilisk_tf"),  # not a whole number of 0.1 s macro steps
    (rw, {"basilisk_configs": "some"}, "basilisk_configs"),
])
def test_bad_parameters_value_error_naming_it_nothing_written(module, params, name, tmp_path):
    with pytest.raises(ValueError, match=name):
        module.validate_parameters(**params)
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=name):
        module.run(save_json=True, results_dir=out, **{"n_workers": 0, **params})
    assert not out.exists()


def test_configurations_of_the_defaults_are_basilisk_sweeps():
    """ParetoRwPanels: Basilisk's 36 configurations (6 + 6 + 6 fixed, 11 + 7 adaptive) plus the
    two variants of each of the 18 adaptive ones; the floor run (rkf78 1e-12) is a sweep
    point and the reference is the only extra task."""
    p = rw.validate_parameters()
    main = [c for c in pareto.configurations(p) if c.variant == "basilisk"]
    assert len(main) == 36 and len(pareto.configurations(p)) == 72
    assert pareto.floor_config(p) in main and pareto.reference_config(p) not in main
    specs = pareto.plan(rw.STUDY, p)
    assert sum(s["role"] == "reference" for s in specs) == 2 and not any(s["role"] == "floor" for s in specs)
    # MuJoCo's components variant is its Basilisk one (one norm per component): not run
    assert len(specs) == 2 * 72 + 2 - 18
    pf = flex.validate_parameters()
    assert max(pf["rk4_dts"]) > pareto.rk4_stability_limit(flex.STUDY, pf)["dt_limit_s"] > 1.25e-2


# ---------------------------------------------------------------- divergence and refusal
def _spec(module, p, config, engine="bsm", trials=1):
    return {"module": module.__name__, "params": p, "engine": engine, "role": "sweep", "scheme": config.scheme,
            "dt": config.dt, "tol": config.tol, "variant": config.variant, "key": config.key,
            "timing_trials": trials, "group": "g", "compile_estimate_s": 1.0, "cost_estimate_s": 1.0}


def test_refusal_beyond_the_rk4_limit_and_divergence_are_reported_never_plotted():
    """ParetoFlexPanels (N = 16): RK4 at 20 ms is beyond the fastest joint mode's limit
    (14.1 ms): refused by the case, nothing runs; RK2 at 10 ms grows without bound and
    stops with a non-finite state within the first second. Both become rows with status,
    message and no error, listed in the summary, absent from the frontier."""
    p = flex.validate_parameters(tf=1.0, rk2_dts=[1e-2], rk4_dts=[2e-2], rkf45_tols=[], rkf78_tols=[],
                                 adaptive_variants=False)
    refused = pareto.run_task(_spec(flex, p, Config("rk4", 2e-2)))
    assert refused["status"] == "refused" and refused["message"].startswith(pareto.REFUSED_STABILITY)
    assert "'dt' = 0.02" in refused["message"] and refused["wall_s"] is None and refused["warmup_s"] == 0.0
    diverged = pareto.run_task(_spec(flex, p, Config("rk2", 1e-2)))
    assert diverged["status"] == "diverged" and "PropagationError" in diverged["message"]
    assert "non-finite" in diverged["message"] and diverged["sigma_BN"] is None
    ref = {"status": "ok", "sigma_BN": [0.0, 0.0, 0.0], "r_BN_N": [0.0, 0.0, 0.0]}
    rows = [pareto._row(r, ref) for r in (refused, diverged)]
    assert [r["refused"] for r in rows] == [True, False] and [r["diverged"] for r in rows] == [False, True]
    assert all(r["attitude_error_rad"] is None for r in rows)
    assert pareto._ok(rows) == []


def test_mujoco_components_norm_is_its_basilisk_norm():
    """MuJoCo groups per component already: the components variant is bit-identical (which is
    why the study does not run it); on the BSM the option changes the groups."""
    p = rw.validate_parameters(tf=2.0)
    a = pareto.run_task(_spec(rw, p, Config("rkf45", 0.5, 1e-6), "mujoco"))
    b = pareto.run_task(_spec(rw, p, Config("rkf45", 0.5, 1e-6, "components"), "mujoco"))
    assert a["status"] == b["status"] == "ok"
    assert a["sigma_BN"] == b["sigma_BN"] and a["rhs_evaluations"] == b["rhs_evaluations"]
    assert pareto.skipped(Config("rkf45", 0.5, 1e-6, "components"), "mujoco")
    assert not pareto.skipped(Config("rkf45", 0.5, 1e-6, "components"), "bsm")


# ---------------------------------------------------------------- the side-by-side task
def test_side_by_side_task_alternates_trials_of_a_minimum_length():
    """The task of the side-by-side phase, here with our BSM as "theirs" and our MuJoCo as
    "ours" (the mechanism does not need Basilisk): both sides warmed up and timed in the same
    process over the spec's horizon, each trial at least ``min_trial_s`` of back-to-back runs
    (a 1 s horizon runs in about a millisecond: many per trial), as many trials on each side,
    no more than ``timing_trials``, and fewer once "theirs" holds ``timing_budget_s``; every
    run of a side ends in the same state, and the two final attitudes agree (to 2e-11 rad
    here: the engines' one model difference, the BSM's massless wheels)."""
    p = rw.validate_parameters(tf=1.0, rk4_dts=[0.05], rk2_dts=[], euler_dts=[], rkf45_tols=[], rkf78_tols=[],
                               adaptive_variants=False)
    spec = {**_spec(rw, p, Config("rk4", 0.05), "bsm", trials=4), "ours": "mujoco", "role": "basilisk",
            "timing_budget_s": 10.0, "min_trial_s": 0.02}
    r = pareto.run_side_by_side_task(spec)
    assert r["status"] == "ok" and r["message"] is None and r["trials_identical"] and r["ours_trials_identical"]
    assert len(r["wall_trials_s"]) == len(r["ours_wall_trials_s"]) == 4
    assert len(r["repeats"]) == len(r["ours_repeats"]) == 4 and min(r["repeats"] + r["ours_repeats"]) > 1
    for side in ("", "ours_"):
        assert r[f"{side}wall_s"] == statistics.median(r[f"{side}wall_trials_s"])
    assert r["task_wall_s"] >= 8 * 0.02  # eight trials of at least 20 ms each
    diff = metrics.attitude_difference(np.array(r["sigma_BN"]), np.array(r["ours_sigma_BN"]))[0]
    assert diff < 1e-9
    budget = pareto.run_side_by_side_task({**spec, "timing_budget_s": 1e-9, "min_trial_s": 0.0})
    assert len(budget["wall_trials_s"]) == len(budget["ours_wall_trials_s"]) == 1 and budget["repeats"] == [1]


# ---------------------------------------------------------------- a reduced sweep
@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    """ParetoRwPanels with RK4 at three steps, one RKF45 and one RKF78 tolerance (both
    variants), in this process, two timed runs each."""
    out = tmp_path_factory.mktemp("pareto")
    result = rw.run(save_json=True, results_dir=out, n_workers=0, compare_workers=[], timing_trials=2,
                    euler_dts=[], rk2_dts=[], rk4_dts=[0.1, 0.05, 0.02], rkf45_tols=[1e-8], rkf78_tols=[1e-9])
    return result, out


def test_reduced_sweep_files_rows_and_checks(reduced):
    result, out = reduced
    names = sorted(p.name for p in out.iterdir())
    stem = rw.NAME
    assert names == sorted([f"{stem}.json", f"{stem}.csv"] + [f"{stem}_{f}.svg" for f in
                           ("pareto", "frontier", "paretoPosition", "frontierPosition", "errorVsStep", "variants")])
    data = json.loads((out / f"{stem}.json").read_text())
    rows = data["rows"]
    # 3 rk4 + 2 adaptive x 3 variants on the BSM, minus MuJoCo's components, + the floor run
    assert len(rows) == 2 * (3 + 2 * 3) - 2 + 2
    for r in rows:
        assert {"scheme", "dt_s", "tol", "engine", "attitude_error_rad", "position_error_m", "wall_s",
                "rhs_evaluations", "rejected_steps", "diverged"} <= set(r)
        floor_run = r["key"] == Config("rkf78", 0.5, 1e-12).key  # not a sweep point here: one run
        assert r["status"] == "ok" and r["trials_identical"] and len(r["wall_trials_s"]) == (1 if floor_run else 2)
    rk4 = [r for r in rows if r["scheme"] == "rk4"]
    assert all(r["rhs_evaluations"] == 4 * round(30.0 / r["dt_s"]) and r["rejected_steps"] == 0 for r in rk4)
    assert all(r["rejected_steps"] > 0 for r in rows if r["kind"] == "adaptive")
    assert len((out / f"{stem}.csv").read_text().splitlines()) == len(rows) + 1
    rw.check(result.summary, result.params)  # orders, Basilisk's figures, floors, determinism


def test_reduced_sweep_against_basilisk_figures(reduced):
    """Our BSM against Basilisk's BSM (series.md): RK4 0.1, 0.05, 0.02 within 1 %, RKF45 1e-8
    within 10 %; the floor run is not held to its figure (it is the floor)."""
    summary = reduced[0].summary
    table = {(c["key"], c["engine"]): c for c in summary["basilisk_comparison"]}
    for key in (Config("rk4", 0.1).key, Config("rk4", 0.05).key, Config("rk4", 0.02).key,
                Config("rkf45", 0.5, 1e-8).key):
        c = table[(key, "bsm")]
        assert c["compared"] and c["within"] and c["source"] == pareto.BASILISK_SOURCE, c
        assert not table[(key, "mujoco")]["compared"]
    floor = table[(Config("rkf78", 0.5, 1e-12).key, "bsm")]
    assert not floor["compared"] and "floor" in floor["reason"]
    assert abs(summary["engines"]["bsm"]["reference_floor_attitude_rad"] / 6.2e-12 - 1) < 0.05


def test_reduced_sweep_frontier_and_variants(reduced):
    """The frontier obeys its definition on the measured points; local extrapolation
    propagates the 5th/8th-order solution at the same cost and lands below Basilisk's."""
    summary = reduced[0].summary
    for engine, e in summary["engines"].items():
        floor_run = Config("rkf78", 0.5, 1e-12).key  # measured for the floor, not a point of this sweep
        pts = [r for r in pareto._ok(summary["rows"], engine) if r["key"] != floor_run]
        keys = e["frontier_attitude"]["keys"]
        assert keys == [p["key"] for p in pareto.pareto_frontier(pts, "attitude_error_rad")]
        assert e["frontier_attitude"]["points"][0]["wall_s"] == min(p["wall_s"] for p in pts)
        assert e["frontier_attitude"]["points"][-1]["attitude_error_rad"] == min(p["attitude_error_rad"] for p in pts)
        for v in e["variant_shift"]:
            x = v["extrapolate"]
            assert x["error_ratio"] < 0.5, (engine, v)
            assert x["evaluations_ratio"] == pytest.approx(1.0, abs=0.05), (engine, v)


def test_check_fails_on_a_point_off_basilisk_figure(reduced):
    summary = json.loads(json.dumps(reduced[0].summary))
    c = next(c for c in summary["basilisk_comparison"] if c["compared"])
    c["relative_difference"] = 0.03 if c["tolerance"] == 0.01 else 0.2
    with pytest.raises(pareto.CheckFailed, match=r"\[Basilisk\]"):
        rw.check(summary, reduced[0].params)


# ---------------------------------------------------------------- placement
def test_assign_workers_keeps_groups_together_and_balances():
    specs = [{"group": g, "cost_estimate_s": c, "compile_estimate_s": 3.0}
             for g, c in [("a", 1.0), ("a", 1.0), ("b", 1.0), ("b", 1.0), ("c", 0.5), ("d", 0.5)]]
    w = pareto.assign_workers(specs, ["w1", "w2"])
    assert w[0] == w[1] and w[2] == w[3]
    load = {x: 0.0 for x in ("w1", "w2")}
    seen = set()
    for s, x in zip(specs, w):
        load[x] += s["cost_estimate_s"] + (s["compile_estimate_s"] if (x, s["group"]) not in seen else 0.0)
        seen.add((x, s["group"]))
    assert abs(load["w1"] - load["w2"]) <= 1.0
    big = [{"group": "a", "cost_estimate_s": 10.0, "compile_estimate_s": 1.0} for _ in range(4)]
    assert set(pareto.assign_workers(big, ["w1", "w2"])) == {"w1", "w2"}  # a group above the share is split


# ---------------------------------------------------------------- side by side with Basilisk
def test_reduced_sweep_side_by_side_with_basilisk(reduced):
    """Basilisk's engines timed per configuration beside ours (timings reported, not held):
    every Basilisk-semantics point on both pairs, a speedup in each of our rows, and the
    final attitudes of each pair the same to round-off for the fixed steps and the BSM
    (the builders run the same scheme; MuJoCo's adaptive points differ from MJScene's by
    the tolerance: tests/test_validation_integrators_basilisk.py)."""
    pytest.importorskip("Basilisk")
    result, _ = reduced
    b = result.summary["basilisk_side_by_side"]
    assert b["included"] and b["reason"] is None and not b["scaled_to_tf"]
    keys = {c.key for c in pareto.configurations(result.params) if c.variant == "basilisk"}
    assert {(e["key"], e["engine"]) for e in b["rows"]} == {(k, e) for k in keys for e in pareto.ENGINES}
    assert b["min_trial_s"] == result.params["basilisk_min_trial_s"] > 0
    for e in b["rows"]:
        assert e["status"] == "ok" and e["speedup"] > 0 and e["basilisk_wall_s"] > 0 and e["trials_identical"]
        assert e["speedup"] == e["basilisk_wall_measured_s"] / e["ours_wall_measured_s"]  # the same task's trials
        assert len(e["ours_repeats"]) == len(e["basilisk_repeats"]) >= 1
        # the speedup within each pass: Basilisk's trial over ours beside it
        assert e["speedup_trials"] == [t / o for t, o in zip(e["basilisk_wall_trials_s"], e["ours_wall_trials_s"])]
        assert min(e["speedup_trials"]) <= e["speedup"] <= max(e["speedup_trials"])
        if e["engine"] == "bsm" or e["tol"] is None:
            assert e["final_attitude_difference_rad"] < 1e-13, e
        else:
            assert e["final_attitude_difference_rad"] < 10 * e["tol"], e
    timed = {(r["key"], r["engine"]): r for r in result.summary["rows"] if r["speedup_vs_basilisk"] is not None}
    assert set(timed) == {(e["key"], e["engine"]) for e in b["rows"]}
    assert all(b["per_engine"][e]["n_timed"] == len(keys) for e in pareto.ENGINES)
    for engine, s in b["per_engine"].items():
        passes = [e["speedup_trials"] for e in b["rows"] if e["engine"] == engine]
        assert s["n_meeting_target_every_pass"] == sum(min(t) >= s["target"] for t in passes)
        assert s["n_meeting_target_no_pass"] == sum(max(t) < s["target"] for t in passes)
        assert s["n_meeting_target_every_pass"] <= s["n_meeting_target"] <= s["n_timed"] - s["n_meeting_target_no_pass"]
        # per scheme: the cost of one derivative evaluation on each side, from our counts over the horizon
        rows = [e for e in b["rows"] if e["engine"] == engine]
        assert set(s["per_scheme"]) == {e["scheme"] for e in rows}
        for scheme, agg in s["per_scheme"].items():
            mine = [e for e in rows if e["scheme"] == scheme]
            assert agg["n_timed"] == len(mine)
            assert agg["speedup_median"] == pytest.approx(statistics.median(e["speedup"] for e in mine))
            assert agg["ours_us_per_evaluation_median"] > 0 and agg["basilisk_us_per_evaluation_median"] > 0
    for e in b["rows"]:
        config = pareto.Config(e["scheme"], e["dt_s"], e["tol"])
        if not config.adaptive:  # a fixed scheme: stages x steps over the horizon
            steps = round(result.params["basilisk_tf"] / e["dt_s"])
            assert (e["trial_steps"], e["rhs_evaluations"]) == (steps, pareto.tableau_of(e["scheme"]).stages * steps)
        else:
            assert e["rhs_evaluations"] == pareto.tableau_of(e["scheme"]).stages * e["trial_steps"] > 0
        assert e["ours_us_per_evaluation"] == pytest.approx(e["ours_wall_measured_s"] / e["rhs_evaluations"] * 1e6)


def test_side_by_side_table_shows_the_range_of_the_passes():
    """A speedup measured over several passes is shown with its lowest and highest pass in
    one unbreakable bracket, and the per-engine line counts the configurations that met the
    target on every pass and on none; a one-pass speedup is shown alone."""
    from dyncompare.reporting import NUMBER_SPAN
    from dyncompare.studies.pareto_figures import side_by_side_table

    p = rw.validate_parameters(include_basilisk=False)
    row = {"key": "rk4|0.1|None|basilisk", "scheme": "rk4", "dt_s": 0.1, "tol": None, "variant": "basilisk",
           "engine": "mujoco", "wall_s": 0.5}
    res = {"key": row["key"], "scheme": "rk4", "dt": 0.1, "tol": None, "engine": "basilisk_mjscene", "ours": "mujoco",
           "status": "ok", "message": None, "wall_s": 3.0, "wall_trials_s": [2.0, 3.0, 4.0], "repeats": [1, 1, 1],
           "ours_wall_s": 1.0, "ours_wall_trials_s": [1.0, 1.0, 1.0], "ours_repeats": [2, 2, 2],
           "trials_identical": True, "ours_trials_identical": True, "sigma_BN": [0.1, 0.0, 0.0],
           "ours_sigma_BN": [0.1, 0.0, 0.0]}
    one = {**res, "key": "rk4|0.2|None|basilisk", "dt": 0.2, "wall_trials_s": [2.0], "ours_wall_trials_s": [1.0],
           "wall_s": 2.0, "repeats": [1], "ours_repeats": [1]}
    b = pareto.side_by_side(rw.STUDY, p, [row], [res, one], {"mode": "local_cluster"}, None)
    assert {e["key"]: e["speedup_trials"] for e in b["rows"]} == {res["key"]: [2.0, 3.0, 4.0], one["key"]: [2.0]}
    s = b["per_engine"]["mujoco"]
    assert (s["n_meeting_target"], s["n_meeting_target_every_pass"], s["n_meeting_target_no_pass"]) == (1, 0, 1)
    # no evaluation counts in these results: the per-scheme costs say so (None), the speedups remain
    assert s["per_scheme"] == {"rk4": {"n_timed": 2, "speedup_median": 2.5, "basilisk_us_per_evaluation_median": None,
                                       "ours_us_per_evaluation_median": None}}
    text = side_by_side_table({"basilisk_side_by_side": b})
    assert "| " + NUMBER_SPAN.format("3 (2–4)") + " | " + NUMBER_SPAN.format("2.5") + " | yes |" in text
    assert "| " + NUMBER_SPAN.format("2") + " | " + NUMBER_SPAN.format("2.5") + " | no |" in text
    assert "1 of 2 configurations at or above the target 2.5x (0 on every pass of the trials, 1 on none)" in text
    assert "lowest and highest value within one pass" in text


def test_side_by_side_without_basilisk_says_why():
    p = rw.validate_parameters(include_basilisk=False)
    rows = [{"key": "k", "engine": "bsm"}]
    b = pareto.side_by_side(rw.STUDY, p, rows, None, None, "include_basilisk = False")
    assert not b["included"] and b["reason"] == "include_basilisk = False" and b["rows"] == []
    assert rows[0]["speedup_vs_basilisk"] is None


def test_flex_panels_times_basilisk_on_its_own_list_over_a_shorter_horizon():
    p = flex.validate_parameters()
    cs = pareto.basilisk_timed_configs(flex.STUDY, p)
    assert {c.key for c in cs} == set(flex.BASILISK_SWEEP) and p["basilisk_tf"] == 1.0
    specs = pareto.plan_basilisk(flex.STUDY, p)
    assert len(specs) == 2 * len(cs) and all(s["params"]["tf"] == 1.0 for s in specs)
    assert {s["engine"] for s in specs} == {"basilisk_bsm", "basilisk_mjscene"}
    assert len(pareto.basilisk_timed_configs(flex.STUDY, {**p, "basilisk_configs": "all"})) > len(cs)


def test_frontier_figure_marks_each_frontier_point_once_in_order(reduced):
    """The frontier panels' markers (one collection per run of one scheme) are the frontier's
    points in its order, each in its scheme's colour, and the legend names each scheme once."""
    from matplotlib.colors import to_rgba

    from dyncompare.studies.pareto_figures import FLOOR, SCHEME_STYLE

    summary, fig = reduced[0].summary, reduced[0].figures["frontier"]
    for ax, engine in zip(fig.axes, ("bsm", "mujoco")):
        front = summary["engines"][engine]["frontier_attitude"]["points"]
        marks = [c for c in ax.collections if c.get_zorder() == 4]
        xy = np.concatenate([c.get_offsets() for c in marks])
        colours = [tuple(c.get_facecolor()[0]) for c in marks for _ in c.get_offsets()]
        assert xy[:, 0].tolist() == [p["wall_s"] for p in front]
        assert xy[:, 1].tolist() == [max(p["attitude_error_rad"], FLOOR) for p in front]
        assert colours == [to_rgba(SCHEME_STYLE[p["scheme"]][0]) for p in front]
        schemes = list(dict.fromkeys(p["scheme"] for p in front))
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert [x for x in labels if x in {s[2] for s in SCHEME_STYLE.values()}] == \
            [SCHEME_STYLE[s][2] for s in schemes]


def test_log_axes_minor_ticks_at_2_and_5_of_each_decade(reduced):
    """Every log axis of the Pareto figures spanning one to ten decades draws its minor ticks
    at 2 and 5 of each decade, unlabelled; narrower and wider ones keep matplotlib's default
    (``subs='auto'``). Checked on the ticks the axes draw after a render."""
    from dyncompare.plotting import figure_svg_bytes
    from dyncompare.studies.pareto_figures import MINOR_SUBS

    thinned = 0
    for name, fig in reduced[0].figures.items():
        figure_svg_bytes(fig)
        for ax in fig.axes:
            for axis, view in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
                if axis.get_scale() != "log":
                    continue
                lo, hi = sorted(view)
                if not 1.0 < np.log10(hi / lo) <= 10.0:
                    assert axis.get_minor_locator()._subs == "auto", name
                    continue
                minors = np.asarray(axis.get_minor_locator()())
                minors = minors[(minors >= lo) & (minors <= hi)]
                mantissa = np.round(minors / 10.0 ** np.floor(np.log10(minors) + 1e-12), 9)
                assert minors.size > 0 and set(mantissa) <= set(MINOR_SUBS), (name, mantissa)
                assert all(t.get_text() == "" for t in axis.get_minorticklabels()), name
                thinned += 1
    assert thinned >= 5


def test_basilisk_table_has_one_row_per_configuration_and_states_the_rule_once():
    """Both engines of a configuration share its row; the rule's words are explained (and
    the source named) once, under the table, not repeated in every row."""
    def entry(key, engine, ours, compared, within, reason, tol=None, kind_tol=0.01):
        return {"key": key, "scheme": "rk4" if tol is None else "rkf78", "dt_s": 0.1, "tol": tol, "engine": engine,
                "ours_rad": ours, "basilisk_rad": 1e-6, "source": pareto.BASILISK_SOURCE,
                "relative_difference": None if ours is None else ours / 1e-6 - 1.0, "tolerance": kind_tol,
                "compared": compared, "within": within, "reason": reason}
    summary = {"basilisk_comparison": [
        entry("rk4_0.1", "bsm", 1.001e-6, True, True, "compared"),
        entry("rk4_0.1", "mujoco", 1.002e-6, False, None, "Basilisk's figure is its BSM's"),
        entry("rkf78_1e-12", "bsm", 1.3e-6, True, False, "compared", tol=1e-12, kind_tol=0.1),
        entry("rkf78_1e-12", "mujoco", 2e-12, False, None, "error within 100 x the reference floor", tol=1e-12,
              kind_tol=0.1),
    ]}
    from dyncompare.studies import pareto_figures

    text = pareto_figures.basilisk_table(summary)
    table = [ln for ln in text.splitlines() if ln.startswith("|")]
    assert len(table) == 2 + 2  # header, rule, one row per configuration
    cells = [re.sub(r"</?span[^>]*>", "", c) for c in table[2].split("|")[1:-1]]
    assert cells == [" rk4 dt=0.1 s ", " 1.00e-06 ", " 1.00e-06 ", " +0.10 % ", " yes ", " 1.00e-06 ", " +0.20 % ",
                     " shown "]
    assert '<span class="dc-num">+0.10 %</span>' in table[2]  # numbers kept on one line in the book
    assert " NO " in table[3] and " near\u00a0floor " in table[3]
    assert "within 1 % (fixed steps) or 10 % (adaptive pairs)" in text
    assert text.count(pareto.BASILISK_SOURCE) == 1 and text.count("*near floor*") == 1
