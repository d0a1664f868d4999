"""scenarioCompareFlexPanels: arrays as N-segment hinged chains, agreement and cost against N.

A free-floating hub carries two arrays, each a serial chain of N rigid segments on
torsional spring-damper joints (:class:`~dyncompare.spacecraft.chain.HingedChain`,
Basilisk's series). One case per N in ``n_segments_list``; each runs on both engines over the
accuracy window with every step recorded, at the step of the rule
``dt(N) = min(dt, T_n(N) / 200)`` (``T_n`` the period of one segment on one joint, the
step in Basilisk's whole nanoseconds). The summary has one row per N: the hub attitude
difference between our BSM (compiled O(N) chain recursion) and our MuJoCo engine (nested
hinge bodies), and, when timing runs (``save_timing``), the cost per RK4 step of each
engine on ``timing_steps`` steps with its affine fit ``cost = a + b N``.

Both engines start the system centre of mass at rest at the origin (Basilisk's BSM does
the same; its MJScene starts the hub origin at rest instead). Every step is
recorded, so the scenario has no ``record_dt``; ``dt`` is the largest step the rule
allows. The DOF axis of the rows and figure is Basilisk's script's, ``6 + 4 N`` (the
mechanical degrees of freedom are 6 + 2 N).

At N = 1 the difference of the two attitude parameterizations' RK4 errors dominates;
from N = 4 on it is round-off (the notebook shows the numbers). Basilisk's three builds
(:mod:`dyncompare.reference.basilisk`) and the validation chapter compare the same cases.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import metrics, timing as runtime
from ..case import Case, InitialState, TimeGrid
from ..spacecraft.description import check_inertia
from . import common
from .common import require, require_true
from .parameters import Param, common_parameters, validate, whole_counts
from .spacecraft_models import CHAIN_ARRAY_PARAMETERS, CHAIN_NAMES, array_chains as chains  # noqa: F401
from .spacecraft_models import chain_natural_period as natural_period, chain_spacecraft as spacecraft
from .spacecraft_models import panel_layout_parameter

NAME = "scenarioCompareFlexPanels"
DEFAULT_N = (1, 2, 4, 8, 16, 32)
#: our BSM against our MuJoCo, hub attitude over the window, every N [rad]
ATTITUDE_BOUND_RAD = 1e-12
#: steps per natural period of one segment in the step rule dt(N) = min(dt, T_n / PERIOD_STEPS)
PERIOD_STEPS = 200
#: smallest step the rule may give [s] (Basilisk's task period is whole nanoseconds)
MIN_STEP_S = 1e-9


def case_label(n: int) -> str:
    """Label of the case with ``n`` segments per array."""
    return f"N={n}"


#: case label -> runtime-table row, for the default ``n_segments_list`` (:func:`timed` gives
#: the rows of any list)
TIMED = {case_label(n): (lambda n: lambda p: str(n))(n) for n in DEFAULT_N}
TIMING_HEADER = "Segments per array"

PARAMETERS: list[Param] = (
    [q for q in common_parameters(dt=0.01, record_dt=0.01) if q.name not in ("dt", "record_dt")]
    + [Param("dt", 0.01, "s", "largest step: dt(N) = min(dt, T_n(N)/200)", low=0.0, low_open=True),
       Param("n_segments_list", list(DEFAULT_N), "-", "segments per array, one case each", kind="list", low=1.0)]
    + CHAIN_ARRAY_PARAMETERS
    + [Param("window_s", 8.0, "s", "accuracy window, every step recorded", low=0.0, low_open=True),
       Param("timing_steps", 600, "-", "RK4 steps per timed run (cost per step)", kind="int", low=1),
       panel_layout_parameter("toward_minus_x")]
)


def validate_parameters(**params: Any) -> dict[str, Any]:
    """Defaults filled in and every value checked (``ValueError`` naming the parameter).

    ``mu`` and the orbit elements are accepted (common to every notebook) but unused: the
    spacecraft floats free at the origin.
    """
    p = validate(PARAMETERS, dict(params), _check)
    p["n_segments_list"] = whole_counts("n_segments_list", p["n_segments_list"])
    return p


def _check(p: dict[str, Any]) -> None:
    check_inertia("hub_inertia", p["hub_inertia"])
    for n in whole_counts("n_segments_list", p["n_segments_list"]):
        dt = step(p, n)
        if not dt >= MIN_STEP_S:
            culprit = "dt" if p["dt"] < MIN_STEP_S else "panel_k"
            raise ValueError(
                f"parameter {culprit!r} = {p[culprit]!r} is invalid: the step rule dt(N) = min(dt, T_n/200) gives "
                f"{dt:.3g} s at N = {n} (array_mass {p['array_mass']!r} kg, array_length {p['array_length']!r} m, "
                f"panel_k {p['panel_k']!r} N m/rad); expected at least {MIN_STEP_S:g} s"
            )


def step(p: dict[str, Any], n: int) -> float:
    """The step rule ``dt(N) = min(dt, T_n / 200)`` [s] (before Basilisk's nanosecond rounding)."""
    return min(p["dt"], natural_period(p, n) / PERIOD_STEPS)


def case(p: dict[str, Any], n: int, engines=("bsm", "mujoco")) -> Case:
    """The accuracy case with ``n`` segments per array: the window at ``dt(N)``, every step
    recorded, the system CoM at rest at the origin, attitude identity, ``omega0_B``."""
    grid = TimeGrid.covering(step(p, n), p["window_s"], horizon_name="window_s")
    init = InitialState(np.zeros(3), np.zeros(3), omega_BN_B=p["omega0_B"])
    return Case(spacecraft(p, n), init, grid, engines=engines, name=f"{n} segments per array")


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """One case per N of ``n_segments_list``, labelled ``"N=<n>"``."""
    return {case_label(n): case(p, n) for n in p["n_segments_list"]}


def timed(p: dict[str, Any]) -> dict[str, str]:
    """Case label -> runtime-table row (the segment count) for the parameters' list."""
    return {case_label(n): str(n) for n in p["n_segments_list"]}


def timed_case(p: dict[str, Any], label: str) -> Case:
    """The timed case of ``label`` (``"N=<n>"``): its first ``timing_steps`` steps, recorders
    off (the runtime protocol; what ``dyncompare bench-basilisk`` times)."""
    return case(p, int(label.split("=", 1)[1])).with_grid(n_steps=p["timing_steps"], record_every=0)


def dof(n: int) -> int:
    """The DOF axis of Basilisk's script, ``6 + 4 N`` (its definition; the mechanical
    degrees of freedom are 6 + 2 N: the hub and one joint per segment of two arrays)."""
    return 6 + 4 * n


def fit_affine(n, cost) -> dict[str, float] | None:
    """:func:`dyncompare.timing.fit_affine` per segment (``per_segment_s``); None with fewer
    than two segment counts."""
    return runtime.fit_affine(n, cost, per="per_segment_s") if len(set(n)) >= 2 else None


def row(n: int, c: Case, bsm, mj) -> dict[str, Any]:
    """One row of the summary: the case's grid and the cross-engine maxima over the window."""
    return {
        "n_segments": n, "dof": dof(n), "dt_s": c.grid.h, "natural_period_s": c.spacecraft.chains[0].natural_period(),
        "n_steps": c.grid.n_steps, "tf_s": float(bsm.t_s[-1]), "n_samples": bsm.n_samples,
        **metrics.max_differences(bsm, mj, ("attitude", "rate", "joint_theta", "position")),
        "root_theta_range_rad": float(np.ptp(bsm.extras["chain_theta"][:, 0])),
        "joints": 2 * n,
    }


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict,
              timing: list[tuple[str, dict]] | None = None) -> dict[str, Any]:
    """One row per N (:func:`row`); with ``timing`` (the runtime rows of
    :func:`~dyncompare.scenarios.common.run`) each row gains ``bsm_s_per_step``,
    ``mujoco_s_per_step`` and the summary the affine fits."""
    rows = [row(c.spacecraft.chains[0].n_segments, c, trajectories[label]["bsm"], trajectories[label]["mujoco"])
            for label, c in cases.items()]
    out: dict[str, Any] = {
        "dof_axis": "6 + 4 N, the DOF axis of Basilisk's script (mechanical DOF: 6 + 2 N)",
        "initial_state": "both engines start the system CoM at rest at the origin",
        "rows": rows,
    }
    if timing is not None:
        for r, (_, t) in zip(rows, timing):
            r["bsm_s_per_step"] = t["bsm_s"] / t["steps"]
            r["mujoco_s_per_step"] = t["mujoco_s"] / t["steps"]
        n = [r["n_segments"] for r in rows]
        out["timing_steps"] = p["timing_steps"]
        out["fit_affine"] = {e: fit_affine(n, [r[f"{e}_s_per_step"] for r in rows]) for e in ("bsm", "mujoco")}
    # over every size (the book's overview reads these)
    out["n_samples"] = sum(r["n_samples"] for r in rows)
    out["cross_engine_attitude_max_rad"] = max(r["cross_engine_attitude_max_rad"] for r in rows)
    out["cross_engine_position_max_m"] = max(r["cross_engine_position_max_m"] for r in rows)
    return out


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``validity`` and, when timing ran, ``runtime``."""
    from .compare_flex_panels_figures import plot_runtime, plot_validity

    figs = {"validity": plot_validity(summary["rows"], ATTITUDE_BOUND_RAD)}
    if "fit_affine" in summary:
        figs["runtime"] = plot_runtime(summary["rows"], summary["fit_affine"])
    return figs


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound): at
    every N our BSM and our MuJoCo hub attitudes agree within 1e-12 rad over the window;
    the root joints move (when the initial angle is not 0);
    every step was recorded and the run reached the window; costs, when timed, are positive.

    The root joints' range is checked against a tenth of what a rigid array would swing from
    ``theta0_deg`` over the window: ``theta0 (1 - cos w t)``, at most ``theta0`` (``w`` of the
    whole array on its root joint, :func:`natural_period` at N = 1)."""
    w_t = 2.0 * math.pi / natural_period(p, 1) * p["window_s"]
    swing_fraction = min(1.0, 0.5 * w_t**2)
    for r in summary["rows"]:
        n = r["n_segments"]
        require(f"N = {n}: BSM vs MuJoCo hub attitude [rad]", r["cross_engine_attitude_max_rad"], ATTITUDE_BOUND_RAD)
        require_true(f"N = {n}: every step recorded", r["n_samples"] == r["n_steps"] + 1,
                     f"{r['n_samples']} samples for {r['n_steps']} steps")
        require_true(f"N = {n}: the run covers the window", r["tf_s"] >= p["window_s"] * (1 - 1e-12),
                     f"ends at {r['tf_s']!r} s, window {p['window_s']!r} s")
        if p["theta0_deg"] != 0:
            require(f"N = {n}: root joint range [rad]", r["root_theta_range_rad"], np.inf,
                    above=0.1 * math.radians(abs(p["theta0_deg"])) * swing_fraction)
        if "bsm_s_per_step" in r:
            for e in ("bsm", "mujoco"):
                require(f"N = {n}: {e} cost per step [s]", r[f"{e}_s_per_step"], np.inf, above=0.0)


run, bench = common.entry_points(__name__)
