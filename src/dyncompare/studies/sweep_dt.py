"""Work-precision of the shared RK4: error against step and against cost (sweepOrbitDt).

Three cases, each with both engines, are propagated over a list of steps ``dt``:

- ``orbit``: scenarioCompareOrbit (point mass, default orbit, ``orbit_n_orbits`` periods),
  error = max position error against the analytic Kepler truth [m];
- ``freeFloating``: the multibody spacecraft of scenarioCompareRwPanels (hub, wheels,
  two panels; mu = 0, at the origin), error = max over the samples of the hub-attitude
  principal angle and the hinge angles against a fine-step reference of the same engine
  (``dt_ref = min(dt) / reference_divisor``) [rad];
- ``orbitMultibody``: the extended spacecraft of scenarioCompareOrbitMultibody in the
  default orbit, the same error as ``freeFloating`` [rad].

RK4 has global error ``C dt^4``: a straight line of slope 4 on log-log axes until the
accumulated rounding of the ``T / dt`` steps takes over. :func:`detect_roundoff` fits the
slope from the largest steps down and marks where round-off takes over (the error stops
decreasing, or leaves the fitted line by more than ``roundoff_factor``).

Every ``(case, engine, dt)`` and every reference is one task (:func:`run_task`), run on
dask.distributed workers (a ``LocalCluster`` of threads in this process by default, whose
propagations release the GIL, see :mod:`.tasks`; an existing cluster with ``scheduler``)
or, with ``n_workers = 0``, in this process. The runtime of a task is the
median propagation time of ``timing_trials`` runs with recorders off, after a one-step
warm-up (JIT) and the recorded run that gives the error (fewer runs for the long ones:
``timing_budget_s``). Each worker process compiles (or loads) the shared RK4 loop once per engine
kernel it runs, so :func:`assign_workers` keeps each kernel group on as few workers as
the balance allows.
"""

from __future__ import annotations

import math
import os
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import metrics, parallel_capacity
from ..case import Case
from ..engines import PlannedRun
from ..io import atomic_write_text, json_text, write_csv_rows
from ..plotting import LABELS, PALETTE, new_figure, project_style
from ..orbits import MU_EARTH
from ..scenarios import compare_orbit
from ..runner import plan as plan_run
from ..scenarios import registry
from ..scenarios.common import ScenarioResult, kepler_truth, orbit_elements, orbit_period, summary_header
from ..scenarios.parameters import Param, steps_per, validate
from ..timing import machine_description
from . import tasks

NAME = "sweepOrbitDt"
#: folder (inside results_dir) holding one sub-folder per task
CASES_DIR = f"{NAME}_cases"
CASE_FILE = "case.json"
ENGINES = ("bsm", "mujoco")
CASES = {
    "orbit": "Two-body orbit (point mass) against the analytic Kepler truth",
    "freeFloating": "Multibody free floating (hub, wheels, panels) against a fine-step reference",
    "orbitMultibody": "Multibody in orbit (extended) against a fine-step reference",
}
#: where each case comes from: (registered scenario, case label of its ``cases``)
SOURCES = {
    "orbit": ("scenarioCompareOrbit", "main"),
    "freeFloating": ("scenarioCompareRwPanels", "main"),
    "orbitMultibody": ("scenarioCompareOrbitMultibody", "extended"),
}
ERROR_UNITS = {"orbit": "m", "freeFloating": "rad", "orbitMultibody": "rad"}
ERROR_LABELS = {
    "orbit": "max position error vs Kepler [m]",
    "freeFloating": "max angle error vs reference [rad]",
    "orbitMultibody": "max angle error vs reference [rad]",
}
#: largest number of RK4 steps of one propagation the parameters may ask for
MAX_SWEEP_STEPS = 20_000_000
#: rough cost per step [us] of each kernel group (case kind, engine), for task placement only
_COST_US = {("orbit", "bsm"): 0.15, ("orbit", "mujoco"): 6.0, ("multibody", "bsm"): 1.6, ("multibody", "mujoco"): 8.0}
#: one-off cost [s] of a kernel group in a fresh process (the shared RK4 loop is compiled for
#: each engine kernel, ~1 s; the engine kernels themselves load from numba's disk cache)
_COMPILE_S = 1.5

