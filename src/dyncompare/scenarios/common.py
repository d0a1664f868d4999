"""What every scenario shares: the orbit from the parameters, the Kepler truth, the generic
``run`` (parameters -> cases -> :func:`~dyncompare.runner.run_case` -> summary, figures,
runtime table, files) and ``bench``, and the physics-check helper. A scenario module only
declares ``PARAMETERS`` and writes ``cases``, ``summarize``, ``figures`` and ``check``."""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import metrics
from ..case import Case, InitialState, step_count  # noqa: F401  (step_count re-exported)
from ..engines import Trajectory
from ..io import ResultSet, provenance
from ..orbits import MU_EARTH, ClassicalElements, KeplerOrbit, elements_to_rv
from ..paths import resolve_results_dir
from ..plotting import show_figures
from ..runner import plan, run_case
from ..timing import fit_affine_over_sizes, runtime_csv, time_interleaved

DEFAULT_ORBIT = ClassicalElements.from_degrees(7000.0e3, 0.01, 33.3, 48.2, 347.8, 85.3)


def orbit_elements(params: dict[str, Any] | None = None) -> ClassicalElements:
    """Initial classical elements of the system CoM from the scenario parameters."""
    if params is None:
        return DEFAULT_ORBIT
    return ClassicalElements.from_degrees(
        params["semi_major_axis_m"],
        params["eccentricity"],
        params["inclination_deg"],
        params["raan_deg"],
        params["arg_periapsis_deg"],
        params["true_anomaly_deg"],
    )


def initial_orbit_state(mu: float = MU_EARTH, oe0: ClassicalElements | None = None):
    """Initial system-CoM position [m] and velocity [m/s] (the default orbit, :ref:`conventions <conventions-constants>`)."""
    return elements_to_rv(mu, DEFAULT_ORBIT if oe0 is None else oe0)


def kepler_truth(mu: float, oe0: ClassicalElements, times: np.ndarray) -> Trajectory:
    """The analytic two-body truth at ``times`` [s]."""
    r, v = KeplerOrbit(mu, oe0).states(np.asarray(times, float))
    return Trajectory("kepler", np.asarray(times, float), r, v)


def kepler_errors(p: dict[str, Any], runs: dict[str, Trajectory], engines=("bsm", "mujoco")) -> dict[str, float]:
    """``{"<engine>_vs_kepler_max_m": max distance of its system CoM from the Kepler truth}``
    [m] for each engine's trajectory in ``runs``, the truth of the parameters' orbit at the
    samples of the first engine (every engine on the same grid)."""
    truth = kepler_truth(p["mu"], orbit_elements(p), runs[engines[0]].t_s)
    return {f"{e}_vs_kepler_max_m": metrics.max_difference(runs[e], truth, "position") for e in engines}


def orbit_period(mu: float, oe0: ClassicalElements) -> float:
    """``2 pi sqrt(a^3 / mu)`` [s]."""
    return 2.0 * math.pi * math.sqrt(oe0.a**3 / mu)


def orbit_initial_state(p: dict[str, Any], **attitude) -> InitialState:
    """The system CoM on the parameters' initial orbit (``attitude``: the other
    :class:`~dyncompare.case.InitialState` fields)."""
    r0, v0 = initial_orbit_state(p["mu"], orbit_elements(p))
    return InitialState(r0, v0, **attitude)


class CheckFailed(AssertionError):
    """A physics check of a scenario failed: names the check, the value and the bound."""


def require(name: str, value: float, bound: float, *, above: float | None = None) -> None:
    """Assert ``above < value < bound`` (``above`` optional) for the check ``name``.

    Raises
    ------
    CheckFailed
        ``"<name>: <value> is not below <bound>"`` (or not above ``above``).
    """
    value, bound = float(value), float(bound)
    if not value < bound:
        raise CheckFailed(f"{name}: {value!r} is not below the bound {bound!r}")
    if above is not None and not value > above:
        raise CheckFailed(f"{name}: {value!r} is not above {float(above)!r}")


def require_above(name: str, value: float, floor: float) -> None:
    """Assert ``value > floor`` for the check ``name`` (a lower bound only: :func:`require`
    with no upper bound)."""
    require(name, value, np.inf, above=floor)


