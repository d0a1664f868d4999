"""Validation of our two engines against Basilisk, the reference, case by case.

For a scenario, one of its timed cases and parameter overrides, :func:`run_case` takes
the scenario's :class:`~dyncompare.case.Case` (``module.cases(params)[label]``) and builds
all four engines from that one case through the runner (:func:`dyncompare.runner.plan`):
our BSM and MuJoCo engines, Basilisk's ``spacecraft.Spacecraft`` and ``MJScene``
(:mod:`dyncompare.reference.basilisk`); it
propagates all four, evaluates the truth (the analytic Kepler orbit where there is
gravity, uniform motion of the CoM where there is none) at the sample times and returns a
:class:`CaseResult` with per-sample differences (:meth:`CaseResult.differences`) and their
maxima (:meth:`CaseResult.metrics`):

``bsm_vs_basilisk``
    our BSM against Basilisk's BSM (same formulation: agreement to round-off);
``mujoco_vs_mjscene``
    our MuJoCo engine against Basilisk's MJScene (same formulation; in orbit the hub
    attitude of any two MuJoCo implementations drifts apart by round-off, see
    :func:`mujoco_attitude_floor`);
``vs_truth``
    each of the four against the truth (CoM position);
``cross_engine_ours``, ``cross_engine_basilisk``
    BSM against MuJoCo for ours and for Basilisk's pair, side by side (the model
    difference the scenarios are about, e.g. 0.7944 rad of hub attitude in the extended
    regime for both implementations).

A case with hinged chains (scenarioCompareFlexPanels) runs Basilisk's three builds of it:
``basilisk_bsm`` is then ``nHingedRigidBodyStateEffector`` (``basilisk_nhinged``), and
``basilisk_ndof`` (``spinningBodyNDOFStateEffector``) adds the pairs ``bsm_vs_ndof`` and
``ndof_vs_nhinged``; the joint angles of every segment are compared as ``chain_theta_rad``.
Its window is the scenario's, shortened where Basilisk's BSM builds are slow
(:data:`CHAIN_WINDOW_CAP_S`; the metrics say so in ``window_note``).

:func:`check_tolerances` applies the tolerances below sample by sample;
:func:`three_way_rows` and :func:`cross_engine_rows` make the tables of the validation
notebook; :func:`random_parameter_set` draws the randomized cases.

Both sides step with Basilisk's convention ``h = dt_ns * 1e-9`` (integer nanoseconds,
:func:`dyncompare.engines.base.tick_step`): for dt = 5, 10, 20 s or 0.01..0.2 s that is dt
itself; for dt = 30 s it is ``30.000000000000004``, and ``h = dt`` instead would leave up to
4.1e-7 m between our BSM and Basilisk's over two orbits.

This module imports without Basilisk (:func:`basilisk_available` says whether it can run);
every function that propagates imports the adapter and so needs PyPI ``bsk==2.12.1``.
Units are SI (m, m/s, kg, kg m^2, rad, rad/s, N m, s).
"""

from __future__ import annotations

import copy
import dataclasses
import importlib
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import metrics
from ..case import Case
from ..engines import PlannedRun, Trajectory
from ..runner import plan
from ..scenarios.common import kepler_truth, orbit_elements
from ..scenarios.registry import SCENARIOS
from . import run_cache

__all__ = [
    "BASILISK_INSTALL_HINT",
    "BSM_ATTITUDE_TOL_RAD",
    "BSM_COM_TOL_M",
    "BSM_HINGE_TOL_RAD",
    "BSM_WHEEL_SPEED_TOL_RADPS",
    "CASES",
    "CaseResult",
    "MUJOCO_COM_TOL_M",
    "MUJOCO_FLOOR_FACTOR",
    "MUJOCO_FREE_ATTITUDE_TOL_RAD",
    "MUJOCO_ORBIT_ATTITUDE_FLOOR_K",
    "MUJOCO_ORBIT_COM_FLOOR_K",
    "MUJOCO_WHEEL_SPEED_TOL_RADPS",
    "SCENARIO_MODULES",
    "basilisk_available",
    "case_label",
    "chain_rows",
    "chain_window",
    "check_tolerances",
    "cross_engine_rows",
    "with_horizon",
    "mujoco_attitude_floor",
    "mujoco_com_tolerance",
    "mujoco_roundoff_floor",
    "pair_differences",
    "basilisk_runs",
    "basilisk_engines",
    "cache_note",
    "random_parameter_set",
    "reference_figure",
    "run_case",
    "run_cases",
    "summary",
    "plot_attitude_floor",
    "three_way_rows",
    "tolerance_margins",
    "tolerance_rows",
    "tolerances",
]

#: what to do without Basilisk (the notebook shows it)
BASILISK_INSTALL_HINT = (
    "This table needs the basilisk extra: `pip install -e .[basilisk]` (PyPI bsk==2.12.1) or `make venv-basilisk`"
)

#: scenarios not among the four-engine CASES -> the module that validates them: the
#: variable-mass case has Basilisk's BSM only (no MJScene model), so it runs on three engines
#: (our two and Basilisk's BSM) in its own section of the chapter
VALIDATED_ELSEWHERE = {"scenarioCompareVariableMass": "dyncompare.reference.validation_varmass"}
#: the scenarios validated: every registered one with Basilisk's two engines
SCENARIO_MODULES = {name: info.module for name, info in SCENARIOS.items() if name not in VALIDATED_ELSEWHERE}


def _timed_labels(scenario: str) -> tuple[str, ...]:
    return tuple(importlib.import_module(SCENARIO_MODULES[scenario]).TIMED)


#: every (scenario, regime) this module validates, in series order: each scenario's timed
#: cases (regime None for a scenario with one)
CASES: tuple[tuple[str, str | None], ...] = tuple(
    (name, None if len(_timed_labels(name)) == 1 else label) for name in SCENARIO_MODULES for label in _timed_labels(name)
)

# --------------------------------------------------------------------------------------
# tolerances, applied sample by sample (check_tolerances)
# --------------------------------------------------------------------------------------

#: our BSM against Basilisk's BSM (the same equations, the same RK4): round-off. Measured
#: at the defaults, 600 s: attitude <= 1.1e-13 rad, wheel speeds <= 3.6e-14 rad/s, hinge
#: angles <= 1.1e-15 rad, CoM <= 9.3e-10 m (compact and the point mass: bit-identical);
#: over the full default multibody orbit (58285 steps): 1.4e-12 rad, 4.7e-13 rad/s,
#: 1.4e-15 rad, 5.9e-8 m; randomized (600 s): <= 1.5e-13 rad, 3e-14 rad/s, 4e-15 rad,
#: 1.1e-9 m, and 4.1e-7 m for the point mass at dt = 30 s over two orbits (the step
#: convention above).
BSM_ATTITUDE_TOL_RAD = 1e-9
BSM_WHEEL_SPEED_TOL_RADPS = 1e-9
BSM_HINGE_TOL_RAD = 1e-9
BSM_COM_TOL_M = 1e-6