PARAMETERS: list[Param] = [
    Param("results_dir", "results", kind="path", doc="where the JSON, CSV, SVG files and the per-case folders go"),
    Param("scheduler", None, kind="path",
          doc="address of a running dask scheduler (e.g. 'tcp://127.0.0.1:8786'); None starts a LocalCluster"),
    Param("n_workers", 2, "-", "LocalCluster workers (threads of this process); 0 runs every case in this process",
          kind="int", low=0),
    Param("compare_workers", [1], "-", "other LocalCluster sizes the whole sweep is re-run at, for its wall time only",
          kind="list", low=1.0),
    Param("timing_trials", 3, "-", "at most this many recorders-off runs per case, median reported; 0 times the "
          "recorded run", kind="int", low=0),
    Param("timing_budget_s", 0.2, "s", "stop timing a case once this much propagation time is measured (>= 1 run)",
          low=0.0),
    Param("reference_divisor", 4, "-", "multibody reference step = smallest swept dt / reference_divisor",
          kind="int", low=2),
    Param("roundoff_factor", 3.0, "-", "round-off takes over where the error leaves the fitted line by this factor",
          low=1.0, low_open=True),
    Param("orbit_dts", [0.15625, 0.3125, 0.625, 1.25, 2.5, 5.0, 10.0, 20.0, 40.0, 80.0, 160.0], "s",
          "steps of the orbit case (empty: skip the case)", kind="list", low=0.0, low_open=True),
    Param("orbit_n_orbits", 1.0, "-", "orbit horizon in periods (aligned down to orbit_record_dt)",
          low=0.0, low_open=True),
    Param("orbit_record_dt", 160.0, "s", "orbit sampling period, a whole multiple of every orbit dt",
          low=0.0, low_open=True),
    Param("free_floating_dts", [0.0125, 0.025, 0.05, 0.1, 0.2, 0.4], "s",
          "steps of the free-floating multibody case (empty: skip the case)", kind="list", low=0.0, low_open=True),
    Param("free_floating_tf", 60.0, "s", "free-floating horizon, a whole multiple of multibody_record_dt",
          low=0.0, low_open=True),
    Param("orbit_multibody_dts", [0.0125, 0.025, 0.05, 0.1, 0.2, 0.4], "s",
          "steps of the multibody-in-orbit case (empty: skip the case)", kind="list", low=0.0, low_open=True),
    Param("orbit_multibody_tf", 300.0, "s", "multibody-in-orbit horizon, a whole multiple of multibody_record_dt",
          low=0.0, low_open=True),
    Param("multibody_record_dt", 0.4, "s", "multibody sampling period, a whole multiple of every multibody dt",
          low=0.0, low_open=True),
]

_DT_PARAM = {"orbit": "orbit_dts", "freeFloating": "free_floating_dts", "orbitMultibody": "orbit_multibody_dts"}
_TF_PARAM = {"freeFloating": "free_floating_tf", "orbitMultibody": "orbit_multibody_tf"}
_MIN_DTS = 3

__all__ = [
    "NAME", "PARAMETERS", "CASES", "CASE_TITLES", "ENGINES", "CASES_DIR", "CASE_FILE", "validate_parameters",
    "fit_slope", "detect_roundoff", "folder_name", "plan", "assign_workers", "run_task", "case_of", "case_error", "execute",
    "summarize", "plot_results", "csv_text", "run",
]


# ----------------------------------------------------------------------------- parameters
def _bad(name: str, value: Any, expected: str) -> ValueError:
    return ValueError(f"parameter {name!r} = {value!r} is invalid: expected {expected}")


def _case_tf(case: str, p: dict[str, Any]) -> float:
    """Propagated horizon [s] of a case (the orbit horizon is aligned down to its sampling grid)."""
    if case == "orbit":
        return compare_orbit.horizon(compare_orbit.validate_parameters(**_orbit_params(p, p["orbit_record_dt"])))[1]
    return p[_TF_PARAM[case]]


def _orbit_params(p: dict[str, Any], dt: float) -> dict[str, Any]:
    """compare_orbit parameters of one orbit run (defaults but step, sampling and horizon)."""
    return {"dt": dt, "record_dt": p["orbit_record_dt"], "n_orbits": p["orbit_n_orbits"]}