def require_maxima(label: str, block: dict[str, Any], bounds: dict[str, float]) -> None:
    """Each cross-engine maximum of ``block`` (``cross_engine_<key>``) below its bound in
    ``bounds`` (``<key>`` -> bound, in the key's units); checks named
    ``"<label>: cross-engine <key>"``."""
    for key, bound in bounds.items():
        require(f"{label}: cross-engine {key}", block[f"cross_engine_{key}"], bound)


def require_true(name: str, condition: bool, detail: str = "") -> None:
    """Assert ``condition`` for the check ``name`` (``CheckFailed`` with ``detail``)."""
    if not condition:
        raise CheckFailed(f"{name}: failed{': ' + detail if detail else ''}")


def sample_count(tf: float, record_dt: float) -> int:
    """Samples of a run over ``tf`` [s] recorded every ``record_dt`` [s], t = 0 included."""
    return int(round(tf / record_dt)) + 1


def require_sample_count(n_samples: int, expected: int) -> None:
    """The ``"sample count"`` check: a run has the samples of its grid."""
    require_true("sample count", n_samples == expected, f"{n_samples} samples, expected {expected}")


def require_every_step(label: str, row: dict[str, Any], horizon_s: float) -> None:
    """A run recorded every step (``row``: its ``n_samples``, ``n_steps``, ``tf_s``) and
    reached ``horizon_s`` [s]; checks named ``"<label>: ..."``."""
    require_true(f"{label}: every step recorded", row["n_samples"] == row["n_steps"] + 1,
                 f"{row['n_samples']} samples for {row['n_steps']} steps")
    require_true(f"{label}: the run covers the window", row["tf_s"] >= horizon_s * (1 - 1e-12),
                 f"ends at {row['tf_s']!r} s, window {horizon_s!r} s")


def require_positive_costs(label: str, row: dict[str, Any]) -> None:
    """Each engine's ``<engine>_s_per_step`` of ``row`` (:func:`attach_step_costs`), when timed, is > 0."""
    for key in sorted(k for k in row if k.endswith("_s_per_step")):
        require_above(f"{label}: {key[: -len('_s_per_step')]} cost per step [s]", row[key], 0.0)


@dataclass
class ScenarioResult:
    """What a scenario run produced.

    Attributes
    ----------
    params : dict
        The validated parameters as run.
    trajectories : dict
        ``{case: {engine: Trajectory}}`` (case ``"main"`` for single-case scenarios).
    summary : dict
        The JSON summary.
    figures : dict
        Figure name -> matplotlib figure.
    runtime_csv : str or None
        The runtime table, when timing was requested.
    files : list of Path
        Files written.
    runtime_medians : dict or None
        The unrounded medians of the runtime table (``<scenario>_runtime.json`` beside the
        CSV, which rounds them to four decimals): ``{"header", "rows": [{"case", "bsm_s",
        "mujoco_s", "steps", "trials"}]}``.
    experiments : dict
        ``{case: {engine: Trajectory}}`` of the scenario's experiment cases (our engines
        only; summarized together with ``trajectories``).
    """

    params: dict
    trajectories: dict
    summary: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    runtime_csv: str | None = None
    files: list[Path] = field(default_factory=list)
    runtime_medians: dict | None = None
    experiments: dict = field(default_factory=dict)


def final_state_block(traj: Trajectory, attitude: bool) -> dict[str, Any]:
    """``final_state`` entry of a JSON summary (the state after the last step)."""
    f = traj.final if traj.final is not None else traj
    if not attitude:
        return {"t_s": float(f.t_s[-1]), "r_N_m": f.r_CN_N[-1], "v_N_mps": f.v_CN_N[-1]}
    block = {
        "t_s": float(f.t_s[-1]),
        "r_CN_N_m": f.r_CN_N[-1],
        "v_CN_N_mps": f.v_CN_N[-1],
        "sigma_BN": f.sigma_BN[-1],
        "omega_BN_B_radps": f.omega_BN_B[-1],
        "wheel_speeds_radps": f.wheel_speeds[-1],
    }
    if f.panel_theta.shape[1] > 0:
        block["panel_theta_rad"] = f.panel_theta[-1]
    return block