#: our MuJoCo engine against MJScene: CoM position and wheel-speed norm.
MUJOCO_COM_TOL_M = 1e-6
MUJOCO_WHEEL_SPEED_TOL_RADPS = 1e-6

#: MuJoCo hub-attitude tolerance without orbital speed (free floating, torque at rest):
#: round-off. Measured <= 2.7e-14 rad (scenarioCompareTorque at rest, 600 s, defaults and
#: randomized) and <= 7.5e-15 rad (scenarioCompareRwPanels, 60-120 s).
MUJOCO_FREE_ATTITUDE_TOL_RAD = 1e-12

#: MuJoCo hub-attitude round-off floor in orbit at the scenario defaults:
#: ``floor(t) = K t**1.5`` [rad], K in rad/s^1.5. :ref:`detail <detail-mujoco-roundoff>`: MuJoCo's
#: bias force at orbital speed carries round-off of order eps m |v|^2, noise in the
#: angular acceleration that decorrelates under any 1-ulp change of the inputs;
#: integrated twice, white noise grows as t**1.5. Any two faithful MuJoCo implementations
#: drift apart like this. Measured K = theta(t) / t**1.5, default orbit, dt = 0.1 s:
#:   ours vs MJScene, compact:   2.7e-10 (60 s), 4.3e-10 (600 s), 7.9e-10 (5820 s:
#:                               3.5e-4 rad; Basilisk's own BSM vs MJScene: 3.1e-5)
#:   ours vs MJScene, extended:  1.0e-9 (60 s), 1.8e-10 (600 s), 1.6e-10 (5820 s: 7.8e-5 rad)
#:   ours vs MJScene, torque orbiting: 1.5e-10 (600 s: 1.1e-6 rad)
#:   MJScene vs MJScene with omega0_x one ulp larger: compact 1.3e-10..3.3e-10 (4.3e-6 rad
#:   at 600 s, 1.5e-4 rad at 5820 s), extended 3.9e-10 (60 s)..1.6e-10 (600 s): the same
#:   floor, Basilisk against itself.
#: K is ~3x the largest default value: 4.4e-5 rad at 600 s, 1.3e-3 rad at 5820 s. The
#: floor depends on the case (randomized multibody cases reached K = 3.1e-9, a torqued
#: body spinning up to ~0.5 rad/s 4.3e-9, with the same spread of its own under a 1-ulp
#: change), so the tolerance also scales with the floor measured per case
#: (:func:`mujoco_roundoff_floor`, :data:`MUJOCO_FLOOR_FACTOR`). Our BSM against
#: Basilisk's stays below 1.5e-12 rad in every case: the floor is MuJoCo's.
MUJOCO_ORBIT_ATTITUDE_FLOOR_K = 3.0e-9

#: Factor on the per-case measured floor (our MuJoCo engine against itself with one
#: component of omega0 moved by one ulp, worst of the three, running maximum). Measured
#: ours vs MJScene / floor, per sample above 1e-12 rad: at most 1.7 (defaults 600 s and
#: 5820 s, three randomized sets, multibody and torque); maxima over the run 0.18..1.46.
MUJOCO_FLOOR_FACTOR = 10.0

#: MuJoCo CoM round-off growth in orbit beyond MUJOCO_COM_TOL_M: ``K t**2.5`` [m], K in
#: m/s^2.5 (white acceleration round-off, integrated twice and stretched along-track by
#: the Kepler drift, one more power of t). Below ~2000 s it adds < 1e-7 m; it is what the
#: full default orbit needs in the extended regime, where the hub origin is 0.036 m off
#: the system CoM and the free joint's linear and angular coordinates couple. Measured
#: ours vs MJScene, extended, default orbit, dt = 0.1 s: 7.0e-9 m (600 s), 1.96e-7 m
#: (2400 s, K = 6.9e-16), 1.33e-6 m (4800 s, 8.3e-16), 1.77e-6 m (5820 s, 6.9e-16) --
#: above MUJOCO_COM_TOL_M, and round-off: with one component of omega0 moved by 1 or 8
#: ulp, MJScene moves from itself by 1.6e-7..1.58e-6 m over the orbit and our MuJoCo
#: engine from itself by 2.1e-7..1.62e-6 m (ours vs the perturbed MJScenes:
#: 2.1e-7..1.77e-6 m); Basilisk's documentation quotes a 0.42..2.7e-6 m spread of MJScene vs Kepler
#: under 1e-15 rad/s changes. Compact: 5.8e-8 m over the orbit; our BSM vs Basilisk's:
#: 5.9e-8 m (extended), 9.6e-9 m (compact). K is ~2.5x the largest measured.
MUJOCO_ORBIT_COM_FLOOR_K = 2.0e-15

_FREE_SPEED_MPS = 1.0  # a case "orbits" (MuJoCo bias round-off floor applies) above this CoM speed

#: Cases with hinged chains (scenarioCompareFlexPanels), every step recorded. Our BSM
#: against Basilisk's nHinged build and Basilisk's NDOF build against its nHinged build:
#: the same equations on the same RK4, round-off (both required within 1e-12 rad of hub
#: attitude over the window at every N).
CHAIN_BSM_ATTITUDE_TOL_RAD = 1e-12
#: ... and the relative angle of every joint [rad].
CHAIN_THETA_TOL_RAD = 1e-12
#: Windows of the chain cases on Basilisk [s], by segments per array: the full-horizon runs
#: keep the scenario's window (8 s) up to N = 16 and take 1 s from N = 32 on (Basilisk's
#: nHinged and NDOF builds cost about 1.3 ms and 3 ms per step there: 8 s is 84161 steps,
#: minutes); the sample-by-sample runs (any ``horizon_s``) take 0.5 s, 0.25 s from N = 32.
CHAIN_WINDOW_CAP_S = {"full": ((32, 1.0),), "sample": ((1, 0.5), (32, 0.25))}


def mujoco_attitude_floor(t_s, orbiting: bool, measured=None) -> np.ndarray:
    """Per-sample tolerance of the MuJoCo-vs-MJScene hub attitude [rad].

    In orbit: ``max(MUJOCO_ORBIT_ATTITUDE_FLOOR_K * t**1.5, MUJOCO_FLOOR_FACTOR *
    measured) + MUJOCO_FREE_ATTITUDE_TOL_RAD`` (``measured``: the per-case floor of
    :func:`mujoco_roundoff_floor`, optional); otherwise ``MUJOCO_FREE_ATTITUDE_TOL_RAD``.
    """
    t = np.asarray(t_s, float)
    if not orbiting:
        return np.full(t.shape, MUJOCO_FREE_ATTITUDE_TOL_RAD)
    floor = MUJOCO_ORBIT_ATTITUDE_FLOOR_K * t**1.5
    if measured is not None:
        floor = np.maximum(floor, MUJOCO_FLOOR_FACTOR * np.asarray(measured, float))
    return floor + MUJOCO_FREE_ATTITUDE_TOL_RAD


