"""Work-precision (Pareto) studies of the integrator family, on both engines.

One engine for scenarioCompareParetoRwPanels and scenarioCompareParetoFlexPanels
(:mod:`.pareto_rw_panels`, :mod:`.pareto_flex_panels` hold their parameters, spacecraft and
Basilisk's published figures). A study sweeps configurations :class:`Config` (a scheme of
:data:`dyncompare.integrator.SCHEMES` with a step ``dt`` or, for an adaptive pair, a macro
step and a tolerance) over one horizon ``tf``; per configuration and engine it measures

- the final hub attitude error (principal angle) [rad] and hub-origin position error
  ``|r_BN_N - r_BN_N,ref|`` [m] against the **same engine's** reference (rkf78 at the
  macro step, ``reference_tol``);
- the wall time of the propagation (runtime protocol: one warm-up of one macro step, which
  compiles, then the median of up to ``timing_trials`` runs with recorders off, fewer for a
  configuration once ``timing_budget_s`` of propagation is measured; building the engine
  is excluded), the right-hand-side evaluations, accepted and rejected steps;
- whether it diverged (a non-finite state, a :class:`~dyncompare.integrator.PropagationError`
  or any raised error) or was refused by the case's own RK4 stability check ("refused:
  beyond the stability limit"); neither is ever plotted as a result.

The reference floor is the error of rkf78 at ``floor_tol`` against the reference. The
Pareto frontier (:func:`pareto_frontier`): sort the points by (wall, error) and keep each
point whose error is strictly below every cheaper one's.

The horizon must be a whole number of steps (in Basilisk's whole nanoseconds) for every
step of the sweep, or the parameters are refused (:func:`check_horizon`, a ``ValueError``
naming ``dt``): a run never ends early, as Basilisk's does when ``tf`` is not a multiple
of its task period.

Side by side with Basilisk (``include_basilisk``, when the basilisk extra is installed):
after the sweep, Basilisk's ``spacecraft`` and ``MJScene`` are timed on the same
configurations (every Basilisk-semantics point, or Basilisk's own list with
``basilisk_configs = "basilisk_sweep"``) under the svIntegrator of the same scheme, step
and tolerance, each beside ours in one task (:func:`run_side_by_side_task`): both over
``basilisk_tf``, in alternating trials of at least ``basilisk_min_trial_s``, so that the two
wall times of a ratio are measured on the same machine at the same time. Each of our rows
gets ``basilisk_wall_s`` and ``speedup_vs_basilisk``, the summary a
``basilisk_side_by_side`` block (:func:`side_by_side`). Benchmark numbers: reported, never
asserted. That phase is left out of the harness figures, like the ``compare_workers``
re-runs.

Every (configuration, engine) is one task (:func:`run_task`) on dask.distributed workers
(a ``LocalCluster`` of ``n_workers`` threads in this process by default, whose propagations
release the GIL, see :mod:`.tasks`; an existing cluster with ``scheduler``), or in this
process with ``n_workers = 0``. Basilisk's tasks run on worker processes. A worker process
compiles (or loads) the integrator loop once per (engine, scheme, weights) group it runs;
:func:`assign_workers` keeps each group on as few workers as the balance allows.
"""

from __future__ import annotations

import importlib
import math
import os
import statistics
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable

import numpy as np

from .. import metrics, parallel_capacity
from ..case import Case
from ..engines import PlannedRun
from ..integrator import SCHEMES, scheme as tableau_of
from ..io import write_csv_rows
from ..runner import plan as plan_run
from ..scenarios.common import CheckFailed, ScenarioResult, require, require_true, summary_header
from ..scenarios.parameters import Param, validate
from ..timing import SIDE_BY_SIDE_MIN_TRIAL_S, machine_description, paired_ratios, timed_trial
from . import tasks

ENGINES = ("bsm", "mujoco")
FIXED_SCHEMES = ("euler", "rk2", "rk4")
ADAPTIVE_SCHEMES = ("rkf45", "rkf78")
#: the adaptive options a sweep point can run with: Basilisk's semantics, local
#: extrapolation (propagate the higher-order solution), one error norm per component
VARIANTS: dict[str, dict[str, Any]] = {
    "basilisk": {"error_norm": "basilisk", "extrapolate": False},
    "extrapolate": {"error_norm": "basilisk", "extrapolate": True},
    "components": {"error_norm": "components", "extrapolate": False},
}
#: formal order of the propagated solution of each fixed scheme
FORMAL_ORDER = {"euler": 1, "rk2": 2, "rk4": 4}
REFUSED_STABILITY = "refused: beyond the stability limit"
#: a point is held against a [Basilisk] figure only where its error is this many times the
#: engine's reference floor (below, the reference's own error would count)
FLOOR_MARGIN = 100.0
#: relative agreement required with a [Basilisk] figure (Basilisk's BSM), by kind of scheme
BASILISK_RTOL = {"fixed": 0.01, "adaptive": 0.10}
#: a fitted order must be this close to the formal one
ORDER_TOLERANCE = 0.2
#: rough one-off compile time [s] of a kernel group in a fresh process (task placement only)
COMPILE_S = {"euler": 2.0, "rk2": 2.5, "rk4": 3.0, "rkf45": 3.5, "rkf78": 6.0}
#: largest number of (macro) steps one configuration may take
MAX_RUN_STEPS = 20_000_000
BASILISK_SOURCE = "Basilisk series documentation"
#: accuracy levels of the "cheapest scheme" table [rad]
ACCURACY_LEVELS = tuple(10.0**-k for k in range(1, 14))

#: ``basilisk_configs``: every Basilisk-semantics point, or Basilisk's own list (:attr:`Study.basilisk_sweep`)
BASILISK_CONFIG_CHOICES = ("all", "basilisk_sweep")
#: our engine -> Basilisk's engine of the same formulation, timed beside it
BASILISK_PAIRS = {"bsm": "basilisk_bsm", "mujoco": "basilisk_mjscene"}
#: issue 14's speedup targets (ours over Basilisk's, same scheme, step and tolerance): reported, never asserted
SPEEDUP_TARGETS = {"bsm": 10.0, "mujoco": 2.5}
#: rough cost of one Basilisk derivative evaluation relative to ours (task placement only)
BASILISK_COST_FACTOR = 15.0

_FIXED_LISTS = {"euler": "euler_dts", "rk2": "rk2_dts", "rk4": "rk4_dts"}
_TOL_LISTS = {"rkf45": "rkf45_tols", "rkf78": "rkf78_tols"}


# ----------------------------------------------------------------------------- configurations
@dataclass(frozen=True)
class Config:
    """One point of a sweep.

    Attributes
    ----------
    scheme : str
        ``euler``, ``rk2``, ``rk4``, ``rkf45`` or ``rkf78``.
    dt : float
        Step of a fixed scheme, macro step (task period) of an adaptive pair [s].
    tol : float or None
        ``rel_tol = abs_tol`` of an adaptive pair; None for a fixed scheme.
    variant : str
        A key of :data:`VARIANTS` (only ``"basilisk"`` for a fixed scheme).
    """

    scheme: str
    dt: float
    tol: float | None = None
    variant: str = "basilisk"

    def __post_init__(self):
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme = {self.scheme!r} is invalid: expected one of {', '.join(SCHEMES)}")
        object.__setattr__(self, "dt", _positive("dt", self.dt, "s"))
        if self.adaptive:
            object.__setattr__(self, "tol", _positive("tol", self.tol, "-"))
        elif self.tol is not None:
            raise ValueError(f"tol = {self.tol!r} is invalid: the fixed-step scheme {self.scheme!r} takes none")
        if self.variant not in VARIANTS:
            raise ValueError(f"variant = {self.variant!r} is invalid: expected one of {', '.join(VARIANTS)}")
        if self.variant != "basilisk" and not self.adaptive:
            raise ValueError(f"variant = {self.variant!r} is invalid for the fixed-step scheme {self.scheme!r}: "
                             "expected 'basilisk'")

    @property
    def adaptive(self) -> bool:
        return tableau_of(self.scheme).adaptive

    @property
    def kind(self) -> str:
        return "adaptive" if self.adaptive else "fixed"

    @property
    def key(self) -> str:
        """``scheme|dt|tol|variant`` (a row id)."""
        return f"{self.scheme}|{self.dt!r}|{self.tol!r}|{self.variant}"

    @property
    def label(self) -> str:
        """``rk4 dt=0.1 s`` or ``rkf45 tol=1e-08`` (plus the variant when not Basilisk's)."""
        text = f"{self.scheme} tol={self.tol:g}" if self.adaptive else f"{self.scheme} dt={self.dt:g} s"
        return text if self.variant == "basilisk" else f"{text} ({self.variant})"


def _positive(name: str, value, unit: str) -> float:
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    v = float(value) if ok else math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} = {value!r} is invalid: expected a finite number > 0 [{unit}]")
    return v