def final_states(runs: dict[str, Trajectory], attitude: bool = True) -> dict[str, Any]:
    """``{"bsm": block, "mujoco": block}``: the ``final_state`` entry of a summary
    (:func:`final_state_block` of each engine's run in ``runs``)."""
    return {e: final_state_block(runs[e], attitude) for e in ("bsm", "mujoco")}


def case_summary(runs: dict[str, Trajectory], quantities: tuple[str, ...] = (), attitude: bool = True,
                 **extra: Any) -> dict[str, Any]:
    """The summary block of one case run on both engines: ``n_samples`` (the BSM's), the
    cross-engine maxima of ``quantities`` (:func:`dyncompare.metrics.max_differences`), the
    ``extra`` entries, then ``final_state`` (:func:`final_states`, with ``attitude``)."""
    bsm, mj = runs["bsm"], runs["mujoco"]
    return {"n_samples": bsm.n_samples, **metrics.max_differences(bsm, mj, quantities), **extra,
            "final_state": final_states(runs, attitude)}


def summary_header(scenario: str, params: dict[str, Any]) -> dict[str, Any]:
    """First keys of every JSON summary: scenario, parameters as run, provenance."""
    shown = {k: (str(v) if k == "results_dir" else v) for k, v in params.items()}
    return {"scenario": scenario, "parameters": shown, "provenance": provenance()}


def write_results(
    name: str,
    params: dict[str, Any],
    summary: dict | None,
    figures: dict,
    runtime_csv: str | None,
    runtime_medians: dict | None = None,
) -> list[Path]:
    """Write the scenario's JSON, figures and runtime CSV (with its unrounded medians)
    together (all or nothing)."""
    rs = ResultSet(resolve_results_dir(params["results_dir"]))
    if summary is not None:
        rs.add_json(f"{name}.json", summary)
    for fig_name, fig in figures.items():
        rs.add_figure(f"{name}_{fig_name}.svg", fig)
    if runtime_csv is not None:
        rs.add_text(f"{name}_runtime.csv", runtime_csv)
    if runtime_medians is not None:
        rs.add_json(f"{name}_runtime.json", runtime_medians)
    return rs.commit()


def run_parameters(params: dict[str, Any], results_dir, save_timing: bool, validate_parameters) -> dict[str, Any]:
    """The validated parameters of a scenario ``run`` (its ``results_dir`` and
    ``save_timing`` keyword arguments folded in)."""
    if results_dir is not None:
        params["results_dir"] = results_dir
    params.setdefault("save_timing", save_timing)
    return validate_parameters(**params)


#: the engines of the runtime protocol unless a scenario times more (``module.timing_engines``)
OUR_ENGINES = {"bsm": "bsm", "mujoco": "mujoco"}


def bench_case(name: str, regime: str | None, case: Case, trials: int, engines: dict[str, str] | None = None,
               min_trial_s: float = 0.0) -> dict[str, Any]:
    """The runtime protocol on one case (the engines interleaved, recorders off): the
    ``dyncompare bench`` JSON object.

    ``engines`` (key -> runner engine, default :data:`OUR_ENGINES`) may add engines beside
    ours (Basilisk's builds of the case); each then has ``<key>_s``, and the object lists them
    in ``engines``. ``min_trial_s`` [s]: trials of at least that length
    (:func:`~dyncompare.timing.time_interleaved`), with the repeats in ``repeats``."""
    engines = dict(engines or OUR_ENGINES)
    runs = {k: plan(case, e, record=False) for k, e in engines.items()}
    report: dict[str, Any] = {}
    med = time_interleaved({k: r.execute for k, r in runs.items()}, trials, min_trial_s, report)
    out = {"scenario": name, "regime": regime, "steps": case.grid.n_steps, "trials": trials,
           "bsm_s": med["bsm"], "mujoco_s": med["mujoco"]}
    if engines != OUR_ENGINES or min_trial_s > 0.0:
        out.update({f"{k}_s": v for k, v in med.items() if k not in OUR_ENGINES})
        out.update(engines=list(engines), min_trial_s=min_trial_s, repeats=report["repeats"])
    return out