def mujoco_com_tolerance(t_s, orbiting: bool) -> np.ndarray:
    """Per-sample tolerance of the MuJoCo-vs-MJScene CoM position [m]:
    ``MUJOCO_COM_TOL_M`` (+ ``MUJOCO_ORBIT_COM_FLOOR_K * t**2.5`` in orbit)."""
    t = np.asarray(t_s, float)
    if not orbiting:
        return np.full(t.shape, MUJOCO_COM_TOL_M)
    return MUJOCO_COM_TOL_M + MUJOCO_ORBIT_COM_FLOOR_K * t**2.5


# --------------------------------------------------------------------------------------
# Basilisk
# --------------------------------------------------------------------------------------


def basilisk_available() -> tuple[bool, str]:
    """``(True, version)`` if Basilisk imports, else ``(False, why)``."""
    try:
        B = importlib.import_module("dyncompare.reference.basilisk")
    except ImportError as exc:
        return False, f"{BASILISK_INSTALL_HINT} ({exc})"
    return True, B.BASILISK_VERSION


def _adapter():
    return importlib.import_module("dyncompare.reference.basilisk")


def basilisk_runs(case: Case) -> dict[str, PlannedRun]:
    """Basilisk's engines built from the case, not yet propagated: ``"bsm"``
    (``spacecraft.Spacecraft``; ``pointMassTranslationalOnly`` for a point mass; chains as
    ``nHingedRigidBodyStateEffector``), ``"mujoco"`` (``MJScene``; the slide-joint body for a
    point mass) and, with chains, ``"ndof"`` (chains as ``spinningBodyNDOFStateEffector``)."""
    return {k: plan(case, engine) for k, engine in basilisk_engines(case).items()}


def basilisk_engines(case: Case) -> dict[str, str]:
    """The runner's engine name of each of :func:`basilisk_runs`' keys for ``case``."""
    engines = {"bsm": "basilisk_nhinged" if case.spacecraft.chains else "basilisk_bsm", "mujoco": "basilisk_mjscene"}
    if case.spacecraft.chains:
        engines["ndof"] = "basilisk_ndof"
    return engines


def chain_window(case: Case, full: bool) -> tuple[Case, str | None]:
    """A chain case on its validation window (:data:`CHAIN_WINDOW_CAP_S`): the case itself
    when its window is not capped, else its first steps reaching the cap, with a note."""
    n = max(ch.n_segments for ch in case.spacecraft.chains)
    caps = [w for n_min, w in CHAIN_WINDOW_CAP_S["full" if full else "sample"] if n >= n_min]
    g = case.grid
    if not caps or caps[-1] >= g.n_steps * g.h:
        return case, None
    cap = caps[-1]
    steps = max(1, math.ceil(cap / g.h - 1e-9))
    why = (f"Basilisk's BSM builds of N = {n} segments take minutes over the full window" if full
           else "the sample-by-sample window of the chain cases")
    note = f"window {steps * g.h:.6g} s ({steps} steps) instead of the scenario's {g.n_steps * g.h:.6g} s: {why}"
    return case.with_grid(n_steps=steps), note


# --------------------------------------------------------------------------------------
# cases
# --------------------------------------------------------------------------------------


def _module(scenario: str):
    if scenario not in SCENARIO_MODULES:
        raise ValueError(f"unknown scenario {scenario!r}; expected one of: {', '.join(SCENARIO_MODULES)}")
    return importlib.import_module(SCENARIO_MODULES[scenario])


def _label(scenario: str, regime: str | None) -> str:
    """The case label of ``regime`` (``ValueError`` for one the scenario does not time)."""
    labels = _timed_labels(_module(scenario).NAME)
    regimes = (None,) if len(labels) == 1 else labels
    if regime not in regimes:
        raise ValueError(f"{scenario} has regimes {', '.join(repr(r) for r in regimes)}; got {regime!r}")
    return labels[0] if regime is None else regime


def case_label(scenario: str, regime: str | None) -> str:
    """``"scenarioCompareOrbitMultibody / extended"`` (or the scenario name alone)."""
    return scenario if regime is None else f"{scenario} / {regime}"


def with_horizon(case: Case, horizon_s: float) -> Case:
    """The case on a horizon of ``horizon_s`` seconds: rounded to the sampling grid when the
    case's own horizon is on it, else to the step."""
    horizon_s = float(horizon_s)
    if not (math.isfinite(horizon_s) and horizon_s > 0):
        raise ValueError(f"horizon_s must be a finite number > 0 [s], got {horizon_s!r}")
    g = case.grid
    unit = g.record_every if g.record_every and g.n_steps % g.record_every == 0 else 1
    return case.with_grid(n_steps=unit * max(1, round(horizon_s / (unit * g.dt))))


def _case(scenario: str, regime: str | None, params: dict[str, Any]) -> Case:
    return _module(scenario).cases(params)[_label(scenario, regime)]


def _truth(params: dict[str, Any], case: Case, t_s: np.ndarray) -> Trajectory:
    """Kepler where there is gravity; uniform CoM motion where there is none."""
    t = np.asarray(t_s, float)
    if case.mu > 0:
        return kepler_truth(case.mu, orbit_elements(params), t)
    r0, v0 = case.initial.r_CN_N, case.initial.v_CN_N
    r = r0[None, :] + t[:, None] * v0[None, :]
    return Trajectory("uniform_motion", t, r, np.repeat(v0[None, :], t.size, axis=0))


def _with_final(tr: Trajectory) -> Trajectory:
    """The samples, plus the final state when the horizon is off the sampling grid."""
    f = tr.final
    if f is None or (tr.n_samples and abs(float(f.t_s[-1]) - float(tr.t_s[-1])) < 1e-9 * max(1.0, float(f.t_s[-1]))):
        return tr

    def cat(a, b):
        return None if a is None or b is None else np.concatenate([a, b])

    return Trajectory(
        tr.engine, cat(tr.t_s, f.t_s), cat(tr.r_CN_N, f.r_CN_N), cat(tr.v_CN_N, f.v_CN_N),
        cat(tr.sigma_BN, f.sigma_BN), cat(tr.omega_BN_B, f.omega_BN_B), cat(tr.wheel_speeds, f.wheel_speeds),
        cat(tr.panel_theta, f.panel_theta), cat(tr.panel_theta_dot, f.panel_theta_dot), tr.mrp_switches,
        tr.runtime_s,
    )


