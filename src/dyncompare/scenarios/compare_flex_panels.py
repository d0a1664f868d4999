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

import importlib
from typing import Any

from ..case import Case, TimeGrid
from ..timing import SIDE_BY_SIDE_MIN_TRIAL_S
from . import common
from .common import require, require_above
from .compare_flex_panels_rows import BASILISK_BUILDS, summary_rows
from .parameters import FREE_FLOATING, Param, common_parameters, validator, whole_counts
from .spacecraft_models import CHAIN_ARRAY_PARAMETERS, chain_case, chain_step, check_chain_parameters
from .spacecraft_models import panel_layout_parameter, rigid_array_swing

NAME = "scenarioCompareFlexPanels"
DEFAULT_N = (1, 2, 4, 8, 16, 32)
#: our BSM against our MuJoCo, hub attitude over the window, every N [rad]
ATTITUDE_BOUND_RAD = 1e-12


def case_label(n: int) -> str:
    """Label of the case with ``n`` segments per array."""
    return f"N={n}"


#: case label -> runtime-table row, for the default ``n_segments_list`` (:func:`timed` gives
#: the rows of any list)
TIMED = common.fixed_rows({case_label(n): str(n) for n in DEFAULT_N})
TIMING_HEADER = "Segments per array"

PARAMETERS: list[Param] = (
    common_parameters(dt=0.01, record_dt=None, dt_doc="largest step: dt(N) = min(dt, T_n(N)/200)")
    + [Param("n_segments_list", list(DEFAULT_N), "-", "segments per array, one case each", kind="list", low=1.0)]
    + CHAIN_ARRAY_PARAMETERS
    + [Param("window_s", 8.0, "s", "accuracy window, every step recorded", low=0.0, low_open=True),
       Param("timing_steps", 600, "-", "RK4 steps per timed run (cost per step)", kind="int", low=1),
       panel_layout_parameter("toward_minus_x"),
       Param("include_basilisk", True, kind="bool",
             doc="with save_timing, also time Basilisk's three builds of every case beside ours (needs the basilisk extra)")]
)


def _check(p: dict[str, Any]) -> None:
    p["n_segments_list"] = whole_counts("n_segments_list", p["n_segments_list"])
    check_chain_parameters(p, p["n_segments_list"])


validate_parameters = validator(PARAMETERS, _check, FREE_FLOATING)


def case(p: dict[str, Any], n: int, engines=("bsm", "mujoco")) -> Case:
    """The accuracy case with ``n`` segments per array: the window at ``dt(N)``, every step
    recorded, the system CoM at rest at the origin, attitude identity, ``omega0_B``."""
    grid = TimeGrid.covering(chain_step(p, n), p["window_s"], horizon_name="window_s")
    return chain_case(p, n, grid, engines=engines, name=f"{n} segments per array")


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


def timing_engines(p: dict[str, Any]) -> tuple[dict[str, str], float, str | None]:
    """What the runtime protocol times: ``(key -> runner engine, min_trial_s [s], why Basilisk's
    builds are not timed or None)``.

    With ``include_basilisk`` and the basilisk extra installed, Basilisk's three builds of each
    case (:data:`BASILISK_BUILDS`) join our two engines, interleaved in trials of at least
    :data:`~dyncompare.timing.SIDE_BY_SIDE_MIN_TRIAL_S` as in ``dyncompare bench-basilisk``;
    otherwise our two engines alone, one propagation per trial."""
    ours = dict(common.OUR_ENGINES)
    if not p["include_basilisk"]:
        return ours, 0.0, "include_basilisk = False"
    try:
        importlib.import_module("dyncompare.reference.basilisk")
    except ImportError as exc:
        return ours, 0.0, f"the basilisk extra is not installed ({exc})"
    return {**ours, **{e: e for e in BASILISK_BUILDS}}, SIDE_BY_SIDE_MIN_TRIAL_S, None


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict,
              timing: list[tuple[str, dict]] | None = None) -> dict[str, Any]:
    """The rows' conventions, then one row per N with its cost per step when timed
    (:func:`.compare_flex_panels_rows.summary_rows`); when timed, ``basilisk_timing`` says
    whether Basilisk's builds were timed beside ours (``engines``: key -> label, ``min_trial_s``)
    or why not (``not_timed``)."""
    out = summary_rows(p, cases, trajectories, timing)
    if timing is not None:
        builds = {e: BASILISK_BUILDS[e] for e in common.timed_engine_keys(timing) if e in BASILISK_BUILDS}
        out["basilisk_timing"] = ({"engines": builds, "min_trial_s": timing[0][1]["min_trial_s"]} if builds
                                  else {"not_timed": timing_engines(p)[2] or "no Basilisk build in the timed engines"})
    return out


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``validity`` and, when timing ran, ``runtime``."""
    from .compare_flex_panels_figures import plot_results

    return plot_results(summary, ATTITUDE_BOUND_RAD)


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound): at
    every N our BSM and our MuJoCo hub attitudes agree within 1e-12 rad over the window;
    the root joints move (when the initial angle is not 0) by at least a tenth of what a rigid
    array would swing over the window (:func:`~.spacecraft_models.rigid_array_swing`);
    every step was recorded and the run reached the window; costs, when timed, are positive."""
    for r in summary["rows"]:
        n = r["n_segments"]
        require(f"N = {n}: BSM vs MuJoCo hub attitude [rad]", r["cross_engine_attitude_max_rad"], ATTITUDE_BOUND_RAD)
        common.require_every_step(f"N = {n}", r, p["window_s"])
        if p["theta0_deg"] != 0:
            require_above(f"N = {n}: root joint range [rad]", r["root_theta_range_rad"],
                          0.1 * rigid_array_swing(p, p["window_s"]))
        common.require_positive_costs(f"N = {n}", r)


run, bench = common.entry_points(__name__)