def _check(p: dict[str, Any]) -> None:
    if p["scheduler"] is not None and not p["scheduler"].strip():
        raise _bad("scheduler", p["scheduler"], "None or a scheduler address such as 'tcp://127.0.0.1:8786'")
    for v in p["compare_workers"]:
        if not float(v).is_integer():
            raise _bad("compare_workers", p["compare_workers"], "a list of whole numbers >= 1")
    p["compare_workers"] = [int(v) for v in p["compare_workers"]]
    if not any(p[name] for name in _DT_PARAM.values()):
        raise ValueError(f"parameters {', '.join(map(repr, _DT_PARAM.values()))} are all empty: nothing to sweep")
    for case, name in _DT_PARAM.items():
        dts = p[name]
        if not dts:
            continue
        if len(dts) < _MIN_DTS:
            raise _bad(name, dts, f"an empty list (skip the case) or at least {_MIN_DTS} steps [s] for a slope fit")
        if len(set(dts)) != len(dts):
            raise _bad(name, dts, "distinct steps")
        record_name = "orbit_record_dt" if case == "orbit" else "multibody_record_dt"
        for dt in dts:
            steps_per(record_name, p[record_name], dt)
        if case == "orbit":
            period = orbit_period(MU_EARTH, orbit_elements())
            if p["orbit_n_orbits"] * period < p["orbit_record_dt"]:
                raise _bad("orbit_n_orbits", p["orbit_n_orbits"],
                           f"a horizon of at least orbit_record_dt = {p['orbit_record_dt']!r} s "
                           f"(the period is {period:.6g} s)")
        else:
            tf_name = _TF_PARAM[case]
            n = p[tf_name] / p["multibody_record_dt"]
            if round(n) < 1 or abs(n - round(n)) > 1e-9 * max(1.0, n):
                raise _bad(tf_name, p[tf_name],
                           f"a whole multiple of multibody_record_dt = {p['multibody_record_dt']!r} s")
        tf = _case_tf(case, p)
        if tf / min(dts) > MAX_SWEEP_STEPS:
            raise _bad(name, dts, f"steps giving at most {MAX_SWEEP_STEPS:.0e} RK4 steps over the {tf:g} s horizon")
        if case != "orbit" and tf / (min(dts) / p["reference_divisor"]) > MAX_SWEEP_STEPS:
            raise _bad("reference_divisor", p["reference_divisor"],
                       f"a reference of at most {MAX_SWEEP_STEPS:.0e} RK4 steps ({name} min / reference_divisor)")
    for name in _DT_PARAM.values():
        p[name] = sorted(p[name])


def validate_parameters(**params: Any) -> dict[str, Any]:
    """Defaults filled in and every value checked (``ValueError`` naming the parameter)."""
    return validate(PARAMETERS, params, _check)


# ----------------------------------------------------------------------------- fitting
def fit_slope(dt, err) -> tuple[float, float]:
    """Least squares ``log err = log C + p log dt``; returns ``(p, C)``."""
    x = np.log(np.asarray(dt, float))
    y = np.log(np.asarray(err, float))
    if x.size < 2:
        raise ValueError(f"a slope fit needs at least 2 points, got {x.size}")
    slope, intercept = np.polyfit(x, y, 1)
    return float(slope), float(math.exp(intercept))


def detect_roundoff(dt, err, factor: float = 3.0, n_start: int = 3) -> dict[str, Any]:
    """Fit the truncation slope and find where round-off takes over.

    The fit starts on the ``n_start`` largest steps and grows toward smaller steps one point
    at a time: a point joins if its error is below the previous (smaller-step) point's and
    within ``factor`` of the line fitted so far. The first point that fails, and every
    smaller step, is round-off dominated. Non-finite or non-positive errors (an unstable
    step) are left out of everything.

    Parameters
    ----------
    dt, err : array_like
        Steps and errors, any order, same length.
    factor : float
        Allowed deviation from the fitted line (> 1).
    n_start : int
        Points the fit starts with (>= 2).

    Returns
    -------
    dict
        ``fitted_slope`` (None if fewer than 2 points fit), ``fit_coefficient`` (C of
        ``err = C dt^p``), ``fit_mask`` and ``roundoff_mask`` (lists of bool in input order),
        ``roundoff_dt`` (largest round-off dominated step, None if none), ``roundoff_reason``,
        ``roundoff_floor`` (median error of the round-off points), ``best_dt``, ``best_error``.
    """
    dt = np.asarray(dt, float)
    err = np.asarray(err, float)
    if dt.shape != err.shape or dt.ndim != 1:
        raise ValueError(f"dt and err must be 1-D of the same length, got shapes {dt.shape} and {err.shape}")
    if not factor > 1.0:
        raise ValueError(f"parameter 'roundoff_factor' = {factor!r} is invalid: expected a finite number > 1")
    if n_start < 2:
        raise ValueError(f"n_start = {n_start!r} is invalid: expected >= 2")
    valid = np.isfinite(dt) & (dt > 0) & np.isfinite(err) & (err > 0)
    order = [int(i) for i in np.argsort(-dt) if valid[i]]  # largest step first
    fit: list[int] = order[:1]
    first_bad: int | None = None
    reason = None
    for pos, j in enumerate(order[1:], start=1):
        prev = fit[-1]
        if err[j] >= err[prev]:
            first_bad, reason = j, "the error stops decreasing"
            break
        if pos >= n_start:
            p, c = fit_slope(dt[fit], err[fit])
            ratio = err[j] / (c * dt[j] ** p)
            if not 1.0 / factor <= ratio <= factor:
                first_bad, reason = j, f"the error is {ratio:.3g} x the fitted line"
                break
        fit.append(j)
    roundoff = order[order.index(first_bad):] if first_bad is not None else []
    out: dict[str, Any] = {"fitted_slope": None, "fit_coefficient": None}
    if len(fit) >= 2:
        p, c = fit_slope(dt[fit], err[fit])
        out.update(fitted_slope=p, fit_coefficient=c)
    fit_mask = np.zeros(dt.size, bool)
    fit_mask[fit] = True
    ro_mask = np.zeros(dt.size, bool)
    ro_mask[roundoff] = True
    best = int(np.argmin(np.where(valid, err, np.inf))) if valid.any() else None
    out.update(
        fit_mask=fit_mask.tolist(),
        roundoff_mask=ro_mask.tolist(),
        roundoff_dt=float(dt[first_bad]) if first_bad is not None else None,
        roundoff_reason=reason,
        roundoff_floor=float(np.median(err[roundoff])) if roundoff else None,
        best_dt=float(dt[best]) if best is not None else None,
        best_error=float(err[best]) if best is not None else None,
    )
    return out