def check_horizon(tf: float, dt: float, name: str = "dt") -> int:
    """Number of steps of ``dt`` in ``tf``, both in Basilisk's whole nanoseconds.

    Raises
    ------
    ValueError
        Naming ``name`` when ``dt`` is not a whole number of nanoseconds or ``tf`` is not a
        whole number of such steps (Basilisk would stop after ``floor(tf / dt)`` steps, short
        of ``tf``; this study refuses instead).
    """
    dt_ns = int(round(dt * 1e9))
    tf_ns = int(round(tf * 1e9))
    if dt_ns < 1 or abs(dt * 1e9 - dt_ns) > max(1e-3, 1e-12 * dt_ns):
        raise ValueError(f"parameter {name!r}: dt = {dt!r} s is invalid: expected a whole number of nanoseconds")
    if tf_ns % dt_ns:
        n = tf_ns // dt_ns
        raise ValueError(
            f"parameter {name!r}: dt = {dt!r} s is invalid: the horizon tf = {tf!r} s is not a whole number of steps "
            f"({tf / dt:.7g}); Basilisk would stop after {n} steps at t = {n * dt_ns * 1e-9:.9g} s. Expected a step "
            "that divides tf in whole nanoseconds")
    return tf_ns // dt_ns


# ----------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class Study:
    """What a Pareto study is made of (one per study module).

    Attributes
    ----------
    name : str
        Scenario name (file stem).
    module : str
        The study module (its ``STUDY`` is found from the workers by this name).
    parameters : list of Param
    base_case : callable
        ``base_case(p) -> Case``: the spacecraft on the reference configuration (rkf78 at
        ``adaptive_dt``, ``reference_tol``), final state recorded only.
    model_keys : tuple of str
        The parameters that change the model or the horizon: Basilisk's figures are
        compared only when all are at their defaults.
    basilisk_attitude : dict
        ``Config.key -> [Basilisk] final attitude error [rad]`` of Basilisk's BSM.
    basilisk : dict
        Basilisk's other published numbers (floor, cross-engine reference difference, ...).
    eval_cost_s : dict
        Rough cost of one right-hand-side evaluation per engine [s] (task placement only).
    adaptive_steps_scale : float
        Rough trial steps per macro step at tolerance 1 (placement only: ``scale tol^(-1/p)``).
    no_divergence : bool
        The study expects nothing to diverge or be refused (checked).
    order_checked : tuple of str
        The fixed schemes whose fitted order :func:`check` holds to the formal one (the
        others are reported).
    basilisk_sweep : tuple of str or None
        Keys of Basilisk's own configurations (None: the defaults are Basilisk's list); the
        frontier over them alone is reported beside the full one.
    notes : dict
        Extra summary entries (a callable is called with the parameters).
    """

    name: str
    module: str
    parameters: list[Param]
    base_case: Callable[[dict[str, Any]], Case]
    model_keys: tuple[str, ...]
    basilisk_attitude: dict[str, float]
    basilisk: dict[str, Any]
    eval_cost_s: dict[str, float]
    adaptive_steps_scale: float
    no_divergence: bool
    order_checked: tuple[str, ...] = FIXED_SCHEMES
    basilisk_sweep: tuple[str, ...] | None = None
    notes: dict[str, Any] = field(default_factory=dict)

    @property
    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.parameters}


def sweep_parameters(*, tf: float, euler_dts: list, rk2_dts: list, rk4_dts: list, adaptive_dt: float,
                     rkf45_tols: list, rkf78_tols: list, compare_workers: list, basilisk_configs: str = "all",
                     basilisk_tf: float | None = None) -> list[Param]:
    """The parameters every Pareto study has (defaults given by the study; ``basilisk_tf``
    None: ``tf``)."""
    return [
        Param("results_dir", "results", kind="path", doc="where the JSON, CSV and SVG files go"),
        Param("scheduler", None, kind="path",
              doc="address of a running dask scheduler (e.g. 'tcp://127.0.0.1:8786'); None starts a LocalCluster"),
        Param("n_workers", 2, "-", "LocalCluster workers (threads of this process; Basilisk's: processes); 0 runs every task in this process",
              kind="int", low=0),
        Param("compare_workers", compare_workers, "-",
              "other LocalCluster sizes the sweep is re-run at, for its wall time only", kind="list", low=1.0),
        Param("timing_trials", 5, "-", "timed runs per configuration after one warm-up; the median is reported",
              kind="int", low=1),
        Param("timing_budget_s", 1.0, "s", "stop timing a configuration once this much propagation time is measured "
              "(at least one run)", low=0.0, low_open=True),
        Param("tf", tf, "s", "horizon, a whole number of every step of the sweep", low=0.0, low_open=True),
        Param("euler_dts", euler_dts, "s", "Euler steps (empty: none)", kind="list", low=0.0, low_open=True),
        Param("rk2_dts", rk2_dts, "s", "RK2 (Heun) steps (empty: none)", kind="list", low=0.0, low_open=True),
        Param("rk4_dts", rk4_dts, "s", "RK4 steps (empty: none)", kind="list", low=0.0, low_open=True),
        Param("adaptive_dt", adaptive_dt, "s", "macro step (task period) of the adaptive pairs and the reference",
              low=0.0, low_open=True),
        Param("rkf45_tols", rkf45_tols, "-", "RKF45 tolerances, each used as rel_tol and abs_tol (empty: none)", kind="list",
              low=0.0, low_open=True),
        Param("rkf78_tols", rkf78_tols, "-", "RKF78 tolerances, each used as rel_tol and abs_tol (empty: none)", kind="list",
              low=0.0, low_open=True),
        Param("reference_tol", 1.0e-13, "-", "tolerance of each engine's reference (rkf78 at adaptive_dt)",
              low=0.0, low_open=True),
        Param("floor_tol", 1.0e-12, "-", "tolerance of the floor run (rkf78 at adaptive_dt) against the reference",
              low=0.0, low_open=True),
        Param("adaptive_variants", True, kind="bool",
              doc="also run the adaptive sweeps with local extrapolation and with one error norm per component"),
        Param("include_basilisk", True, kind="bool",
              doc="also time Basilisk's engines per configuration, side by side (same scheme, step and tolerance; "
                  "skipped, and said so, without the basilisk extra)"),
        Param("basilisk_configs", basilisk_configs, kind="str", choices=BASILISK_CONFIG_CHOICES,
              doc="the configurations Basilisk is timed on: 'all' (every Basilisk-semantics point of the sweep) or "
                  "'basilisk_sweep' (Basilisk's own list)"),
        Param("basilisk_tf", tf if basilisk_tf is None else basilisk_tf, "s",
              "horizon of the side-by-side runs, Basilisk's and ours (capped at tf; the table says when it is "
              "shorter)", low=0.0, low_open=True),
        Param("basilisk_min_trial_s", SIDE_BY_SIDE_MIN_TRIAL_S, "s",
              "shortest side-by-side trial: a shorter propagation is repeated back to back within its trial and "
              "timed as the mean (0: one propagation per trial)", low=0.0),
    ]


def _bad(name: str, value: Any, expected: str) -> ValueError:
    return ValueError(f"parameter {name!r} = {value!r} is invalid: expected {expected}")


def _check(p: dict[str, Any]) -> None:
    if p["scheduler"] is not None and not p["scheduler"].strip():
        raise _bad("scheduler", p["scheduler"], "None or a scheduler address such as 'tcp://127.0.0.1:8786'")
    if any(not float(v).is_integer() for v in p["compare_workers"]):
        raise _bad("compare_workers", p["compare_workers"], "a list of whole numbers >= 1")
    p["compare_workers"] = [int(v) for v in p["compare_workers"]]
    lists = list(_FIXED_LISTS.values()) + list(_TOL_LISTS.values())
    if not any(p[name] for name in lists):
        raise ValueError(f"parameters {', '.join(map(repr, lists))} are all empty: the sweep is empty")
    for name in lists:
        if len(set(p[name])) != len(p[name]):
            raise _bad(name, p[name], "distinct values")
    for name in _FIXED_LISTS.values():
        for dt in p[name]:
            if check_horizon(p["tf"], dt, name) > MAX_RUN_STEPS:
                raise _bad(name, p[name], f"steps giving at most {MAX_RUN_STEPS:.0e} steps over tf = {p['tf']!r} s")
    if check_horizon(p["tf"], p["adaptive_dt"], "adaptive_dt") > MAX_RUN_STEPS:
        raise _bad("adaptive_dt", p["adaptive_dt"], f"at most {MAX_RUN_STEPS:.0e} macro steps over tf")
    if not p["floor_tol"] > p["reference_tol"]:
        raise _bad("floor_tol", p["floor_tol"], f"a tolerance above reference_tol = {p['reference_tol']!r}")
    p["basilisk_tf"] = min(p["basilisk_tf"], p["tf"])
    for name in _FIXED_LISTS.values():
        p[name] = sorted(p[name], reverse=True)
    for name in _TOL_LISTS.values():
        p[name] = sorted(p[name], reverse=True)