def pair_differences(a: Trajectory, b: Trajectory) -> dict[str, np.ndarray]:
    """Per-sample differences of two trajectories on the same grid.

    Keys (present when both sides have the quantity): ``com_position_m``,
    ``com_velocity_mps`` (norms), ``attitude_rad`` (principal angle of the relative hub
    attitude), ``rate_radps`` (norm), ``wheel_speed_radps`` (norm over the wheels),
    ``hinge_theta_rad`` and ``hinge_theta_dot_radps`` (max abs over the panels).
    """
    if a.n_samples != b.n_samples or not np.allclose(a.t_s, b.t_s, rtol=1e-12, atol=1e-9):
        raise ValueError(f"{a.engine} and {b.engine} are on different time grids")
    out = {
        "com_position_m": metrics.position_difference(a.r_CN_N, b.r_CN_N),
        "com_velocity_mps": metrics.position_difference(a.v_CN_N, b.v_CN_N),
    }
    if a.sigma_BN is not None and b.sigma_BN is not None:
        out["attitude_rad"] = metrics.attitude_difference(a.sigma_BN, b.sigma_BN)
        out["rate_radps"] = metrics.vector_difference(a.omega_BN_B, b.omega_BN_B)
    if a.wheel_speeds.size and b.wheel_speeds.size:
        out["wheel_speed_radps"] = metrics.vector_difference(a.wheel_speeds, b.wheel_speeds)
    if a.panel_theta.size and b.panel_theta.size:
        out["hinge_theta_rad"] = np.abs(a.panel_theta - b.panel_theta).max(axis=1)
        out["hinge_theta_dot_radps"] = np.abs(a.panel_theta_dot - b.panel_theta_dot).max(axis=1)
    if "chain_theta" in a.extras and "chain_theta" in b.extras:
        out["chain_theta_rad"] = np.abs(a.extras["chain_theta"] - b.extras["chain_theta"]).max(axis=1)
        out["chain_theta_dot_radps"] = np.abs(a.extras["chain_theta_dot"] - b.extras["chain_theta_dot"]).max(axis=1)
    return out


#: the pairs of CaseResult.differences: name -> (trajectory, trajectory)
PAIRS = {
    "bsm_vs_basilisk": ("bsm", "basilisk_bsm"),
    "mujoco_vs_mjscene": ("mujoco", "basilisk_mjscene"),
    "cross_engine_ours": ("bsm", "mujoco"),
    "cross_engine_basilisk": ("basilisk_bsm", "basilisk_mjscene"),
}
#: the pairs of a case with chains, besides PAIRS (Basilisk's second BSM build)
CHAIN_PAIRS = {
    "bsm_vs_ndof": ("bsm", "basilisk_ndof"),
    "ndof_vs_nhinged": ("basilisk_ndof", "basilisk_bsm"),
}
#: the CoM of each trajectory against the truth
TRUTH_PAIRS = ("bsm", "mujoco", "basilisk_bsm", "basilisk_mjscene")


@dataclass
class CaseResult:
    """One validated case: our two engines, Basilisk's two, the truth.

    Attributes
    ----------
    scenario : str
    regime : str or None
    overrides : dict
        The parameter overrides as given (``horizon_s`` included when given).
    params : dict
        The validated scenario parameters.
    dt : float
        [s].
    n_steps, record_every : int
    orbiting : bool
        The CoM moves at orbital speed (MuJoCo's in-orbit round-off floor applies).
    trajectories : dict
        ``bsm``, ``mujoco`` (ours), ``basilisk_bsm``, ``basilisk_mjscene``, ``truth``: the
        samples, followed by the final state when the horizon is off the sampling grid.
    n_grid : int
        Number of samples on the sampling grid (the rest is the final state).
    mujoco_floor : ndarray or None
        Measured MuJoCo hub-attitude round-off floor per sample (incl. the final state)
        [rad], see :func:`mujoco_roundoff_floor`; None where not measured.
    runtime_s : dict
        Propagation wall time of each engine [s].
    mjscene_in_process : bool
        Whether MJScene ran in this process (else in a worker subprocess).
    window_note : str or None
        Why a chain case runs on a shorter window than its scenario's (None otherwise).
    basilisk_cached : dict
        Trajectory key -> when the run that wrote it ended (UTC), for each Basilisk
        trajectory read from :mod:`.run_cache` (its runtime is that run's); empty when
        every Basilisk engine ran here.
    """

    scenario: str
    regime: str | None
    overrides: dict
    params: dict
    dt: float
    n_steps: int
    record_every: int
    orbiting: bool
    trajectories: dict
    n_grid: int
    mujoco_floor: np.ndarray | None = None
    runtime_s: dict = field(default_factory=dict)
    mjscene_in_process: bool = True
    window_note: str | None = None
    basilisk_cached: dict = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def pairs(self) -> dict[str, tuple[str, str]]:
        """:data:`PAIRS`, and :data:`CHAIN_PAIRS` where Basilisk's NDOF build ran."""
        return {**PAIRS, **(CHAIN_PAIRS if "basilisk_ndof" in self.trajectories else {})}

    @property
    def label(self) -> str:
        return case_label(self.scenario, self.regime)

    @property
    def tf_s(self) -> float:
        return float(self.n_steps * self.dt)

    @property
    def has_gravity(self) -> bool:
        return self.trajectories["truth"].engine == "kepler"

    def t_s(self, include_final: bool = False) -> np.ndarray:
        """Sample times [s] (``include_final``: with the final state's)."""
        t = self.trajectories["bsm"].t_s
        return t if include_final else t[: self.n_grid]

    def differences(self, include_final: bool = False) -> dict[str, dict[str, np.ndarray]]:
        """Per-sample differences: each of :data:`PAIRS` (see :func:`pair_differences`)
        and ``vs_truth`` = {trajectory: CoM position difference [m]}. On the sampling
        grid (as the scenarios define their metrics); ``include_final`` appends the final
        state when it is off the grid."""
        key = ("differences", bool(include_final))
        if key not in self._cache:
            n = None if include_final else self.n_grid
            tr = {k: _head(v, n) for k, v in self.trajectories.items()}
            out = {name: pair_differences(tr[a], tr[b]) for name, (a, b) in self.pairs.items()}
            out["vs_truth"] = {k: metrics.position_difference(tr[k].r_CN_N, tr["truth"].r_CN_N) for k in TRUTH_PAIRS}
            self._cache[key] = out
        return self._cache[key]

    def metrics(self) -> dict[str, Any]:
        """The maxima of :meth:`differences` over the sampling grid, the final-state
        differences of our engines against Basilisk's, and the case header."""
        diffs = self.differences()
        final = self.differences(include_final=True)
        out = {
            "scenario": self.scenario,
            "regime": self.regime,
            "overrides": dict(self.overrides),
            "dt": self.dt,
            "n_steps": self.n_steps,
            "record_every": self.record_every,
            "tf_s": self.tf_s,
            "n_samples": int(self.n_grid),
            "orbiting": self.orbiting,
            "truth": self.trajectories["truth"].engine,
            **{name: {k: float(np.max(v)) for k, v in d.items()} for name, d in diffs.items()},
            "final_state": {
                pair: {k: float(v[-1]) for k, v in final[pair].items()}
                for pair in ("bsm_vs_basilisk", "mujoco_vs_mjscene")
            },
            "runtime_s": dict(self.runtime_s),
            "mjscene_in_process": self.mjscene_in_process,
        }
        if self.window_note is not None:
            out["window_note"] = self.window_note
        if self.basilisk_cached:
            out["basilisk_read_from_cache"] = dict(self.basilisk_cached)
        if self.mujoco_floor is not None:
            out["mujoco_roundoff_floor_rad"] = float(np.max(self.mujoco_floor[: self.n_grid]))
        return out