# ----------------------------------------------------------------------------- tasks
def _fmt(dt: float) -> str:
    return format(dt, ".10g")


def folder_name(case: str, engine: str, dt: float) -> str:
    """``<case>_<engine>_<dt>``, the task's folder under :data:`CASES_DIR`."""
    return f"{case}_{engine}_{_fmt(dt)}"


def plan(p: dict[str, Any], trials: int | None = None) -> list[dict[str, Any]]:
    """The tasks of a sweep (plain dicts, longest first): every ``(case, engine, dt)`` and
    the multibody references."""
    trials = p["timing_trials"] if trials is None else trials
    specs = []
    for case, name in _DT_PARAM.items():
        dts = p[name]
        if not dts:
            continue
        tf = _case_tf(case, p)
        record_dt = p["orbit_record_dt"] if case == "orbit" else p["multibody_record_dt"]
        roles = [("sweep", dt) for dt in dts]
        if case != "orbit":
            roles.append(("reference", min(dts) / p["reference_divisor"]))
        for engine in ENGINES:
            for role, dt in roles:
                n_steps = int(round(tf / dt))
                kind = "orbit" if case == "orbit" else "multibody"
                one_run = n_steps * _COST_US[(kind, engine)] * 1e-6
                timed = min(trials, max(1, math.ceil(p["timing_budget_s"] / max(one_run, 1e-9)))) if trials else 0
                runs = 1 + (timed if role == "sweep" else 0)
                spec = {
                    "case": case, "engine": engine, "role": role, "dt": float(dt), "tf": float(tf),
                    "n_steps": n_steps, "record_every": int(round(record_dt / dt)), "record_dt": float(record_dt),
                    "timing_trials": trials if role == "sweep" else 0, "timing_budget_s": p["timing_budget_s"],
                    "orbit_n_orbits": p["orbit_n_orbits"], "folder": folder_name(case, engine, dt),
                    "kernel_group": f"{kind}/{engine}", "cost_estimate_s": runs * one_run + 0.02,
                }
                specs.append(spec)
    specs.sort(key=lambda s: -s["cost_estimate_s"])
    return specs


def case_of(spec: dict[str, Any]) -> Case:
    """The case of a task: the source scenario's case (:data:`SOURCES`) at the task's step
    and sampling, on the task's grid (the scenario's parameters otherwise at their defaults)."""
    scenario, label = SOURCES[spec["case"]]
    module = registry.get(scenario).load()
    overrides = {"dt": spec["dt"], "record_dt": spec["record_dt"]}
    if "n_orbits" in {q.name for q in module.PARAMETERS}:
        overrides["n_orbits"] = spec["orbit_n_orbits"]
    case = module.cases(module.validate_parameters(**overrides))[label]
    if spec["case"] == "orbit" and case.grid.n_steps != spec["n_steps"]:
        raise RuntimeError(f"{spec['folder']}: planned {spec['n_steps']} steps, built {case.grid.n_steps}")
    return case.with_grid(n_steps=spec["n_steps"], record_every=spec["record_every"])