def validate_parameters(study: Study, params: dict[str, Any],
                        extra_check: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """Defaults filled in and every value checked (``ValueError`` naming the parameter)."""

    def checks(p):
        _check(p)
        if p["include_basilisk"] and p["basilisk_tf"] != p["tf"]:
            for c in basilisk_timed_configs(study, p):
                check_horizon(p["basilisk_tf"], c.dt, "basilisk_tf")
        if extra_check is not None:
            extra_check(p)

    return validate(study.parameters, params, checks)


def configurations(p: dict[str, Any]) -> list[Config]:
    """The sweep: every fixed step, every tolerance (Basilisk's semantics), then the adaptive
    points again with each other variant when ``adaptive_variants``."""
    out = [Config(s, dt) for s, name in _FIXED_LISTS.items() for dt in p[name]]
    adaptive = [Config(s, p["adaptive_dt"], tol) for s, name in _TOL_LISTS.items() for tol in p[name]]
    out += adaptive
    if p["adaptive_variants"]:
        for variant in ("extrapolate", "components"):
            out += [Config(c.scheme, c.dt, c.tol, variant) for c in adaptive]
    return out


def basilisk_timed_configs(study: Study, p: dict[str, Any]) -> list[Config]:
    """The configurations Basilisk's engines are timed on: every point of the sweep with
    Basilisk's semantics (its engines have no other variant), or with ``basilisk_configs =
    "basilisk_sweep"`` those of Basilisk's own list (:attr:`Study.basilisk_sweep`; None:
    the study's defaults are that list)."""
    out = [c for c in configurations(p) if c.variant == "basilisk"]
    if p["basilisk_configs"] == "basilisk_sweep" and study.basilisk_sweep is not None:
        out = [c for c in out if c.key in study.basilisk_sweep]
    return out


def basilisk_available() -> str | None:
    """None when the basilisk extra is importable, else why not."""
    import importlib.util  # noqa: PLC0415

    if importlib.util.find_spec("Basilisk") is None:
        return "the basilisk extra is not installed (pip install -e .[basilisk]: PyPI bsk==2.12.1)"
    return None


def reference_config(p: dict[str, Any]) -> Config:
    return Config("rkf78", p["adaptive_dt"], p["reference_tol"])


def floor_config(p: dict[str, Any]) -> Config:
    return Config("rkf78", p["adaptive_dt"], p["floor_tol"])


def skipped(config: Config, engine: str) -> str | None:
    """Why ``config`` is not run on ``engine`` (None: it is): MuJoCo's error groups are one
    per component already, so its ``components`` variant is its Basilisk one."""
    if engine == "mujoco" and config.variant == "components":
        return "identical to the basilisk variant: MuJoCo (as MJScene) already takes one norm per component"
    return None


def case_for(study: Study, p: dict[str, Any], config: Config) -> Case:
    """The study's case on ``config``'s scheme, step and options (``ValueError`` naming
    ``dt`` for a horizon that is not a whole number of steps, or from the case's own checks,
    e.g. RK4's stability limit)."""
    from ..case import TimeGrid  # noqa: PLC0415

    check_horizon(p["tf"], config.dt, "dt")
    base = _base_case(study.module, _frozen(p))
    grid = TimeGrid.from_horizon(config.dt, p["tf"], None)
    return base.replace(integrator=config.scheme, tol=config.tol, grid=grid, **VARIANTS[config.variant])


def _frozen(p: dict[str, Any]) -> tuple:
    return tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in sorted(p.items()))


@lru_cache(maxsize=8)
def _base_case(module: str, frozen: tuple) -> Case:
    p = {k: list(v) if isinstance(v, tuple) else v for k, v in frozen}
    return study_of(module).base_case(p)


def study_of(module: str) -> Study:
    return importlib.import_module(module).STUDY


def rk4_stability_limit(study: Study, p: dict[str, Any]) -> dict[str, Any]:
    """The fastest mode's RK4 step limit of the case's own check (:mod:`dyncompare.case.cost`)."""
    from ..case.cost import modes  # noqa: PLC0415

    ms = modes(_base_case(study.module, _frozen(p)))
    if not ms:
        return {"dt_limit_s": None, "mode": None}
    m = min(ms, key=lambda m: m.dt_limit)
    return {"dt_limit_s": m.dt_limit, "mode": m.name, "period_s": m.period_s,
            "eigenvalue_per_s": [m.eigenvalue.real, m.eigenvalue.imag]}


# ----------------------------------------------------------------------------- tasks
def _estimate_evaluations(study: Study, p: dict[str, Any], config: Config) -> float:
    tab = tableau_of(config.scheme)
    n = p["tf"] / config.dt
    if not tab.adaptive:
        return tab.stages * n
    per_macro = max(1.0, study.adaptive_steps_scale * config.tol ** (-1.0 / tab.error_order))
    return tab.stages * n * per_macro


def plan(study: Study, p: dict[str, Any], trials: int | None = None) -> list[dict[str, Any]]:
    """The tasks (plain dicts, most expensive first): every configuration on every engine it
    is run on, each engine's reference, and its floor run unless the sweep has it."""
    trials = p["timing_trials"] if trials is None else trials
    roles = [("sweep", c) for c in configurations(p)]
    sweep_keys = {c.key for _, c in roles}
    roles.append(("reference", reference_config(p)))
    if floor_config(p).key not in sweep_keys:
        roles.append(("floor", floor_config(p)))
    specs = []
    for engine in ENGINES:
        for role, c in roles:
            if skipped(c, engine):
                continue
            runs = 1 + (trials if role == "sweep" else 1)
            cost = runs * _estimate_evaluations(study, p, c) * study.eval_cost_s[engine] + 0.05
            specs.append({
                "module": study.module, "params": dict(p), "engine": engine, "role": role,
                "scheme": c.scheme, "dt": c.dt, "tol": c.tol, "variant": c.variant, "key": c.key,
                "timing_trials": trials if role == "sweep" else 1, "timing_budget_s": p["timing_budget_s"],
                "group": f"{engine}/{c.scheme}/{'higher' if VARIANTS[c.variant]['extrapolate'] else 'lower'}",
                "compile_estimate_s": COMPILE_S[c.scheme], "cost_estimate_s": cost,
            })
    specs.sort(key=lambda s: -s["cost_estimate_s"])
    return specs


def plan_basilisk(study: Study, p: dict[str, Any]) -> list[dict[str, Any]]:
    """The side-by-side tasks (role ``"basilisk"``, :func:`run_side_by_side_task`): each
    configuration of :func:`basilisk_timed_configs` on Basilisk's engine of each of ours
    (:data:`BASILISK_PAIRS`) and on ours, over ``basilisk_tf``, most expensive first."""
    q = {**p, "tf": p["basilisk_tf"]}
    specs = []
    for engine, theirs in BASILISK_PAIRS.items():
        for c in basilisk_timed_configs(study, p):
            ours = _estimate_evaluations(study, q, c) * study.eval_cost_s[engine]
            trial = max(ours * BASILISK_COST_FACTOR, p["basilisk_min_trial_s"]) + max(ours, p["basilisk_min_trial_s"])
            trials = min(p["timing_trials"], max(1, math.ceil(p["timing_budget_s"] / trial)))
            specs.append({
                "module": study.module, "params": q, "engine": theirs, "ours": engine, "role": "basilisk",
                "scheme": c.scheme, "dt": c.dt, "tol": c.tol, "variant": c.variant, "key": c.key,
                "timing_trials": p["timing_trials"], "timing_budget_s": p["timing_budget_s"],
                "min_trial_s": p["basilisk_min_trial_s"],
                "group": f"{theirs}/{c.scheme}", "compile_estimate_s": COMPILE_S[c.scheme],
                "cost_estimate_s": (1 + BASILISK_COST_FACTOR) * ours + trials * trial + 0.05,
            })
    specs.sort(key=lambda s: -s["cost_estimate_s"])
    return specs