def _head(tr: Trajectory, n: int | None) -> Trajectory:
    if n is None or n == tr.n_samples:
        return tr

    def cut(a):
        return None if a is None else a[:n]

    return Trajectory(
        tr.engine, cut(tr.t_s), cut(tr.r_CN_N), cut(tr.v_CN_N), cut(tr.sigma_BN), cut(tr.omega_BN_B),
        cut(tr.wheel_speeds), cut(tr.panel_theta), cut(tr.panel_theta_dot), tr.mrp_switches, tr.runtime_s,
    )


def mujoco_roundoff_floor(case: Case, reference: Trajectory) -> np.ndarray | None:
    """The MuJoCo hub-attitude round-off floor of one case, measured [rad] per sample.

    Our MuJoCo engine is re-run three times with one component of the initial hub rate
    moved by one ulp (``numpy.nextafter``; 1e-18 rad/s for a zero component); per sample
    the worst attitude difference to ``reference`` (the unperturbed run, samples + final
    state), as a running maximum. None for models without attitude (the point mass).
    Costs three propagations of our MuJoCo engine (milliseconds to a second).
    """
    if case.translational_only or reference.sigma_BN is None:
        return None
    worst = np.zeros(reference.n_samples)
    for k in range(3):
        w = np.array(case.initial.omega_BN_B, float)
        w[k] = np.nextafter(w[k], np.inf) if w[k] != 0 else 1e-18
        moved = case.replace(initial=dataclasses.replace(case.initial, omega_BN_B=w))
        perturbed = _with_final(plan(moved, "mujoco").execute())
        worst = np.maximum(worst, metrics.attitude_difference(reference.sigma_BN, perturbed.sigma_BN))
    return np.maximum.accumulate(worst)


def run_case(scenario: str, regime: str | None = None, *, horizon_s: float | None = None,
             measure_floor: bool = True, **overrides: Any) -> CaseResult:
    """Build, propagate and compare one case on our two engines and Basilisk's two.

    Parameters
    ----------
    scenario : str
        A key of :data:`SCENARIO_MODULES`.
    regime : str or None
        The case label for a scenario with several timed cases (``compact`` /
        ``extended``, ``orbiting`` / ``at_rest``), None otherwise.
    horizon_s : float, optional
        Another horizon than the scenario's [s]; see :func:`with_horizon`.
    measure_floor : bool
        In orbit, also measure the MuJoCo round-off floor of the case
        (:func:`mujoco_roundoff_floor`).
    **overrides
        Scenario parameters (``ValueError`` for unknown names or bad values; use the
        per-scenario dictionaries of :func:`random_parameter_set`).
    """
    params = _module(scenario).validate_parameters(**overrides)
    case = _case(scenario, regime, params)
    note = None
    if case.spacecraft.chains:  # the window of the scenario, capped (horizon_s: the sample-by-sample caps)
        case, note = chain_window(case, full=horizon_s is None)
    elif horizon_s is not None:
        case = with_horizon(case, horizon_s)
    bsk = {k: run_cache.CachedRun(case, engine) for k, engine in basilisk_engines(case).items()}
    runs = {"bsm": plan(case, "bsm"), "mujoco": plan(case, "mujoco"), "basilisk_bsm": bsk["bsm"],
            "basilisk_mjscene": bsk["mujoco"], **({"basilisk_ndof": bsk["ndof"]} if "ndof" in bsk else {})}
    in_process = _adapter().mjscene_in_process()

    tr, runtime, n_grid, cached = {}, {}, None, {}
    for key, run in runs.items():
        start = time.perf_counter()
        traj = run.execute()
        wall = time.perf_counter() - start
        if "cache_written_utc" in traj.extras:
            cached[key] = traj.extras["cache_written_utc"]
        runtime[key] = float(traj.runtime_s) if math.isfinite(traj.runtime_s) else wall
        n_grid = traj.n_samples if n_grid is None else n_grid
        if traj.n_samples != n_grid:
            raise RuntimeError(f"{key}: {traj.n_samples} samples, expected {n_grid}")
        tr[key] = _with_final(traj)
    tr["truth"] = _truth(params, case, tr["bsm"].t_s)
    orbiting = float(np.linalg.norm(case.initial.v_CN_N)) > _FREE_SPEED_MPS
    floor = mujoco_roundoff_floor(case, tr["mujoco"]) if (measure_floor and orbiting) else None
    shown = {**overrides, **({"horizon_s": horizon_s} if horizon_s is not None else {})}
    if note is not None:  # not the scenario's own window: no documented figure applies
        shown["window_s"] = float(case.grid.n_steps * case.grid.h)
    g = case.grid
    return CaseResult(scenario, regime, shown, params, float(g.dt), int(g.n_steps), int(g.record_every), orbiting, tr,
                      int(n_grid), floor, runtime, in_process, note, cached)


def run_cases(cases=CASES, *, horizon_s: float | None = None, overrides: dict | None = None,
              measure_floor: bool = True) -> list[CaseResult]:
    """:func:`run_case` for each ``(scenario, regime)`` of ``cases``; ``overrides`` maps a
    scenario name to its overrides (as :func:`random_parameter_set` returns)."""
    overrides = overrides or {}
    return [run_case(s, r, horizon_s=horizon_s, measure_floor=measure_floor, **overrides.get(s, {}))
            for s, r in cases]


# --------------------------------------------------------------------------------------
# tolerances
# --------------------------------------------------------------------------------------