def _build(spec: dict[str, Any]) -> PlannedRun:
    planned = plan_run(case_of(spec), spec["engine"])
    if planned.n_steps != spec["n_steps"] or planned.record_every != spec["record_every"]:
        raise RuntimeError(f"{spec['folder']}: planned {spec['n_steps']} steps, built {planned.n_steps}")
    return planned


def run_task(spec: dict[str, Any]) -> dict[str, Any]:
    """Run one task in this process (a dask task): a one-step warm-up (JIT), the recorded
    run (samples for the error), then up to ``timing_trials`` recorders-off runs (runtime),
    stopping once ``timing_budget_s`` of propagation has been timed.

    Returns the spec with ``runtime_s`` (median of the timed runs, or the recorded run's
    propagation time when ``timing_trials`` is 0), ``runtime_trials_s``,
    ``recorded_runtime_s``, ``samples`` (arrays), ``pid``, ``host`` and ``task_wall_s``.
    """
    start = time.perf_counter()
    planned = _build(spec)
    PlannedRun(planned.engine, planned.grid.with_steps(1)).execute()  # compile / load the kernels
    rec = planned.execute()
    timed = PlannedRun(planned.engine, planned.grid.unrecorded())
    trials: list[float] = []
    while len(trials) < spec["timing_trials"] and (not trials or sum(trials) < spec["timing_budget_s"]):
        trials.append(timed.execute().runtime_s)
    samples = {"t_s": rec.t_s, "r_CN_N": rec.r_CN_N}
    if spec["case"] != "orbit":
        samples.update(sigma_BN=rec.sigma_BN, panel_theta=rec.panel_theta)
    return {
        **spec,
        "runtime_s": statistics.median(trials) if trials else rec.runtime_s,
        "runtime_trials_s": trials,
        "recorded_runtime_s": rec.runtime_s,
        "samples": samples,
        "pid": os.getpid(),
        "host": os.uname().nodename,
        "task_wall_s": time.perf_counter() - start,
    }


def case_error(res: dict[str, Any], ref: dict[str, Any] | None) -> tuple[float, dict[str, float]]:
    """``(error, components)`` of a task result against its reference (None: Kepler truth)."""
    s = res["samples"]
    if res["case"] == "orbit":
        p = compare_orbit.validate_parameters(**_orbit_params(
            {"orbit_record_dt": res["record_dt"], "orbit_n_orbits": res["orbit_n_orbits"]}, res["dt"]))
        truth = kepler_truth(p["mu"], orbit_elements(p), s["t_s"])
        pos = float(metrics.position_difference(s["r_CN_N"], truth.r_CN_N).max())
        return pos, {"com_position_m": pos}
    r = ref["samples"]
    if s["t_s"].shape != r["t_s"].shape or not np.allclose(s["t_s"], r["t_s"], rtol=0.0, atol=1e-9 * res["tf"]):
        raise RuntimeError(f"{res['folder']}: samples not on the reference grid")
    att = float(metrics.attitude_difference(s["sigma_BN"], r["sigma_BN"]).max())
    hinge = float(np.abs(s["panel_theta"] - r["panel_theta"]).max())
    pos = float(metrics.position_difference(s["r_CN_N"], r["r_CN_N"]).max())
    return max(att, hinge), {"attitude_rad": att, "hinge_rad": hinge, "com_position_m": pos}


# ----------------------------------------------------------------------------- execution
def _case_record(res: dict[str, Any], error, components) -> dict[str, Any]:
    """The small per-task JSON (no samples)."""
    out = {
        "study": NAME, "case": res["case"], "engine": res["engine"], "role": res["role"], "dt_s": res["dt"],
        "tf_s": res["tf"], "n_steps": res["n_steps"], "record_dt_s": res["record_dt"],
        "n_samples": int(res["samples"]["t_s"].size),
    }
    if error is not None:
        out["error"] = error
        out["error_unit"] = ERROR_UNITS[res["case"]]
        out["error_components"] = components
        out["reference"] = "analytic Kepler" if res["case"] == "orbit" else f"same engine, dt = {_fmt(res['ref_dt'])} s"
    for k in ("runtime_s", "runtime_trials_s", "recorded_runtime_s", "timing_trials", "task_wall_s", "pid", "host"):
        out[k] = res[k]
    return out