def execute_basilisk(study: Study, p: dict[str, Any]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Run every task of :func:`plan_basilisk` (on ``n_workers`` / ``scheduler`` as the
    sweep); returns ``(results, run info)``."""
    specs = plan_basilisk(study, p)
    results: list[dict[str, Any]] = []
    info = tasks.run_tasks(run_side_by_side_task, specs, p["n_workers"], p["scheduler"], results.append,
                           assign=assign_workers, key_of=lambda s: f"{study.name}-{s['engine']}-{s['key']}",
                           what="study", processes=True)
    return results, info


def _config_of(spec: dict[str, Any]) -> Config:
    return Config(spec["scheme"], spec["dt"], spec["tol"], spec["variant"])


def _is_stability_refusal(exc: ValueError) -> bool:
    return "stability limit" in str(exc)


def _case_or_refused(spec: dict[str, Any], out: dict[str, Any], start: float) -> Case | None:
    """The case of a task's spec, or None with ``out`` marked :data:`REFUSED_STABILITY` when
    the case's own RK4 stability check refuses it (any other ``ValueError`` propagates)."""
    try:
        return case_for(study_of(spec["module"]), spec["params"], _config_of(spec))
    except ValueError as exc:
        if not _is_stability_refusal(exc):
            raise
        out.update(status="refused", message=f"{REFUSED_STABILITY}: {exc}", task_wall_s=time.perf_counter() - start)
        return None


def run_task(spec: dict[str, Any]) -> dict[str, Any]:
    """One configuration on one engine, in this process (a dask task).

    The case is built (a refusal by the case's RK4 stability check is reported as
    :data:`REFUSED_STABILITY`; any other ``ValueError`` propagates), the engine built
    (excluded from the wall time), a warm-up of one macro step run (compiles the loop),
    then up to ``timing_trials`` runs with recorders off, stopping once ``timing_budget_s``
    of propagation is measured (at least one run); the first gives the final state, all
    must give the same. A non-finite state or any error raised while propagating is a
    divergence.

    Returns
    -------
    dict
        The spec plus ``status`` (``ok``, ``diverged``, ``refused``), ``message``,
        ``sigma_BN`` and ``r_BN_N`` (final, lists), ``wall_s`` (median) and
        ``wall_trials_s`` (each less its wait for the GIL after the compiled loop returned,
        ``return_wait_trials_s``: :mod:`dyncompare.integrator.clock`), ``warmup_s``,
        ``build_s``, ``rhs_evaluations``, ``accepted``, ``rejected``, ``trials_identical``, ``pid``, ``worker`` (:func:`.tasks.worker_id`),
        ``task_wall_s``, and the CPU time of this task's thread during the warm-up and
        during the timed runs, ``warmup_cpu_s`` and ``runs_cpu_s`` (below the wall times
        when the worker waited for a core).
    """
    start = time.perf_counter()
    out: dict[str, Any] = {k: v for k, v in spec.items() if k != "params"}
    out.update(pid=os.getpid(), worker=tasks.worker_id(), host=os.uname().nodename, status="ok", message=None, wall_s=None,
               wall_trials_s=[], return_wait_trials_s=[], warmup_s=0.0, warmup_cpu_s=0.0, runs_cpu_s=0.0, build_s=0.0, sigma_BN=None, r_BN_N=None, rhs_evaluations=None,
               accepted=None, rejected=None, trials_identical=None)
    config = _config_of(spec)
    case = _case_or_refused(spec, out, start)
    if case is None:
        return out
    planned = plan_run(case, spec["engine"])
    out["build_s"] = time.perf_counter() - start
    trajectories = []
    try:
        t0, c0 = time.perf_counter(), time.thread_time()
        PlannedRun(planned.engine, planned.grid.with_steps(1)).execute()
        out["warmup_s"], out["warmup_cpu_s"] = time.perf_counter() - t0, time.thread_time() - c0
        c0 = time.thread_time()
        while len(trajectories) < spec["timing_trials"] and (
                not trajectories or sum(t.runtime_s for t in trajectories) < spec.get("timing_budget_s", math.inf)):
            trajectories.append(planned.execute())
        out["runs_cpu_s"] = time.thread_time() - c0
    except Exception as exc:  # noqa: BLE001 - every raised error of a propagation is a divergence
        out.update(status="diverged", message=f"{type(exc).__name__}: {exc}", task_wall_s=time.perf_counter() - start)
        return out
    final = [(tr.final.sigma_BN[0], tr.final.extras["r_BN_N"][0]) for tr in trajectories]
    sigma, r = final[0]
    if not (np.all(np.isfinite(sigma)) and np.all(np.isfinite(r))):
        out.update(status="diverged", message="non-finite final state", task_wall_s=time.perf_counter() - start)
        return out
    walls = [tr.runtime_s for tr in trajectories]
    evaluations, accepted, rejected = work_counts(trajectories[0], planned.n_steps, config.scheme)
    out.update(
        sigma_BN=[float(v) for v in sigma], r_BN_N=[float(v) for v in r], wall_s=statistics.median(walls),
        wall_trials_s=walls, return_wait_trials_s=[float(tr.extras.get("return_wait_s", 0.0)) for tr in trajectories],
        rhs_evaluations=evaluations, accepted=accepted, rejected=rejected,
        trials_identical=all(np.array_equal(s, sigma) and np.array_equal(q, r) for s, q in final),
        task_wall_s=time.perf_counter() - start,
    )
    return out


def work_counts(trajectory, n_steps: int, scheme: str) -> tuple[int | None, int | None, int | None]:
    """``(rhs evaluations, accepted steps, rejected steps)`` of one run of ``n_steps`` (macro)
    steps under ``scheme``: an adaptive loop's own counts, stages x steps for a fixed scheme,
    and ``None`` thrice for an adaptive run without counts (Basilisk's adaptive integrators
    expose none)."""
    counts = trajectory.extras.get("step_counts")
    if counts is not None:
        return counts.rhs_evaluations, counts.accepted, counts.rejected
    tableau = tableau_of(scheme)
    if tableau.adaptive:
        return None, None, None
    return tableau.stages * n_steps, n_steps, 0


#: the two sides of a side-by-side task: Basilisk's engine (the spec's ``engine``) and ours (its ``ours``)
SIDES = ("theirs", "ours")
#: the prefix of each side's keys in a side-by-side result
SIDE_PREFIX = {"theirs": "", "ours": "ours_"}


def run_side_by_side_task(spec: dict[str, Any]) -> dict[str, Any]:
    """One configuration on Basilisk's engine and on ours, timed interleaved in this process
    (a dask task of :func:`execute_basilisk`).

    The case is built over the spec's horizon (``basilisk_tf``), both engines built (excluded
    from the wall times) and warmed up on one macro step; then trials alternate, Basilisk's
    then ours, each a :func:`dyncompare.timing.timed_trial` of at least ``min_trial_s``, up
    to ``timing_trials`` of them and no more once Basilisk's trials hold ``timing_budget_s``
    of propagation. Timed minutes apart, our 5 ms run and Basilisk's 100 ms one would see a
    machine whose speed drifts by up to 1.8x; timed in alternation, with trials of
    comparable length, the two sides of a ratio see the same machine. Every run of a side
    must give the same final state. A refusal by the case's stability check is
    :data:`REFUSED_STABILITY`; a raised error or a non-finite final state of either side, a
    divergence.

    Returns
    -------
    dict
        The spec plus ``status``, ``message``, ``pid``, ``worker``, ``build_s``,
        ``task_wall_s``, and for Basilisk's side ``wall_s`` (median of the trial means),
        ``wall_trials_s``, ``repeats`` (runs per trial), ``sigma_BN``, ``trials_identical``, and
        the same for ours prefixed ``ours_``; ``rhs_evaluations`` and ``trial_steps`` of our run
        over the horizon (Basilisk's take the same steps: the validation asserts the same
        accepted-step sequence, and its adaptive integrators expose no counts).
    """
    start = time.perf_counter()
    out: dict[str, Any] = {k: v for k, v in spec.items() if k != "params"}
    out.update(pid=os.getpid(), worker=tasks.worker_id(), status="ok", message=None, build_s=0.0,
               rhs_evaluations=None, trial_steps=None)
    for prefix in SIDE_PREFIX.values():
        out.update({f"{prefix}wall_s": None, f"{prefix}wall_trials_s": [], f"{prefix}repeats": [],
                    f"{prefix}sigma_BN": None, f"{prefix}trials_identical": None})
    case = _case_or_refused(spec, out, start)
    if case is None:
        return out
    planned = {"theirs": plan_run(case, spec["engine"]), "ours": plan_run(case, spec["ours"])}
    out["build_s"] = time.perf_counter() - start
    means: dict[str, list[float]] = {side: [] for side in SIDES}
    finals: dict[str, list[np.ndarray]] = {side: [] for side in SIDES}
    counted = None
    side = SIDES[0]
    try:
        for side in SIDES:
            PlannedRun(planned[side].engine, planned[side].grid.with_steps(1)).execute()
        while len(means["theirs"]) < spec["timing_trials"] and (
                not means["theirs"] or sum(m * k for m, k in zip(means["theirs"], out["repeats"]))
                < spec["timing_budget_s"]):
            for side in SIDES:
                mean, runs = timed_trial(planned[side].execute, spec["min_trial_s"])
                means[side].append(mean)
                out[SIDE_PREFIX[side] + "repeats"].append(len(runs))
                finals[side] += [np.asarray(tr.final.sigma_BN[0]) for tr in runs]
                if side == "ours" and counted is None:
                    counted = runs[0]
    except Exception as exc:  # noqa: BLE001 - every raised error of a propagation is a divergence
        out.update(status="diverged", message=f"{side}: {type(exc).__name__}: {exc}",
                   task_wall_s=time.perf_counter() - start)
        return out
    for side in SIDES:
        prefix = SIDE_PREFIX[side]
        sigma = finals[side][0]
        if not np.all(np.isfinite(sigma)):
            out.update(status="diverged", message=f"{side}: non-finite final state")
        out.update({f"{prefix}wall_s": statistics.median(means[side]), f"{prefix}wall_trials_s": means[side],
                    f"{prefix}sigma_BN": [float(v) for v in sigma],
                    f"{prefix}trials_identical": all(np.array_equal(f, sigma) for f in finals[side])})
    if counted is not None:
        evaluations, accepted, rejected = work_counts(counted, planned["ours"].n_steps, spec["scheme"])
        out["rhs_evaluations"], out["trial_steps"] = evaluations, accepted + rejected
    out["task_wall_s"] = time.perf_counter() - start
    return out


# ----------------------------------------------------------------------------- execution
def assign_workers(specs: list[dict[str, Any]], workers: list[str]) -> list[str]:
    """A worker for each task, each (engine, scheme, weights) group on as few processes as
    balance allows (:func:`.tasks.assign_workers`, the group's compile estimate)."""
    return tasks.assign_workers(specs, workers, lambda s: s["group"], lambda s: s["compile_estimate_s"])


def execute(study: Study, p: dict[str, Any], n_workers: int | None = None,
            scheduler: str | None = None) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Run every task of :func:`plan`; returns ``(results, run info)`` (``n_workers = 0``
    and no ``scheduler``: in this process)."""
    n_workers = p["n_workers"] if n_workers is None else n_workers
    specs = plan(study, p)
    results: list[dict[str, Any]] = []
    info = tasks.run_tasks(run_task, specs, n_workers, scheduler, results.append, assign=assign_workers,
                           key_of=lambda s: f"{study.name}-{s['engine']}-{s['role']}-{s['key']}", what="study")
    info["sweep_wall_s"] = info.pop("wall_s")
    info.update(_cost_breakdown(results))
    return results, info


def _cost_breakdown(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Compile (warm-ups), build, propagation and task overhead, summed and per worker; the
    CPU time of compile and propagation beside their wall time (a worker that waits for a
    core shows a CPU time below its wall time)."""
    per: dict[int, dict[str, float]] = {}
    for r in results:
        w = per.setdefault(r["worker"], {"compile_s": 0.0, "compile_cpu_s": 0.0, "build_s": 0.0, "runs_s": 0.0,
                                      "runs_cpu_s": 0.0, "task_s": 0.0, "return_wait_s": 0.0, "tasks": 0})
        w["compile_s"] += r["warmup_s"]
        w["compile_cpu_s"] += r["warmup_cpu_s"]
        w["runs_cpu_s"] += r["runs_cpu_s"]
        w["build_s"] += r["build_s"]
        w["runs_s"] += sum(r["wall_trials_s"])
        w["return_wait_s"] += sum(r["return_wait_trials_s"])
        w["task_s"] += r["task_wall_s"]
        w["tasks"] += 1
    total = {k: float(sum(w[k] for w in per.values()))
             for k in ("compile_s", "compile_cpu_s", "build_s", "runs_s", "runs_cpu_s", "task_s", "return_wait_s")}
    sweep_runs = float(sum(sum(r["wall_trials_s"]) for r in results if r["role"] == "sweep"))
    median_runs = float(sum(r["wall_s"] for r in results if r["wall_s"] is not None))
    return {**total, "sweep_runs_s": sweep_runs, "median_runs_s": median_runs, "per_worker": {str(k): v for k, v in sorted(per.items())},
            "ideal_wall_s": float(max((w["compile_s"] + w["runs_s"] for w in per.values()), default=0.0))}


# ----------------------------------------------------------------------------- analysis
def pareto_frontier(points: list[dict[str, Any]], error_key: str, cost_key: str = "wall_s") -> list[dict[str, Any]]:
    """The non-dominated points: sort by ``(cost, error)`` and keep each point whose error is
    strictly below every cheaper one's (so a point of equal cost and larger or equal error
    is dropped). Returns them in order of increasing cost.

    Raises
    ------
    ValueError
        If a point's cost or error is missing or not finite (divergences are not points).
    """
    for pt in points:
        for k in (cost_key, error_key):
            v = pt.get(k)
            if v is None or not math.isfinite(v):
                raise ValueError(f"{k} = {v!r} of point {pt.get('key', pt)!r} is invalid: expected a finite number")
    best = math.inf
    out = []
    for pt in sorted(points, key=lambda r: (r[cost_key], r[error_key])):
        if pt[error_key] < best:
            out.append(pt)
            best = pt[error_key]
    return out


def _lstsq_order(dt, err) -> tuple[float, float]:
    slope, intercept = np.polyfit(np.log(dt), np.log(err), 1)
    return float(slope), float(math.exp(intercept))


def fit_order(dt, err, floor: float, n_fit: int = 3) -> dict[str, Any]:
    """Order of a fixed scheme from its errors: least squares of ``log err`` on ``log dt``.

    Only errors above ``FLOOR_MARGIN * floor`` count. ``order`` is fitted on the ``n_fit``
    smallest such steps (the asymptotic regime: at larger steps the higher-order terms of
    the error, and near a stability wall the instability, bend the line); ``local_orders``
    are the slopes between consecutive counted steps; ``order_all_points`` fits every
    finite error, as Basilisk fits its sweep.

    Returns
    -------
    dict
        ``order``, ``coefficient`` (``err = C dt^order``), ``fit_dt``, ``local_orders``
        (``[dt_small, dt_large, slope]``), ``order_all_points``, ``n_points``; orders are
        None with fewer than 2 points.
    """
    dt = np.asarray(dt, float)
    err = np.asarray(err, float)
    ok = np.isfinite(err) & (err > FLOOR_MARGIN * floor)
    order = [int(i) for i in np.argsort(dt) if ok[i]]
    out: dict[str, Any] = {"order": None, "coefficient": None, "fit_dt": [], "local_orders": [],
                           "order_all_points": None, "n_points": len(order)}
    if len(order) < 2:
        return out
    fit = order[:n_fit]
    p, c = _lstsq_order(dt[fit], err[fit])
    every = np.isfinite(err) & (err > 0)
    out.update(order=p, coefficient=c, fit_dt=[float(dt[i]) for i in fit],
               order_all_points=_lstsq_order(dt[every], err[every])[0],
               local_orders=[[float(dt[i]), float(dt[j]), float(math.log(err[j] / err[i]) / math.log(dt[j] / dt[i]))]
                             for i, j in zip(order[:-1], order[1:])])
    return out


def _row(res: dict[str, Any], ref: dict[str, Any] | None) -> dict[str, Any]:
    """The JSON row of one task result (errors against ``ref``, the same engine's reference)."""
    row = {
        "key": res["key"], "scheme": res["scheme"], "kind": "adaptive" if res["tol"] is not None else "fixed",
        "dt_s": res["dt"], "tol": res["tol"], "variant": res["variant"], "engine": res["engine"],
        "status": res["status"], "diverged": res["status"] == "diverged", "refused": res["status"] == "refused",
        "message": res["message"], "attitude_error_rad": None, "position_error_m": None, "wall_s": res["wall_s"],
        "wall_trials_s": res["wall_trials_s"], "rhs_evaluations": res["rhs_evaluations"],
        "accepted_steps": res["accepted"], "rejected_steps": res["rejected"],
        "trials_identical": res["trials_identical"], "warmup_s": res["warmup_s"],
        "warmup_cpu_s": res["warmup_cpu_s"], "build_s": res["build_s"],
        "worker_pid": res["pid"], "worker": res["worker"],
    }
    if res["status"] == "ok" and ref is not None and ref["status"] == "ok":
        row["attitude_error_rad"] = float(metrics.attitude_difference(np.array(res["sigma_BN"]),
                                                                      np.array(ref["sigma_BN"]))[0])
        row["position_error_m"] = float(np.linalg.norm(np.array(res["r_BN_N"]) - np.array(ref["r_BN_N"])))
    return row


def _ok(rows, engine=None, variant="basilisk"):
    return [r for r in rows if r["status"] == "ok" and r["attitude_error_rad"] is not None
            and (engine is None or r["engine"] == engine) and (variant is None or r["variant"] == variant)]


def _frontier_block(rows: list[dict[str, Any]], error_key: str, cost_key: str = "wall_s") -> dict[str, Any]:
    front = pareto_frontier(rows, error_key, cost_key)
    return {"cost": cost_key, "keys": [r["key"] for r in front],
            "points": [{k: r[k] for k in ("scheme", "dt_s", "tol", "wall_s", error_key, "rhs_evaluations")}
                       for r in front],
            "schemes": sorted({r["scheme"] for r in front}),
            "adaptive_only": all(r["kind"] == "adaptive" for r in front)}


def cheapest_at(rows: list[dict[str, Any]], levels=ACCURACY_LEVELS, error_key: str = "attitude_error_rad"):
    """For each accuracy level: the cheapest point (least wall time) with an error at or
    below it, or None where no point reaches it."""
    out = []
    for level in levels:
        good = [r for r in rows if r[error_key] <= level]
        best = min(good, key=lambda r: r["wall_s"]) if good else None
        out.append({"level": level, **({k: best[k] for k in ("scheme", "dt_s", "tol", "wall_s", error_key,
                                                                 "rhs_evaluations")} if best else {"scheme": None})})
    return out


def _variant_shift(rows: list[dict[str, Any]], engine: str) -> list[dict[str, Any]]:
    """Per adaptive point: error and evaluations of each variant, and their ratios to Basilisk's."""
    by = {(r["scheme"], r["tol"], r["variant"]): r for r in rows if r["engine"] == engine and r["kind"] == "adaptive"}
    out = []
    for (s, tol, v), base in sorted(by.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        if v != "basilisk":
            continue
        entry = {"scheme": s, "tol": tol}
        for variant in VARIANTS:
            r = by.get((s, tol, variant))
            if r is None:
                entry[variant] = None
                continue
            entry[variant] = {"status": r["status"], "attitude_error_rad": r["attitude_error_rad"],
                              "position_error_m": r["position_error_m"], "rhs_evaluations": r["rhs_evaluations"],
                              "rejected_steps": r["rejected_steps"], "wall_s": r["wall_s"]}
            if variant != "basilisk" and r["status"] == "ok" and base["status"] == "ok" and base["attitude_error_rad"]:
                entry[variant]["error_ratio"] = r["attitude_error_rad"] / base["attitude_error_rad"]
                entry[variant]["evaluations_ratio"] = r["rhs_evaluations"] / base["rhs_evaluations"]
        out.append(entry)
    return out


def at_defaults(study: Study, p: dict[str, Any]) -> bool:
    """Whether the model and the horizon are Basilisk's (its figures then apply)."""
    d = study.defaults
    return all(p[k] == d[k] for k in study.model_keys) and p["adaptive_dt"] == d["adaptive_dt"] \
        and p["reference_tol"] == d["reference_tol"]


def basilisk_comparison(study: Study, p: dict[str, Any], rows: list[dict[str, Any]],
                        floors: dict[str, float]) -> list[dict[str, Any]]:
    """Our error beside each [Basilisk] figure of :attr:`Study.basilisk_attitude` whose
    configuration is in the sweep. ``compared`` (held to :data:`BASILISK_RTOL`) for the
    BSM where the model is Basilisk's and the error is above ``FLOOR_MARGIN`` x the floor;
    the MuJoCo rows are shown beside the same (BSM) figures, not held to them."""
    table = []
    same_model = at_defaults(study, p)
    by_key = {(r["key"], r["engine"]): r for r in rows}
    for key, value in study.basilisk_attitude.items():
        for engine in ENGINES:
            r = by_key.get((key, engine))
            if r is None:
                continue
            ours = r["attitude_error_rad"]
            entry = {"key": key, "scheme": r["scheme"], "dt_s": r["dt_s"], "tol": r["tol"], "engine": engine,
                     "ours_rad": ours, "basilisk_rad": value, "source": BASILISK_SOURCE,
                     "relative_difference": None if ours is None else ours / value - 1.0,
                     "tolerance": BASILISK_RTOL[r["kind"]], "compared": False, "within": None}
            if ours is None:
                entry["reason"] = f"not measured ({r['status']})"
            elif not same_model:
                entry["reason"] = "model or horizon differ from Basilisk's"
            elif ours <= FLOOR_MARGIN * floors[engine]:
                entry["reason"] = f"error within {FLOOR_MARGIN:g} x the reference floor"
            elif engine != "bsm":
                entry["reason"] = "Basilisk's figure is its BSM's (MJScene stated only relative to it)"
            else:
                entry.update(compared=True, reason="compared",
                             within=abs(ours / value - 1.0) <= BASILISK_RTOL[r["kind"]])
            table.append(entry)
    return table


def summarize(study: Study, p: dict[str, Any], results: list[dict[str, Any]], info: dict[str, Any]) -> dict[str, Any]:
    """Rows, floors, frontiers, fitted orders, cheapest schemes, variant shifts, the
    comparison with Basilisk's figures, divergences and refusals."""
    refs = {r["engine"]: r for r in results if r["role"] == "reference"}
    for engine, ref in refs.items():
        if ref["status"] != "ok":
            raise RuntimeError(f"{study.name}: the {engine} reference ({ref['key']}) did not run: {ref['message']}")
    rows = [_row(r, refs.get(r["engine"])) for r in results if r["role"] != "reference"]
    order = {c.key: i for i, c in enumerate(configurations(p) + [floor_config(p)])}
    rows.sort(key=lambda r: (ENGINES.index(r["engine"]), order.get(r["key"], len(order))))
    floor_key = floor_config(p).key
    for r in rows:
        if r["key"] == floor_key and r["attitude_error_rad"] is None:
            raise RuntimeError(f"{study.name}: the {r['engine']} floor run ({floor_key}) did not run: {r['message']}")
    floors = {r["engine"]: r["attitude_error_rad"] for r in rows if r["key"] == floor_key}
    pos_floors = {r["engine"]: r["position_error_m"] for r in rows if r["key"] == floor_key}
    sweep_rows = [r for r in rows if not (r["key"] == floor_key and r["key"] not in {c.key for c in configurations(p)})]
    engines: dict[str, Any] = {}
    for engine in ENGINES:
        main = _ok(sweep_rows, engine)
        keys = study.basilisk_sweep
        theirs = [r for r in main if keys is None or r["key"] in keys] if at_defaults(study, p) else []
        fits = {}
        for s in FIXED_SCHEMES:
            pts = [r for r in main if r["scheme"] == s]
            if pts:
                fits[s] = fit_order([r["dt_s"] for r in pts], [r["attitude_error_rad"] for r in pts], floors[engine])
                fits[s]["formal_order"] = FORMAL_ORDER[s]
        engines[engine] = {
            "reference": {"scheme": "rkf78", "dt_s": p["adaptive_dt"], "tol": p["reference_tol"],
                          "rhs_evaluations": refs[engine]["rhs_evaluations"], "wall_s": refs[engine]["wall_s"]},
            "reference_floor_attitude_rad": floors[engine],
            "reference_floor_position_m": pos_floors[engine],
            "floor_margin": FLOOR_MARGIN,
            "frontier_attitude": _frontier_block(main, "attitude_error_rad") if main else None,
            "frontier_position": _frontier_block(main, "position_error_m") if main else None,
            "frontier_attitude_by_evaluations": _frontier_block(main, "attitude_error_rad", "rhs_evaluations")
            if main else None,
            "frontier_attitude_basilisk_sweep": _frontier_block(theirs, "attitude_error_rad") if theirs else None,
            "cheapest_at_accuracy": cheapest_at(main),
            "fitted_orders": fits,
            "variant_shift": _variant_shift(sweep_rows, engine),
            "sweep_wall_s": float(sum(r["wall_s"] for r in _ok(sweep_rows, engine, None))),
        }
    bad = [r for r in sweep_rows if r["status"] != "ok"]
    cross = float(metrics.attitude_difference(np.array(refs["bsm"]["sigma_BN"]), np.array(refs["mujoco"]["sigma_BN"]))[0])
    summary = summary_header(study.name, p)
    summary.update({
        "machine": machine_description(),
        "tf_s": p["tf"],
        "error_definitions": {
            "attitude_error_rad": "principal angle between the final hub attitudes of the point and of the same "
                                  "engine's reference",
            "position_error_m": "|r_BN_N - r_BN_N,ref| of the hub origin at tf, same engine (both engines start the "
                                "system CoM at rest at the origin)",
            "wall_s": "median propagation time of timing_trials recorders-off runs after one warm-up; build excluded",
            "frontier": "sort by (wall, error); keep each point whose error is strictly below every cheaper one's",
        },
        "reference": {"scheme": "rkf78", "dt_s": p["adaptive_dt"], "tol": p["reference_tol"]},
        "floor_run": {"scheme": "rkf78", "dt_s": p["adaptive_dt"], "tol": p["floor_tol"]},
        "references_cross_engine_attitude_rad": cross,
        "rk4_stability_limit": rk4_stability_limit(study, p),
        "orders_checked": list(study.order_checked),
        "engines": engines,
        "rows": rows,
        "diverged": [{k: r[k] for k in ("key", "engine", "message")} for r in bad if r["diverged"]],
        "refused": [{k: r[k] for k in ("key", "engine", "message")} for r in bad if r["refused"]],
        "skipped": [{"key": c.key, "engine": e, "reason": skipped(c, e)} for c in configurations(p) for e in ENGINES
                    if skipped(c, e)],
        "basilisk_comparison": basilisk_comparison(study, p, rows, floors),
        "basilisk": study.basilisk,
        "execution": {k: info[k] for k in ("mode", "workers", "startup_s", "sweep_wall_s")},
    })
    summary.update({k: v(p) if callable(v) else v for k, v in study.notes.items()})
    return summary


# ----------------------------------------------------------------------------- side by side with Basilisk
def side_by_side(study: Study, p: dict[str, Any], rows: list[dict[str, Any]], results: list[dict[str, Any]] | None,
                 info: dict[str, Any] | None, reason: str | None) -> dict[str, Any]:
    """Our wall time beside Basilisk's per configuration, both from the interleaved trials of
    :func:`run_side_by_side_task` (``results`` of :func:`execute_basilisk`, None when not
    run, with ``reason``) over ``basilisk_tf``, and the speedup ``basilisk / ours`` against
    :data:`SPEEDUP_TARGETS`. Benchmark numbers: reported, never asserted. Adds
    ``basilisk_engine``, ``basilisk_wall_s`` (per ``tf``: scaled by ``tf / basilisk_tf`` when
    that is shorter) and ``speedup_vs_basilisk`` to each of our ``rows`` (None where
    Basilisk was not timed); ``speedup_trials`` is the speedup within each pass of the
    alternating trials (:func:`~dyncompare.timing.paired_ratios`), and the per-engine counts
    say how many configurations met the target on every pass and on none.
    ``final_attitude_difference_rad`` is the principal angle between
    Basilisk's and our final attitude of the configuration after ``basilisk_tf`` (the
    validation of the builders, at each point of the sweep); ``ours_sweep_wall_s`` our
    sweep's own wall time of the point (over ``tf``, timed beside the other worker's
    propagations)."""
    for r in rows:
        r.update(basilisk_engine=None, basilisk_wall_s=None, speedup_vs_basilisk=None)
    scale = p["tf"] / p["basilisk_tf"]
    block: dict[str, Any] = {
        "included": results is not None, "reason": reason, "configs": p["basilisk_configs"],
        "horizon_s": p["basilisk_tf"], "tf_s": p["tf"], "scaled_to_tf": scale != 1.0, "scale": scale,
        "targets": dict(SPEEDUP_TARGETS),
        "min_trial_s": p["basilisk_min_trial_s"],
        "definition": "speedup = Basilisk's wall time / ours, same configuration (scheme, step or macro step, "
                      "tolerance) over the same horizon basilisk_tf, timed in one process in alternating trials "
                      "(Basilisk's, ours, Basilisk's, ...; each trial at least basilisk_min_trial_s of runs back to "
                      "back, timed as their mean) after one warm-up of one macro step each: the median of up to "
                      "timing_trials trials per side, fewer once Basilisk's hold timing_budget_s; recorders off, "
                      "builds excluded. *_wall_measured_s: over basilisk_tf; ours_wall_s, basilisk_wall_s (also on our "
                      "rows): per tf, multiplied by tf / basilisk_tf when that is shorter. Benchmark numbers of a "
                      "shared machine: reported, never asserted",
        "rows": [], "per_engine": {}, "execution": None,
    }
    if results is None:
        return block
    by_key = {(r["key"], r["engine"]): r for r in rows}
    order = {c.key: i for i, c in enumerate(configurations(p))}
    for res in sorted(results, key=lambda r: (ENGINES.index(r["ours"]), order.get(r["key"], len(order)))):
        ours = by_key.get((res["key"], res["ours"]))
        timed = res["status"] == "ok" and res["wall_s"] is not None and bool(res["ours_wall_s"])
        entry = {"key": res["key"], "scheme": res["scheme"], "dt_s": res["dt"], "tol": res["tol"],
                 "engine": res["ours"], "basilisk_engine": res["engine"], "status": res["status"],
                 "message": res["message"], "basilisk_wall_measured_s": res["wall_s"],
                 "basilisk_wall_trials_s": res["wall_trials_s"], "basilisk_repeats": res["repeats"],
                 "basilisk_wall_s": None if res["wall_s"] is None else res["wall_s"] * scale,
                 "ours_wall_measured_s": res["ours_wall_s"], "ours_wall_trials_s": res["ours_wall_trials_s"],
                 "ours_repeats": res["ours_repeats"],
                 "ours_wall_s": None if res["ours_wall_s"] is None else res["ours_wall_s"] * scale,
                 "ours_sweep_wall_s": None if ours is None else ours["wall_s"],
                 "trials_identical": res["trials_identical"] and res["ours_trials_identical"],
                 "speedup": res["wall_s"] / res["ours_wall_s"] if timed else None,
                 "speedup_trials": (paired_ratios(res["wall_trials_s"], res["ours_wall_trials_s"])
                                    if timed and len(res["wall_trials_s"]) == len(res["ours_wall_trials_s"]) else None),
                 "target": SPEEDUP_TARGETS[res["ours"]], "meets_target": None,
                 "rhs_evaluations": res.get("rhs_evaluations"), "trial_steps": res.get("trial_steps"),
                 "basilisk_us_per_evaluation": None, "ours_us_per_evaluation": None,
                 "final_attitude_difference_rad": None}
        if timed:
            entry["meets_target"] = entry["speedup"] >= entry["target"]
            if entry["rhs_evaluations"]:
                entry["basilisk_us_per_evaluation"] = res["wall_s"] / entry["rhs_evaluations"] * 1e6
                entry["ours_us_per_evaluation"] = res["ours_wall_s"] / entry["rhs_evaluations"] * 1e6
            if ours is not None:
                ours.update(basilisk_engine=res["engine"], basilisk_wall_s=entry["basilisk_wall_s"],
                            speedup_vs_basilisk=entry["speedup"])
        if res["sigma_BN"] is not None and res["ours_sigma_BN"] is not None:
            entry["final_attitude_difference_rad"] = float(metrics.attitude_difference(
                np.array(res["sigma_BN"]), np.array(res["ours_sigma_BN"]))[0])
        block["rows"].append(entry)
    for engine in ENGINES:
        sp = [e["speedup"] for e in block["rows"] if e["engine"] == engine and e["speedup"] is not None]
        walls = [(e["ours_wall_measured_s"], e["basilisk_wall_measured_s"]) for e in block["rows"]
                 if e["engine"] == engine and e["speedup"] is not None]
        passes = [e["speedup_trials"] for e in block["rows"] if e["engine"] == engine and e["speedup_trials"]]
        block["per_engine"][engine] = {
            "basilisk_engine": BASILISK_PAIRS[engine], "n_timed": len(sp), "target": SPEEDUP_TARGETS[engine],
            "speedup_min": min(sp) if sp else None, "speedup_median": statistics.median(sp) if sp else None,
            "speedup_max": max(sp) if sp else None, "n_meeting_target": sum(v >= SPEEDUP_TARGETS[engine] for v in sp),
            "n_meeting_target_every_pass": sum(min(t) >= SPEEDUP_TARGETS[engine] for t in passes),
            "n_meeting_target_no_pass": sum(max(t) < SPEEDUP_TARGETS[engine] for t in passes),
            "ours_wall_sum_s": float(sum(w[0] for w in walls)), "basilisk_wall_sum_s": float(sum(w[1] for w in walls)),
            "not_timed": [e["key"] for e in block["rows"] if e["engine"] == engine and e["speedup"] is None],
            "per_scheme": per_scheme([e for e in block["rows"] if e["engine"] == engine])}
    block["execution"] = {k: info[k] for k in ("mode", "workers", "startup_s", "wall_s", "teardown_s") if k in info}
    return block


def per_scheme(entries: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Scheme -> over its timed side-by-side configurations (``entries`` of one engine): their
    count, the median speedup, and the median cost per derivative evaluation of each side
    [us] (wall time over the horizon / our evaluations over it), in :data:`SCHEMES` order.
    Where a scheme's ratio differs from another's, these say whose cost per evaluation moved."""
    out: dict[str, dict[str, Any]] = {}
    for scheme in SCHEMES:
        timed = [e for e in entries if e["scheme"] == scheme and e["speedup"] is not None]
        if not timed:
            continue
        costs = [e for e in timed if e["basilisk_us_per_evaluation"] is not None]
        out[scheme] = {
            "n_timed": len(timed), "speedup_median": statistics.median(e["speedup"] for e in timed),
            "basilisk_us_per_evaluation_median": (statistics.median(e["basilisk_us_per_evaluation"] for e in costs)
                                                  if costs else None),
            "ours_us_per_evaluation_median": (statistics.median(e["ours_us_per_evaluation"] for e in costs)
                                              if costs else None)}
    return out


# ----------------------------------------------------------------------------- checks
def check(study: Study, summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The study's checks (``CheckFailed`` naming the check, the value and the bound):

    - the fitted order of each fixed scheme of :attr:`Study.order_checked` within
      :data:`ORDER_TOLERANCE` of its formal order (where three points fit), both engines;
    - every BSM point held against a [Basilisk] figure within :data:`BASILISK_RTOL`;
    - each reference floor below 1e-10 rad and the references of the two engines within
      1e-8 rad of each other;
    - every timed run of a point gives the same final state (in the sweep, and on each side
      of a side-by-side task);
    - nothing diverges or is refused where the study expects so (ParetoRwPanels); at the
      defaults of a study that shows a stability wall, each fixed scheme reaches it.
    """
    for engine, e in summary["engines"].items():
        for s, fit in e["fitted_orders"].items():
            if s in study.order_checked and len(fit["fit_dt"]) >= 3:
                require(f"{engine} {s}: |fitted order - {fit['formal_order']}|", abs(fit["order"] - fit["formal_order"]),
                        ORDER_TOLERANCE)
        require(f"{engine}: reference floor [rad]", e["reference_floor_attitude_rad"], 1e-10)
    require("references of the two engines [rad]", summary["references_cross_engine_attitude_rad"], 1e-8)
    for c in summary["basilisk_comparison"]:
        if c["compared"]:
            require(f"{c['engine']} {c['key']}: |ours / [Basilisk] - 1| ({c['source']})",
                    abs(c["relative_difference"]), c["tolerance"])
    for r in summary["rows"]:
        if r["status"] == "ok":
            require_true(f"{r['engine']} {r['key']}: timed runs identical", r["trials_identical"])
    for e in summary.get("basilisk_side_by_side", {}).get("rows", []):
        if e["status"] == "ok":
            require_true(f"{e['engine']} {e['key']} beside {e['basilisk_engine']}: timed runs identical",
                         e["trials_identical"])
    if study.no_divergence:
        require_true("nothing diverges", not summary["diverged"], str(summary["diverged"]))
        require_true("nothing is refused", not summary["refused"], str(summary["refused"]))
    wall = study.notes.get("stability_wall_schemes")
    if wall and at_defaults(study, p) and all(p[_FIXED_LISTS[s]] == study.defaults[_FIXED_LISTS[s]] for s in wall):
        for s in wall:
            for engine in ENGINES:
                ended = [r for r in summary["rows"] if r["engine"] == engine and r["scheme"] == s
                         and r["status"] != "ok"]
                require_true(f"{engine} {s}: the sweep reaches the stability wall", bool(ended),
                             "every step of the list ran")


# ----------------------------------------------------------------------------- run
def csv_text(summary: dict[str, Any]) -> str:
    """One row per point: engine, scheme, variant, dt, tol, status, errors, wall, work."""
    rows = []
    for r in summary["rows"]:
        rows.append([r["engine"], r["scheme"], r["variant"], repr(r["dt_s"]), "" if r["tol"] is None else repr(r["tol"]),
                     r["status"], _num(r["attitude_error_rad"]), _num(r["position_error_m"]), _num(r["wall_s"]),
                     "" if r["rhs_evaluations"] is None else str(r["rhs_evaluations"]),
                     "" if r["rejected_steps"] is None else str(r["rejected_steps"])])
    return write_csv_rows(["engine", "scheme", "variant", "dt_s", "tol", "status", "attitude_error_rad",
                           "position_error_m", "wall_s", "rhs_evaluations", "rejected_steps"], rows)


def _num(v) -> str:
    return "" if v is None else f"{v:.6e}"


def run(study: Study, save_json: bool = True, results_dir=None, *,
        extra_check: Callable[[dict[str, Any]], None] | None = None, **params: Any) -> ScenarioResult:
    """Validate, run every task, re-run the sweep at each ``compare_workers`` size (wall time
    only), summarize, plot and write ``<name>.json``, ``<name>.csv`` and the figures.

    Nothing runs and nothing is written when a parameter is bad (``ValueError`` naming it).
    """
    from ..io import ResultSet  # noqa: PLC0415
    from ..paths import resolve_results_dir  # noqa: PLC0415
    from .pareto_figures import plot_results  # noqa: PLC0415

    start = time.perf_counter()
    load_start = os.getloadavg()[0]
    if results_dir is not None:
        params["results_dir"] = results_dir
    p = validate_parameters(study, params, extra_check)
    out_dir = resolve_results_dir(p["results_dir"])
    t0 = time.perf_counter()
    results, info = execute(study, p, scheduler=p["scheduler"])
    t_sweep = time.perf_counter()
    timings, warm, identical, note = tasks.compare_worker_counts(
        lambda n: execute(study, p, n_workers=n, scheduler=None), info, p["compare_workers"], p["scheduler"],
        lambda other: _same_states(results, other))
    by_workers = {k: _timing_entry(v) for k, v in timings.items()}
    capacity = parallel_capacity.beside_sweep({k: v["sweep_wall_s"] for k, v in warm.items()},
                                              {k: v["median_runs_s"] for k, v in warm.items()})
    t_compare = time.perf_counter()
    bsk_results = bsk_info = None
    bsk_reason = None if p["include_basilisk"] else "include_basilisk = False"
    if bsk_reason is None:
        bsk_reason = basilisk_available()
    if bsk_reason is None:
        bsk_results, bsk_info = execute_basilisk(study, p)
    t_basilisk = time.perf_counter()
    summary = summarize(study, p, results, info)
    summary["basilisk_side_by_side"] = side_by_side(study, p, summary["rows"], bsk_results, bsk_info, bsk_reason)
    t_summary = time.perf_counter()
    figures = plot_results(summary)
    t_figures = time.perf_counter()
    summary["execution"].update(n_tasks=len(results), worker_pids=sorted({r["pid"] for r in results}),
                                workers=sorted({r["worker"] for r in results}),
                                scheduler=p["scheduler"], threads_per_worker=1)
    summary["by_workers"] = by_workers
    if capacity is not None:
        summary["by_workers_capacity"] = capacity
    summary["final_states_identical_across_worker_counts"] = identical
    if note:
        summary["by_workers_note"] = note
    text = csv_text(summary)
    result = ScenarioResult(p, {}, summary, figures, text)
    rs = ResultSet(out_dir) if save_json else None
    if rs is not None:
        for name, fig in figures.items():
            rs.add_figure(f"{study.name}_{name}.svg", fig)
        rs.add_text(f"{study.name}.csv", text)
    t_staged = time.perf_counter()
    critical = max(info["per_worker"].values(), key=lambda w: w["compile_s"] + w["runs_s"])
    wall = (t_staged - start) - (t_compare - t_sweep) - (t_basilisk - t_compare)
    harness_s = wall - info["ideal_wall_s"]
    summary["harness"] = {
        "definition": "harness_s = study_wall_s - ideal_wall_s, ideal_wall_s = the largest compile_s + runs_s of "
                      "one worker (what the study would take with nothing but compiling and propagating); "
                      "compare_workers re-runs and the Basilisk timing phase excluded; runs_s is net of "
                      "runs_return_wait_s, the timed runs' waits for the GIL after their compiled loops returned "
                      "(which the study's wall time still holds); *_cpu_s: CPU time of the worker processes (below the "
                      "wall time when they waited for a core); load_average: the machine's 1-minute load average "
                      "at the start and at the end of the study",
        "load_average": [load_start, os.getloadavg()[0]],
        "study_wall_s": wall, "ideal_wall_s": info["ideal_wall_s"], "harness_s": harness_s,
        "harness_fraction_of_runs": harness_s / max(critical["runs_s"], 1e-12),
        "harness_fraction_of_ideal": harness_s / max(info["ideal_wall_s"], 1e-12),
        "compile_s": info["compile_s"], "compile_cpu_s": info["compile_cpu_s"],
        "compile_critical_worker_s": critical["compile_s"], "runs_cpu_s": info["runs_cpu_s"],
        "runs_s": info["runs_s"], "runs_critical_worker_s": critical["runs_s"], "sweep_runs_s": info["sweep_runs_s"],
        "runs_return_wait_s": info["return_wait_s"],
        "parts_s": {"validate": t0 - start, "cluster_startup": info["startup_s"],
                    "sweep_beyond_ideal": info["sweep_wall_s"] - info["ideal_wall_s"],
                    "cluster_teardown": info["teardown_s"],
                    "execute_other": (t_sweep - t0) - info["startup_s"] - info["sweep_wall_s"] - info["teardown_s"],
                    "summary": t_summary - t_basilisk, "figures": t_figures - t_summary,
                    "svg_and_csv": t_staged - t_figures},
        "build_s": info["build_s"], "task_s": info["task_s"], "per_worker": info["per_worker"],
        "compare_workers_s": t_compare - t_sweep,
        "basilisk_phase_s": t_basilisk - t_compare,
    }
    if rs is not None:
        rs.add_json(f"{study.name}.json", summary)
        result.files = rs.commit()
    return result


def _timing_entry(info: dict[str, Any]) -> dict[str, Any]:
    return {k: info[k] for k in ("sweep_wall_s", "startup_s", "compile_s", "compile_cpu_s", "runs_s", "runs_cpu_s",
                                 "median_runs_s", "task_s", "ideal_wall_s",
                                 "workers")}


def _same_states(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> bool:
    ka = {(r["engine"], r["role"], r["key"]): (r["status"], r["sigma_BN"], r["r_BN_N"]) for r in a}
    kb = {(r["engine"], r["role"], r["key"]): (r["status"], r["sigma_BN"], r["r_BN_N"]) for r in b}
    return ka == kb


__all__ = [
    "Config", "Study", "ENGINES", "FIXED_SCHEMES", "ADAPTIVE_SCHEMES", "VARIANTS", "REFUSED_STABILITY",
    "check_horizon", "sweep_parameters", "validate_parameters", "configurations", "case_for", "plan", "run_task",
    "assign_workers", "execute", "pareto_frontier", "fit_order", "cheapest_at", "basilisk_comparison", "summarize",
    "check", "csv_text", "run", "CheckFailed", "basilisk_timed_configs", "plan_basilisk", "execute_basilisk",
    "side_by_side", "basilisk_available", "SPEEDUP_TARGETS", "BASILISK_PAIRS",
]