def tolerances(result: CaseResult) -> dict[str, dict[str, np.ndarray]]:
    """The per-sample tolerance of each checked quantity (samples + final state)."""
    t = result.t_s(include_final=True)
    n = t.size

    def const(x):
        return np.full(n, float(x))

    if "basilisk_ndof" in result.trajectories:  # a chain case: round-off against both BSM builds
        bsm = {"attitude_rad": const(CHAIN_BSM_ATTITUDE_TOL_RAD), "chain_theta_rad": const(CHAIN_THETA_TOL_RAD),
               "com_position_m": const(BSM_COM_TOL_M)}
        return {
            "bsm_vs_basilisk": bsm,
            "ndof_vs_nhinged": bsm,
            "mujoco_vs_mjscene": {
                "com_position_m": mujoco_com_tolerance(t, result.orbiting),
                "attitude_rad": mujoco_attitude_floor(t, result.orbiting, result.mujoco_floor),
                "chain_theta_rad": const(CHAIN_THETA_TOL_RAD),
            },
        }
    return {
        "bsm_vs_basilisk": {
            "attitude_rad": const(BSM_ATTITUDE_TOL_RAD),
            "wheel_speed_radps": const(BSM_WHEEL_SPEED_TOL_RADPS),
            "hinge_theta_rad": const(BSM_HINGE_TOL_RAD),
            "com_position_m": const(BSM_COM_TOL_M),
        },
        "mujoco_vs_mjscene": {
            "com_position_m": mujoco_com_tolerance(t, result.orbiting),
            "wheel_speed_radps": const(MUJOCO_WHEEL_SPEED_TOL_RADPS),
            "attitude_rad": mujoco_attitude_floor(t, result.orbiting, result.mujoco_floor),
        },
    }


def check_tolerances(result: CaseResult) -> list[str]:
    """Every quantity that exceeds its tolerance at some sample (the final state
    included), as text; empty: the case passes.

    Our BSM vs Basilisk's: hub attitude <= :data:`BSM_ATTITUDE_TOL_RAD`, wheel speeds <=
    :data:`BSM_WHEEL_SPEED_TOL_RADPS`, hinge angles <= :data:`BSM_HINGE_TOL_RAD`, CoM <=
    :data:`BSM_COM_TOL_M`. Our MuJoCo vs MJScene: CoM <= :func:`mujoco_com_tolerance`,
    wheel speeds <= :data:`MUJOCO_WHEEL_SPEED_TOL_RADPS`, hub attitude <=
    :func:`mujoco_attitude_floor`.
    """
    return metrics.tolerance_failures(result.label, result.differences(include_final=True), tolerances(result),
                                      result.t_s(include_final=True))


def tolerance_margins(result: CaseResult) -> dict[str, dict[str, float]]:
    """``max over samples of difference / tolerance`` per checked quantity (< 1 passes)."""
    return metrics.tolerance_margins(result.differences(include_final=True), tolerances(result))


# --------------------------------------------------------------------------------------
# randomized cases
# --------------------------------------------------------------------------------------


def _triangle(rng: np.random.Generator, low: float, high: float) -> list[float]:
    """Three principal moments in [low, high] satisfying the triangle inequality."""
    while True:
        v = rng.uniform(low, high, 3)
        if 2.0 * v.max() < v.sum():  # largest < sum of the other two
            return [float(x) for x in v]


def random_parameter_set(rng: np.random.Generator) -> dict[str, dict[str, Any]]:
    """One randomized parameter set, as overrides per scenario ({scenario: overrides}).

    Drawn once and shared where the scenarios share a parameter: the orbit elements
    (a 6800..8000 km, e 0..0.05, i 0..100 deg, RAAN / argument of periapsis / true anomaly
    0..360 deg), the multibody spacecraft (hub mass 300..900 kg, core inertia 250..500
    kg m^2 per axis with the triangle inequality, panel mass 20..80 kg, panel inertia
    8..40 kg m^2 (triangle), d 0.5..1.6 m, k 50..300 N m/rad, c 1..15 N m s/rad, hinge x
    0.4..1.2 m, theta0 -20..20 deg, omega0 -0.03..0.03 rad/s per axis, wheel torques
    -0.02..0.02 N m), the rigid body of scenarioCompareOrbit / scenarioCompareTorque (mass
    200..2000 kg, inertia 300..1200 kg m^2 with the triangle inequality, torque
    -0.5..0.5 N m); ``dt`` per scenario from {5, 10, 20, 30} s (orbit), {0.05, 0.1, 0.2} s
    (multibody, torque), {0.01, 0.02, 0.05} s (free-floating panels). Sampling periods
    stay the scenarios' defaults except the multibody one (10 s, for a denser
    sample-by-sample comparison). The FlexPanels arrays (from a stream seeded by a copy of ``rng``, which so
    advances as before): hub mass
    300..900 kg, inertia 250..500 kg m^2 (triangle), array mass 30..90 kg and length
    2..4 m, hinge x 0.4..1.2 m, k 300..1000 N m/rad, c 1..8 N m s/rad, root angle
    -15..15 deg, omega0 -0.03..0.03 rad/s per axis (the step follows the step rule).
    """
    # the FlexPanels draws come from a stream seeded by a copy of ``rng``: ``rng`` advances as
    # it always did, so the sets of the other scenarios are the ones they always were
    flex = np.random.default_rng(copy.deepcopy(rng).integers(0, 2**63, 2))
    deg = {k: float(rng.uniform(0.0, 360.0)) for k in ("raan_deg", "arg_periapsis_deg", "true_anomaly_deg")}
    orbit = {
        "semi_major_axis_m": float(rng.uniform(6800.0e3, 8000.0e3)),
        "eccentricity": float(rng.uniform(0.0, 0.05)),
        "inclination_deg": float(rng.uniform(0.0, 100.0)),
        **deg,
    }
    craft = {
        "hub_mass": float(rng.uniform(300.0, 900.0)),
        "hub_core_inertia": _triangle(rng, 250.0, 500.0),
        "panel_mass": float(rng.uniform(20.0, 80.0)),
        "panel_inertia": _triangle(rng, 8.0, 40.0),
        "panel_d": float(rng.uniform(0.5, 1.6)),
        "panel_k": float(rng.uniform(50.0, 300.0)),
        "panel_c": float(rng.uniform(1.0, 15.0)),
        "panel_hinge_x": float(rng.uniform(0.4, 1.2)),
        "panel_theta0_deg": float(rng.uniform(-20.0, 20.0)),
        "omega0_B": [float(x) for x in rng.uniform(-0.03, 0.03, 3)],
        "rw_torque": [float(x) for x in rng.uniform(-0.02, 0.02, 3)],
    }
    body = {"mass": float(rng.uniform(200.0, 2000.0)), "inertia_diag": _triangle(rng, 300.0, 1200.0)}
    torque = {"torque_B": [float(x) for x in rng.uniform(-0.5, 0.5, 3)],
              "omega0_B": [float(x) for x in rng.uniform(-0.03, 0.03, 3)]}

    def pick(choices):
        return float(choices[int(rng.integers(len(choices)))])

    out = {
        "scenarioCompareOrbit": {**orbit, **body, "dt": pick((5.0, 10.0, 20.0, 30.0))},
        "scenarioCompareOrbitMultibody": {**orbit, **craft, "dt": pick((0.05, 0.1, 0.2)), "record_dt": 10.0},
        "scenarioCompareTorque": {**orbit, **body, **torque, "dt": pick((0.05, 0.1, 0.2))},
        "scenarioCompareRwPanels": {**craft, "dt": pick((0.01, 0.02, 0.05))},
    }
    out["scenarioCompareFlexPanels"] = {
        "hub_mass": float(flex.uniform(300.0, 900.0)),
        "hub_inertia": _triangle(flex, 250.0, 500.0),
        "array_mass": float(flex.uniform(30.0, 90.0)),
        "array_length": float(flex.uniform(2.0, 4.0)),
        "hinge_x": float(flex.uniform(0.4, 1.2)),
        "panel_k": float(flex.uniform(300.0, 1000.0)),
        "panel_c": float(flex.uniform(1.0, 8.0)),
        "theta0_deg": float(flex.uniform(-15.0, 15.0)),
        "omega0_B": [float(x) for x in flex.uniform(-0.03, 0.03, 3)],
    }
    return out