class _Collector:
    """Pairs task results with their references as they arrive; optionally writes each
    task's folder as soon as its error is known."""

    def __init__(self, cases_dir: Path | None):
        self.cases_dir = cases_dir
        self.results: dict[str, dict[str, Any]] = {}
        self.refs: dict[tuple[str, str], dict[str, Any]] = {}
        self.pending: dict[tuple[str, str], list[dict[str, Any]]] = {}
        self.folders: list[str] = []

    def __call__(self, res: dict[str, Any]) -> None:
        key = (res["case"], res["engine"])
        if res["role"] == "reference":
            self.refs[key] = res
            self._write(res, None, None)
            for waiting in self.pending.pop(key, []):
                self._finish(waiting)
        elif res["case"] == "orbit" or key in self.refs:
            self._finish(res)
        else:
            self.pending.setdefault(key, []).append(res)

    def _finish(self, res: dict[str, Any]) -> None:
        ref = self.refs.get((res["case"], res["engine"]))
        if ref is not None:
            res["ref_dt"] = ref["dt"]
        res["error"], res["error_components"] = case_error(res, ref)
        self.results[res["folder"]] = res
        self._write(res, res["error"], res["error_components"])

    def _write(self, res, error, components) -> None:
        self.folders.append(res["folder"])
        if self.cases_dir is not None:
            record = _case_record(res, error, components)
            atomic_write_text(self.cases_dir / res["folder"] / CASE_FILE, json_text(record))


def assign_workers(specs: list[dict[str, Any]], workers: list[str]) -> list[str]:
    """A worker for each task, each kernel group on as few processes as balance allows
    (:func:`.tasks.assign_workers`, one compile of :data:`_COMPILE_S` per group)."""
    return tasks.assign_workers(specs, workers, lambda s: s["kernel_group"], lambda s: _COMPILE_S)


def _run(specs, n_workers: int, scheduler: str | None, callback) -> dict[str, Any]:
    info = tasks.run_tasks(run_task, specs, n_workers, scheduler, callback, assign=assign_workers,
                           key_of=lambda s: f"{NAME}-{s['folder']}-{s['role']}", what="sweep")
    info["wall_time_s"] = info.pop("wall_s")
    return info


def execute(p: dict[str, Any], n_workers: int | None = None, scheduler: str | None = None,
            cases_dir: Path | None = None,
            trials: int | None = None) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """Run every task of :func:`plan`; returns ``(results by folder, run info)``.

    ``n_workers = 0`` (and no ``scheduler``) runs in this process. With ``cases_dir`` each
    task's JSON is written into its own folder as soon as its error is known.
    """
    n_workers = p["n_workers"] if n_workers is None else n_workers
    specs = plan(p, trials)
    collector = _Collector(cases_dir)
    info = _run(specs, n_workers, scheduler, collector)
    if collector.pending:
        raise RuntimeError(f"results without their reference: {sorted(collector.pending)}")
    info["task_compute_s"] = float(sum(r["task_wall_s"] for r in collector.results.values())
                                   + sum(r["task_wall_s"] for r in collector.refs.values()))
    info["median_runs_s"] = float(sum(r["runtime_s"] for r in list(collector.results.values())
                                      + list(collector.refs.values())))
    info["pids"] = sorted({r["pid"] for r in list(collector.results.values()) + list(collector.refs.values())})
    info["folders"] = collector.folders
    info["references"] = {f"{c}/{e}": {"dt_s": r["dt"], "n_steps": r["n_steps"], "runtime_s": r["runtime_s"],
                                       "folder": r["folder"]} for (c, e), r in collector.refs.items()}
    return collector.results, info