def fixed_rows(rows: dict[str, str]) -> dict[str, Any]:
    """``TIMED`` of a scenario whose runtime-table rows do not depend on the parameters:
    case label -> (parameters -> ``rows[label]``)."""
    return {label: (lambda row: lambda p: row)(row) for label, row in rows.items()}


def timed_engine_keys(timing: list[tuple[str, dict]] | None) -> list[str]:
    """The engines the runtime rows ``timing`` (of :func:`run`) timed: those :func:`bench_case`
    lists in ``engines``, else our two."""
    return list(timing[0][1].get("engines", OUR_ENGINES)) if timing else list(OUR_ENGINES)


def attach_step_costs(rows: list[dict[str, Any]], timing: list[tuple[str, dict]], size_key: str,
                      per: str) -> dict[str, dict[str, float] | None]:
    """Each summary row (one per timed case, in the order of ``timing``, the runtime rows of
    :func:`run`) gains ``<engine>_s_per_step`` [s] for every engine timed (``bsm``, ``mujoco``
    and those :func:`bench_case` lists in ``engines``); returns per engine the affine fit of that
    cost over the rows' ``size_key`` (:func:`dyncompare.timing.fit_affine_over_sizes`, slope
    ``per``; None with fewer than two sizes)."""
    engines = timed_engine_keys(timing)
    for r, (_, t) in zip(rows, timing):
        for e in engines:
            r[f"{e}_s_per_step"] = t[f"{e}_s"] / t["steps"]
    n = [r[size_key] for r in rows]
    return {e: fit_affine_over_sizes(n, [r[f"{e}_s_per_step"] for r in rows], per) for e in engines}


def timed_cases(module, p: dict[str, Any], cases: dict[str, Case]) -> list[tuple[str, str, Case]]:
    """``[(label, runtime-table row, case)]`` of a scenario's timed cases: ``module.timed(p)``
    (label -> row) and ``module.timed_case(p, label)`` where the module has them (timed cases
    that depend on the parameters, e.g. one per segment count), else ``module.TIMED`` (label
    -> row of the parameters) and ``cases[label]``."""
    if hasattr(module, "timed"):
        return [(label, row, module.timed_case(p, label)) for label, row in module.timed(p).items()]
    return [(label, row(p), cases[label]) for label, row in module.TIMED.items()]


def bench(module, regime: str | None = None, trials: int = 5, **params: Any) -> dict[str, Any]:
    """Median propagation times of both engines on one timed case of a scenario module
    (``module.TIMED``: case label -> runtime-table row; ``regime`` picks the case). A module
    whose timed cases depend on the parameters (``module.timed``) always needs ``regime``."""
    if hasattr(module, "timed"):
        p = module.validate_parameters(**params)
        labels = module.timed(p)
        if regime not in labels:
            raise ValueError(f"{module.NAME} needs --regime {' or '.join(labels)}, got {regime!r}")
        return bench_case(module.NAME, regime, module.timed_case(p, regime), trials)
    timed = module.TIMED
    if len(timed) == 1:
        if regime is not None:
            raise ValueError(f"{module.NAME} has no regimes, got --regime {regime!r}")
        label = next(iter(timed))
    elif regime in timed:
        label = regime
    else:
        raise ValueError(f"{module.NAME} needs --regime {' or '.join(timed)}, got {regime!r}")
    p = module.validate_parameters(**params)
    return bench_case(module.NAME, regime, module.cases(p)[label], trials)


def experiment_cases(module, p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The scenario's experiments (``module.experiment_cases(p, cases)``, if it has any):
    cases our engines run beyond the scenario's own (engine options, ensembles of one-ulp
    perturbations), summarized by the same ``summarize``; not cases for Basilisk's engines."""
    extra = getattr(module, "experiment_cases", None)
    return {} if extra is None else extra(p, cases)