# --------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------


def reference_figure(result: CaseResult, key: str) -> float | None:
    """The figure Basilisk's documentation states for ``key`` (``cross_engine_*`` names), if
    the case is a scenario default at its default horizon; else None."""
    from .documented import BASILISK_REFERENCE_FIGURES

    defaults = _module(result.scenario).validate_parameters()
    if result.overrides or result.params != defaults:
        return None
    fig = BASILISK_REFERENCE_FIGURES.get(result.scenario, {})
    if result.regime is not None:
        fig = fig.get(result.regime, {})
    return fig.get(key)


def _truth_name(result: CaseResult) -> str:
    return "Kepler" if result.has_gravity else "uniform motion"


def three_way_rows(results: list[CaseResult]) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)`` of the three-way table: per case and engine kind, ours against
    the truth, Basilisk against the truth, and ours against Basilisk (CoM, hub attitude,
    wheel speeds, hinge angles; maxima over the samples; "-" where the case has none)."""
    header = [
        "case", "tf [s]", "engine", "truth", "ours vs truth: CoM [m]", "Basilisk vs truth: CoM [m]",
        "ours vs Basilisk: CoM [m]", "attitude [rad]", "wheel speeds [rad/s]", "hinge angles [rad]",
    ]
    rows = []
    for res in results:
        m = res.metrics()
        chains = "bsm_vs_ndof" in m  # a chain case: Basilisk's BSM is its nHinged build (chain_rows: all three)
        for kind, ours, ref, pair, ref_name in (
            ("BSM", "bsm", "basilisk_bsm", "bsm_vs_basilisk", "Basilisk nHinged" if chains else "Basilisk BSM"),
            ("MuJoCo", "mujoco", "basilisk_mjscene", "mujoco_vs_mjscene", "MJScene"),
        ):
            p = m[pair]
            rows.append([
                res.label, res.tf_s, f"{kind} (vs {ref_name})", _truth_name(res), m["vs_truth"][ours],
                m["vs_truth"][ref], p["com_position_m"], p.get("attitude_rad", "-"), p.get("wheel_speed_radps", "-"),
                p.get("hinge_theta_rad", p.get("chain_theta_rad", "-")),
            ])
    return header, rows


#: (column header, pair) of :func:`chain_rows`: hub attitude, every build against every other
CHAIN_COLUMNS = (
    ("our BSM vs nHinged", "bsm_vs_basilisk"),
    ("our BSM vs NDOF", "bsm_vs_ndof"),
    ("NDOF vs nHinged", "ndof_vs_nhinged"),
    ("our MuJoCo vs MJScene", "mujoco_vs_mjscene"),
    ("ours: BSM vs MuJoCo", "cross_engine_ours"),
    ("Basilisk: nHinged vs MJScene", "cross_engine_basilisk"),
)


def chain_rows(results: list[CaseResult]) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)`` of the chain cases (scenarioCompareFlexPanels) among ``results``:
    per case the window, the steps and the largest hub attitude difference [rad] of each
    pair of :data:`CHAIN_COLUMNS` (Basilisk's three builds and our two engines), then the
    propagation time per step of each of the five [us]."""
    engines = ("bsm", "mujoco", "basilisk_bsm", "basilisk_ndof", "basilisk_mjscene")
    header = (["case", "window [s]", "steps"] + [f"{name} [rad]" for name, _ in CHAIN_COLUMNS]
              + [f"{e} [us/step]" for e in ("BSM", "MuJoCo", "nHinged", "NDOF", "MJScene")] + ["window"])
    rows = []
    for res in results:
        if "basilisk_ndof" not in res.trajectories:
            continue
        m = res.metrics()
        rows.append([res.label, res.tf_s, res.n_steps] + [m[pair]["attitude_rad"] for _, pair in CHAIN_COLUMNS]
                    + [1e6 * res.runtime_s[e] / res.n_steps for e in engines]
                    + [m.get("window_note", "the scenario's")])
    return header, rows


_CROSS = (
    ("com_position_m", "CoM position [m]", ("cross_engine_position_max_m", "cross_engine_orbit_max_m")),
    ("attitude_rad", "hub attitude [rad]", ("cross_engine_attitude_max_rad",)),
    ("wheel_speed_radps", "wheel speeds [rad/s]", ("cross_engine_wheel_speed_max_radps",)),
    ("hinge_theta_rad", "hinge angles [rad]", ("cross_engine_panel_theta_max_rad",)),
    ("chain_theta_rad", "chain joint angles [rad]", ("cross_engine_joint_theta_max_rad",)),
)


def cross_engine_rows(results: list[CaseResult]) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)`` of the side-by-side cross-engine table: per case and quantity,
    the maximum BSM-vs-MuJoCo difference of OUR engines next to Basilisk's BSM-vs-MJScene,
    their ratio, and the figure Basilisk's documentation states where the case is a default."""
    header = ["case", "tf [s]", "quantity", "ours: BSM vs MuJoCo", "Basilisk: BSM vs MJScene", "ours / Basilisk",
              "Basilisk documentation"]
    rows = []
    for res in results:
        m = res.metrics()
        ours, bsk = m["cross_engine_ours"], m["cross_engine_basilisk"]
        for key, name, ref_keys in _CROSS:
            if key not in ours:
                continue
            ref = next((v for v in (reference_figure(res, k) for k in ref_keys) if v is not None), None)
            ratio = ours[key] / bsk[key] if bsk[key] > 0 else ("-" if ours[key] == 0 else math.inf)
            rows.append([res.label, res.tf_s, name, ours[key], bsk[key], ratio, "-" if ref is None else ref])
    return header, rows