# ----------------------------------------------------------------------------- summary
def summarize(p: dict[str, Any], results: dict[str, dict[str, Any]], info: dict[str, Any]) -> dict[str, Any]:
    """Per case and engine: dt, error, runtime lists, the fit and the round-off point."""
    cases: dict[str, Any] = {}
    for case in CASES:
        rows = [r for r in results.values() if r["case"] == case]
        if not rows:
            continue
        block: dict[str, Any] = {"description": CASES[case], "error_unit": ERROR_UNITS[case], "dt_unit": "s",
                                 "runtime_unit": "s", "tf_s": rows[0]["tf"], "engines": {}}
        for engine in ENGINES:
            er = sorted((r for r in rows if r["engine"] == engine), key=lambda r: r["dt"])
            dt = [r["dt"] for r in er]
            err = [r["error"] for r in er]
            fit = detect_roundoff(dt, err, p["roundoff_factor"])
            comps = {k: [r["error_components"][k] for r in er] for k in er[0]["error_components"]}
            ref = info["references"].get(f"{case}/{engine}")
            block["engines"][engine] = {
                "dt": dt,
                "error": err,
                "runtime": [r["runtime_s"] for r in er],
                "n_steps": [r["n_steps"] for r in er],
                "fitted_slope": fit["fitted_slope"],
                "fit_coefficient": fit["fit_coefficient"],
                "fit_dt": [d for d, m in zip(dt, fit["fit_mask"]) if m],
                "roundoff_dt": fit["roundoff_dt"],
                "roundoff_reason": fit["roundoff_reason"],
                "roundoff_floor": fit["roundoff_floor"],
                "roundoff_points_dt": [d for d, m in zip(dt, fit["roundoff_mask"]) if m],
                "best_dt": fit["best_dt"],
                "best_error": fit["best_error"],
                "error_components": comps,
                "reference": ref if ref is not None else "analytic Kepler",
                "folders": [r["folder"] for r in er],
            }
        cases[case] = block
    summary = summary_header(NAME, p)
    summary["machine"] = machine_description()
    summary["cases"] = cases
    summary["fitted_slopes"] = {c: {e: b["engines"][e]["fitted_slope"] for e in ENGINES}
                                for c, b in cases.items()}
    summary["roundoff_dt"] = {c: {e: b["engines"][e]["roundoff_dt"] for e in ENGINES} for c, b in cases.items()}
    return summary


def csv_text(summary: dict[str, Any]) -> str:
    """Rows ``case, engine, dt [s], error [m or rad, see the JSON], runtime [s]``."""
    rows = []
    for case, block in summary["cases"].items():
        for engine, e in block["engines"].items():
            for dt, err, rt in zip(e["dt"], e["error"], e["runtime"]):
                rows.append([case, engine, repr(float(dt)), f"{err:.6e}", f"{rt:.6e}"])
    return write_csv_rows(["case", "engine", "dt", "error", "runtime"], rows)


# ----------------------------------------------------------------------------- figures
_STYLE = {
    "bsm": {"color": PALETTE["bsm"], "marker": "o", "ms": 9, "lw": 5, "alpha": 0.35, "ls": "-"},
    "mujoco": {"color": PALETTE["mujoco"], "marker": "s", "ms": 4, "lw": 1.0, "alpha": 1.0, "ls": "--"},
}
_SHORT = {"bsm": "BSM", "mujoco": "MuJoCo"}
CASE_TITLES = {
    "orbit": "orbit: point mass vs Kepler",
    "freeFloating": "freeFloating: multibody vs fine step",
    "orbitMultibody": "orbitMultibody: in orbit vs fine step",
}


def _axes(n: int):
    fig, axes = new_figure(ncols=n, figsize=(4.4 * n, 4.4), squeeze=False)
    return fig, list(axes[0])


def _finish_axes(ax, case: str, xlabel: str, legend_outside: bool) -> None:
    """Labels, title and the legend: in the lower right corner, which the error-against-step
    curves cannot reach (the error grows with the step), or, for the error against the
    measured cost (noisy, so no corner is safe), below the axes."""
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ERROR_LABELS[case])
    ax.set_title(CASE_TITLES[case], fontsize=10)
    if legend_outside:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    else:
        ax.legend(fontsize=7, loc="lower right")


def _curve(ax, e: dict[str, Any], x: list[float], engine: str) -> None:
    st = _STYLE[engine]
    ax.loglog(x, e["error"], ls=st["ls"], marker=st["marker"], ms=st["ms"], lw=st["lw"], alpha=st["alpha"],
              color=st["color"], label=LABELS[engine])
    idx = [i for i, d in enumerate(e["dt"]) if d in e["roundoff_points_dt"]]
    if idx:
        ax.plot([x[i] for i in idx], [e["error"][i] for i in idx], "o", mfc="none", mec="k",
                ms=13 if engine == "bsm" else 8, mew=1.0, label=f"{_SHORT[engine]}: round-off dominated")