def run(module, show_plots: bool = False, save_json: bool = False, save_timing: bool = False, results_dir=None,
        **params: Any) -> ScenarioResult:
    """Run a scenario module: parameters -> ``module.cases`` -> every case on its engines ->
    ``module.summarize`` -> ``module.figures``; with timing the runtime protocol on the
    timed cases (:func:`timed_cases`; the engines and minimum trial of ``module.timing_engines(p)``
    where the module has it, else our two engines), whose rows ``module.summarize`` receives as
    ``timing`` when it takes that keyword; the files written together (all or nothing).

    Parameters
    ----------
    module : module
        The scenario (``NAME``, ``PARAMETERS``, ``validate_parameters``, ``cases``,
        ``summarize``, ``figures``, ``TIMED``, ``TIMING_HEADER``).
    show_plots : bool
        Show the figures.
    save_json : bool
        Write the JSON summary and the figures into the results folder.
    save_timing : bool
        Also run the runtime protocol and write ``<scenario>_runtime.csv``.
    results_dir : str or Path, optional
        Overrides the ``results_dir`` parameter.
    **params
        Any of ``module.PARAMETERS`` (unknown names raise ``ValueError``).
    """
    p = run_parameters(params, results_dir, save_timing, module.validate_parameters)
    cases = module.cases(p)
    extra = experiment_cases(module, p, cases)
    trajectories = {label: run_case(case) for label, case in cases.items()}
    result = ScenarioResult(p, trajectories, experiments={label: run_case(case) for label, case in extra.items()})
    runs = {**trajectories, **result.experiments}
    timing = None
    if p["save_timing"]:
        engines, min_trial_s = (module.timing_engines(p)[:2] if hasattr(module, "timing_engines")
                                else (OUR_ENGINES, 0.0))
        timing = [(row, bench_case(module.NAME, label, case, p["timing_trials"], engines, min_trial_s))
                  for label, row, case in timed_cases(module, p, cases)]
    with_timing = {"timing": timing} if "timing" in inspect.signature(module.summarize).parameters else {}
    result.summary = {**summary_header(module.NAME, p), **module.summarize(p, {**cases, **extra}, runs, **with_timing)}
    result.figures = module.figures(p, runs, result.summary)
    return finish_run(module.NAME, result, save_json, show_plots, timing, module.TIMING_HEADER)


def entry_points(module_name: str):
    """``(run, bench)`` of the scenario module ``module_name``: :func:`run` and :func:`bench`
    bound to it (``run, bench = common.entry_points(__name__)`` in a scenario module)."""
    import sys

    def run_scenario(show_plots: bool = False, save_json: bool = False, save_timing: bool = False, results_dir=None,
                     **params: Any) -> ScenarioResult:
        return run(sys.modules[module_name], show_plots, save_json, save_timing, results_dir, **params)

    def bench_scenario(regime: str | None = None, trials: int = 5, **params: Any) -> dict[str, Any]:
        return bench(sys.modules[module_name], regime, trials, **params)

    run_scenario.__doc__ = f"Run {module_name.rsplit('.', 1)[-1]} (:func:`dyncompare.scenarios.common.run`)."
    bench_scenario.__doc__ = f"Runtime protocol on a timed case (:func:`dyncompare.scenarios.common.bench`)."
    run_scenario.__name__, bench_scenario.__name__ = "run", "bench"
    return run_scenario, bench_scenario


def finish_run(name: str, result: ScenarioResult, save_json: bool, show_plots: bool,
               timing_rows: list[tuple[str, dict]] | None = None, first_header: str = "Case") -> ScenarioResult:
    """The end of every scenario ``run``: the runtime table from ``(label, bench)`` rows, all
    files written together (JSON and figures with ``save_json``, the CSV with timing), and
    the figures shown on request."""
    p = result.params
    if timing_rows is not None:
        result.runtime_csv = runtime_csv(first_header, [(label, t["bsm_s"], t["mujoco_s"]) for label, t in timing_rows])
        result.runtime_medians = {"header": first_header, "rows": [
            {"case": label, "bsm_s": t["bsm_s"], "mujoco_s": t["mujoco_s"], "steps": t["steps"], "trials": t["trials"]}
            for label, t in timing_rows]}
    if save_json or p["save_timing"]:
        result.files = write_results(name, p, result.summary if save_json else None,
                                     result.figures if save_json else {}, result.runtime_csv, result.runtime_medians)
    if show_plots:
        show_figures(result.figures)
    return result