def tolerance_rows(results: list[CaseResult], names: list[str] | None = None) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)`` of the sample-by-sample table: per case the largest differences
    of our engines against Basilisk's, the measured MuJoCo floor, and the largest
    difference/tolerance ratio over every checked quantity and sample (< 1 passes).
    ``names``: a name per case (e.g. ``"defaults"``, ``"random 1"``)."""
    header = [
        "case", "set", "dt [s]", "tf [s]", "BSM: attitude [rad]", "BSM: wheels [rad/s]", "BSM: hinges [rad]",
        "BSM: CoM [m]", "MuJoCo: CoM [m]", "MuJoCo: wheels [rad/s]", "MuJoCo: attitude [rad]",
        "MuJoCo floor [rad]", "worst diff/tol", "pass",
    ]
    rows = []
    for i, res in enumerate(results):
        m = res.metrics()
        b, mj = m["bsm_vs_basilisk"], m["mujoco_vs_mjscene"]
        worst = max(v for pair in tolerance_margins(res).values() for v in pair.values())
        rows.append([
            res.label, names[i] if names else "-", res.dt, res.tf_s, b.get("attitude_rad", "-"),
            b.get("wheel_speed_radps", "-"), b.get("hinge_theta_rad", b.get("chain_theta_rad", "-")),
            b["com_position_m"], mj["com_position_m"],
            mj.get("wheel_speed_radps", "-"), mj.get("attitude_rad", "-"), m.get("mujoco_roundoff_floor_rad", "-"),
            worst, "yes" if not check_tolerances(res) else "NO",
        ])
    return header, rows


def plot_attitude_floor(result: CaseResult):
    from ..plotting import project_style

    with project_style():
        return _plot_attitude_floor(result)


def _plot_attitude_floor(result: CaseResult):
    """Figure: hub-attitude difference against time (semilog) of our MuJoCo vs MJScene,
    the measured MuJoCo round-off floor, the tolerance, and our BSM vs Basilisk's."""
    from ..plotting import PALETTE, new_figure, semilogy_floor

    d = result.differences(include_final=True)
    t = result.t_s(include_final=True)
    tol = tolerances(result)["mujoco_vs_mjscene"]["attitude_rad"]
    fig, ax = new_figure()
    ax.semilogy(t, semilogy_floor(d["mujoco_vs_mjscene"]["attitude_rad"]), color=PALETTE["mujoco"],
                label="our MuJoCo vs MJScene")
    if result.mujoco_floor is not None:
        ax.semilogy(t, semilogy_floor(result.mujoco_floor), "--", color=PALETTE["basilisk"],
                    label="measured floor: our MuJoCo vs itself, 1 ulp of omega0")
    ax.semilogy(t, tol, ":", color="k", label="tolerance")
    ax.semilogy(t, semilogy_floor(d["bsm_vs_basilisk"]["attitude_rad"]), color=PALETTE["bsm"],
                label="our BSM vs Basilisk BSM")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("hub attitude difference [rad]")
    ax.set_title(f"{result.label}: agreement with Basilisk")
    ax.legend(fontsize=8)
    return fig


def cache_note(results: list[CaseResult]) -> str | None:
    """A sentence naming the cases whose Basilisk trajectories were read from
    :mod:`.run_cache` (None when every Basilisk engine ran here)."""
    read = [r for r in results if r.basilisk_cached]
    if not read:
        return None
    n = sum(len(r.basilisk_cached) for r in read)
    written = sorted({w for r in read for w in r.basilisk_cached.values()})
    span = written[0] if len(written) == 1 else f"{written[0]} to {written[-1]}"
    return (f"**Basilisk's trajectories read from the cache:** {n} of this table's Basilisk runs "
            f"({len(read)} of {len(results)} cases: {', '.join(r.label for r in read)}) were not run again but "
            f"read from `{run_cache.cache_dir()}`, written by runs that ended {span} (UTC) with the same Basilisk "
            f"version, the same case and the same dyncompare sources (the file name is a SHA-256 of all of them). "
            f"Their per-step times are those runs'. `{run_cache.CACHE_ENV}=off` runs every Basilisk engine again.")


def summary(results: list[CaseResult]) -> dict[str, Any]:
    """A JSON-able summary of cases: per case its :meth:`CaseResult.metrics` and tolerance
    failures, plus the tolerance constants and the Basilisk version."""
    B = _adapter()
    return {
        "basilisk_version": B.BASILISK_VERSION,
        "basilisk_trajectories_read_from_cache": sum(len(r.basilisk_cached) for r in results),
        "tolerances": {
            "bsm_attitude_rad": BSM_ATTITUDE_TOL_RAD,
            "bsm_wheel_speed_radps": BSM_WHEEL_SPEED_TOL_RADPS,
            "bsm_hinge_theta_rad": BSM_HINGE_TOL_RAD,
            "bsm_com_position_m": BSM_COM_TOL_M,
            "mujoco_com_position_m": MUJOCO_COM_TOL_M,
            "mujoco_orbit_com_floor_k_m_per_s2_5": MUJOCO_ORBIT_COM_FLOOR_K,
            "mujoco_wheel_speed_radps": MUJOCO_WHEEL_SPEED_TOL_RADPS,
            "mujoco_free_attitude_rad": MUJOCO_FREE_ATTITUDE_TOL_RAD,
            "mujoco_orbit_attitude_floor_k_rad_per_s1_5": MUJOCO_ORBIT_ATTITUDE_FLOOR_K,
            "mujoco_floor_factor": MUJOCO_FLOOR_FACTOR,
            "chain_bsm_attitude_rad": CHAIN_BSM_ATTITUDE_TOL_RAD,
            "chain_theta_rad": CHAIN_THETA_TOL_RAD,
        },
        "cases": [
            {**r.metrics(), "label": r.label, "tolerance_margins": tolerance_margins(r),
             "tolerance_failures": check_tolerances(r)}
            for r in results
        ],
    }


# ---------------------------------------------------------------------- notebook parameters
from ..scenarios.parameters import Param, validate  # noqa: E402

NAME = "validationBasilisk"

PARAMETERS: list[Param] = [
    Param("results_dir", "results", kind="path", doc="where validationBasilisk.json goes"),
    Param("n_random_cases", 3, "-", "randomized parameter sets (fixed-seed numpy Generator)", kind="int", low=0),
    Param("seed", 2026, "-", "seed of the randomized parameter sets", kind="int", low=0),
    Param("horizon_s", 600.0, "s", "horizon of the sample-by-sample cases", low=0.0, low_open=True),
    Param("full_horizon", True, kind="bool", doc="also run the scenario defaults at the scenarios' own horizons"),
]


def validate_parameters(**params: Any) -> dict[str, Any]:
    """Defaults filled in and every value checked (``ValueError`` naming the parameter)."""
    return validate(PARAMETERS, params)