@project_style()
def plot_results(summary: dict[str, Any]) -> dict[str, Any]:
    """Figures ``workPrecision`` (error against propagation time) and ``errorVsDt`` (log-log
    with the fitted lines and the round-off region shaded), one panel per case; the
    round-off dominated points are circled."""
    cases = summary["cases"]
    figs = {}
    fig, axes = _axes(len(cases))
    for ax, (case, block) in zip(axes, cases.items()):
        for engine, e in block["engines"].items():
            _curve(ax, e, e["runtime"], engine)
        _finish_axes(ax, case, "propagation time [s] (recorders off)", legend_outside=True)
    fig.suptitle("Work-precision: error against cost (the same RK4 drives both engines)")
    figs["workPrecision"] = fig

    fig, axes = _axes(len(cases))
    for ax, (case, block) in zip(axes, cases.items()):
        dmin = min(min(e["dt"]) for e in block["engines"].values())
        for engine, e in block["engines"].items():
            st = _STYLE[engine]
            _curve(ax, e, e["dt"], engine)
            if e["fitted_slope"] is not None:
                d = np.array([min(e["dt"]), max(e["dt"])])
                ax.loglog(d, e["fit_coefficient"] * d ** e["fitted_slope"], ":", color=st["color"], lw=1.2,
                          label=f"{_SHORT[engine]} fit ({min(e['fit_dt']):g}-{max(e['fit_dt']):g} s): "
                                f"slope {e['fitted_slope']:.2f}")
            if e["roundoff_dt"] is not None:
                ax.axvspan(dmin / 1.3, e["roundoff_dt"] * 1.15, color=st["color"], alpha=0.08, lw=0)
        _finish_axes(ax, case, "RK4 step dt [s]", legend_outside=False)
    fig.suptitle("Error against step: slope 4, until round-off takes over (shaded)")
    figs["errorVsDt"] = fig
    return figs


# ----------------------------------------------------------------------------- run
def _remove_stale_folders(cases_dir: Path, keep: set[str]) -> list[str]:
    """Remove task folders of earlier sweeps that this one did not produce (only folders
    holding nothing but a :data:`CASE_FILE`)."""
    removed = []
    if not cases_dir.is_dir():
        return removed
    for d in sorted(cases_dir.iterdir()):
        if d.is_dir() and d.name not in keep and [f.name for f in d.iterdir()] == [CASE_FILE]:
            (d / CASE_FILE).unlink()
            d.rmdir()
            removed.append(d.name)
    return removed


def run(save_json: bool = True, results_dir=None, **params: Any) -> ScenarioResult:
    """Run the sweep (and the timing-only re-runs at ``compare_workers``), fit, plot; write
    ``sweepOrbitDt.json``, ``sweepOrbitDt.csv``, the two figures and the per-task folders.

    Parameters
    ----------
    save_json : bool
        Write the files into the results folder.
    results_dir : str or Path, optional
        Overrides the ``results_dir`` parameter.
    **params
        Any of :data:`PARAMETERS` (unknown names raise ``ValueError``).
    """
    from ..io import ResultSet
    from ..paths import resolve_results_dir

    if results_dir is not None:
        params["results_dir"] = results_dir
    p = validate_parameters(**params)
    out_dir = resolve_results_dir(p["results_dir"])
    cases_dir = out_dir / CASES_DIR if save_json else None
    results, info = execute(p, cases_dir=cases_dir, scheduler=p["scheduler"])
    timings, warm, deterministic, note = tasks.compare_worker_counts(
        lambda n: execute(p, n_workers=n, scheduler=None, cases_dir=None), info, p["compare_workers"],
        p["scheduler"], lambda other: all(other[k]["error"] == r["error"] for k, r in results.items()))
    summary = summarize(p, results, info)
    summary["execution"] = {
        "mode": info["mode"], "workers": info["workers"], "scheduler": p["scheduler"], "worker_pids": info["pids"],
        "n_tasks": len(info["folders"]), "threads_per_worker": 1,
    }
    summary["wall_time_s_by_workers"] = {k: v["wall_time_s"] for k, v in timings.items()}
    summary["cluster_startup_s_by_workers"] = {k: v["startup_s"] for k, v in timings.items()}
    summary["task_compute_s_by_workers"] = {k: v["task_compute_s"] for k, v in timings.items()}
    summary["errors_identical_across_worker_counts"] = deterministic
    capacity = parallel_capacity.beside_sweep({k: v["wall_time_s"] for k, v in warm.items()},
                                              {k: v["median_runs_s"] for k, v in warm.items()})
    if capacity is not None:
        summary["wall_time_capacity"] = capacity
    if note:
        summary["wall_time_note"] = note
    summary["case_folders"] = [f"{CASES_DIR}/{f}" for f in info["folders"]]
    figures = plot_results(summary)
    text = csv_text(summary)
    result = ScenarioResult(p, {}, summary, figures, text)
    if save_json:
        rs = ResultSet(out_dir)
        rs.add_json(f"{NAME}.json", summary)
        rs.add_text(f"{NAME}.csv", text)
        for name, fig in figures.items():
            rs.add_figure(f"{NAME}_{name}.svg", fig)
        result.files = rs.commit() + [cases_dir / f / CASE_FILE for f in info["folders"]]
        _remove_stale_folders(cases_dir, set(info["folders"]))
    return result
