"""Side-by-side runtime of our engines and Basilisk's C++ engines on the same work.

Every timed case of every registered scenario (``TIMED`` of the scenario module: the
cases of its runtime table; a module's ``timed_case(params, label)``, where it has one,
gives the case to time, e.g. scenarioCompareFlexPanels' first ``timing_steps`` steps), at
the given parameters: our BSM, Basilisk ``spacecraft``, our MuJoCo engine, Basilisk
``MJScene``, all built from the one case by the runner, on RK4 with the same step and
horizon, recorders off, setup excluded, one warm-up, interleaved trials, median (the
:ref:`runtime protocol <conventions-runtime>`); each ratio is the ratio of the medians, and
the JSON keeps every trial's time (``trials_s``) and each ratio within each pass of the
trials (``speedup_*_trials``), whose range the book shows beside the ratio. Each trial
lasts at least ``min_trial_s`` (:data:`~dyncompare.timing.SIDE_BY_SIDE_MIN_TRIAL_S`): a
propagation shorter than that is repeated back to back within the trial and timed as the
mean, so that our 5 ms runs and Basilisk's 100 ms runs beside them are measured over
stretches of the machine's time of similar length (its speed drifts by up to 1.8x over
fractions of a second); the JSON records the repeats. A case with hinged chains runs
Basilisk's three builds of it: ``spacecraft`` with ``nHingedRigidBodyStateEffector`` chains
(the "Basilisk spacecraft" column), ``MJScene``, and ``spacecraft`` with
``spinningBodyNDOFStateEffector`` chains (two more columns, "-" for the other cases); and
our MuJoCo engine's time over that of MuJoCo's own stages alone at the same states
(``mujoco_stages``, :class:`~dyncompare.engines.mujoco.engine.MujocoStagesEngine`; the last
column, ``mujoco_over_stages`` in the JSON): the stages are the floor of any engine that
evaluates them, so at 1 our engine's speedup over ``MJScene`` is the largest such an engine
can have. That ratio is of two nearly equal costs, and this machine's speed drifts between
levels held for a second or more, so it is measured apart, after the case's trials: the two
alternate in :data:`STAGES_TRIALS` passes of trials of at least :data:`STAGES_MIN_TRIAL_S`,
and the ratio is the median of the passes' ratios (each pass's two trials ran a few tens
of milliseconds apart, on the same machine speed).
Written to ``results/basilisk_runtime.csv`` with the machine description beside it.
"""

from __future__ import annotations

import csv
import io as _io
import statistics
from typing import Any

from ..io import ResultSet, json_text
from ..paths import resolve_results_dir
from ..runner import plan
from ..scenarios.registry import SCENARIOS
from ..timing import SIDE_BY_SIDE_MIN_TRIAL_S, check_min_trial_s, machine_description, paired_ratios, time_interleaved

HEADER = ["Case", "BSM (ours) [s]", "Basilisk spacecraft [s]", "MuJoCo (ours) [s]", "Basilisk MJScene [s]",
          "Speedup BSM (Basilisk/ours)", "Speedup MuJoCo (MJScene/ours)", "Basilisk NDOF [s]",
          "Speedup BSM (NDOF/ours)", "MuJoCo (ours)/MuJoCo stages alone"]
ENGINES = ("bsm", "basilisk_bsm", "mujoco", "basilisk_mjscene")
#: a case with chains: the engine run for each column key (Basilisk's BSM as nHinged, plus its NDOF build)
CHAIN_ENGINES = {"bsm": "bsm", "basilisk_bsm": "basilisk_nhinged", "mujoco": "mujoco",
                 "basilisk_mjscene": "basilisk_mjscene", "basilisk_ndof": "basilisk_ndof"}
#: passes of our MuJoCo engine against MuJoCo's stages alone (a chain case), and their shortest trial [s]
STAGES_TRIALS = 31
STAGES_MIN_TRIAL_S = 0.02


#: each ratio of an entry: (Basilisk's engine, ours); ``<ratio>_trials`` holds its value
#: within each pass of the interleaved trials (:func:`~dyncompare.timing.paired_ratios`)
RATIOS = {"speedup_bsm": ("basilisk_bsm", "bsm"), "speedup_mujoco": ("basilisk_mjscene", "mujoco"),
          "speedup_ndof": ("basilisk_ndof", "bsm")}


def timed_cases(params: dict[str, dict[str, Any]] | None = None) -> list[tuple[str, Any]]:
    """``[(name, case)]``: every scenario's timed cases, in series order (``params``:
    scenario name -> parameter overrides). A scenario with one timed case is named by
    itself, otherwise ``"<scenario> <case label>"``."""
    params = params or {}
    out = []
    for name, info in SCENARIOS.items():
        module = info.load()
        p = module.validate_parameters(**params.get(name, {}))
        cases = module.cases(p)
        timed = getattr(module, "timed_case", None)
        for label in module.TIMED:
            case = timed(p, label) if timed is not None else cases[label]
            out.append((name if len(module.TIMED) == 1 else f"{name} {label}", case))
    return out


def _engines(case) -> dict[str, str]:
    """Column key -> engine run for ``case``: chains have Basilisk's two BSM builds; a
    variable-mass case has no MJScene model (Basilisk's is a scaffold: its column shows "-")."""
    from ..case.varmass import VarMassCase  # noqa: PLC0415

    if isinstance(case, VarMassCase):
        return {"bsm": "bsm", "basilisk_bsm": "basilisk_bsm", "mujoco": "mujoco"}
    return CHAIN_ENGINES if case.spacecraft.chains else {e: e for e in ENGINES}


def stages_share(ours, stages, trials: int = STAGES_TRIALS, min_trial_s: float = STAGES_MIN_TRIAL_S) -> dict[str, Any]:
    """Our MuJoCo engine's time over MuJoCo's stages alone (two planned runs of one case),
    alternating in ``trials`` passes of trials of at least ``min_trial_s`` [s]: the median of
    the passes' ratios (``mujoco_over_stages``), each pass's ratio, and each side's median
    time [s] (``mujoco_stages_s``; ``mujoco_s_beside_stages``)."""
    report: dict[str, Any] = {}
    med = time_interleaved({"mujoco": ours.execute, "mujoco_stages": stages.execute}, trials, min_trial_s, report)
    passes = paired_ratios(report["samples"]["mujoco"], report["samples"]["mujoco_stages"])
    return {"mujoco_over_stages": statistics.median(passes), "mujoco_over_stages_trials": passes,
            "mujoco_stages_s": med["mujoco_stages"], "mujoco_s_beside_stages": med["mujoco"],
            "stages_repeats": report["repeats"], "stages_min_trial_s": min_trial_s}


def run_benchmark(trials: int = 5, results_dir=None, params: dict[str, dict[str, Any]] | None = None,
                  min_trial_s: float = SIDE_BY_SIDE_MIN_TRIAL_S) -> dict[str, Any]:
    """Time every case of :func:`timed_cases` and write ``basilisk_runtime.csv`` and
    ``basilisk_runtime.json``.

    Returns the JSON dict (cases with medians, ratios and repeats per trial; machine, trials,
    ``min_trial_s``). A bad ``min_trial_s`` is a ``ValueError`` before anything runs.
    """
    min_trial_s = check_min_trial_s(min_trial_s)
    rows = []
    out = {"trials": trials, "min_trial_s": min_trial_s, "machine": machine_description(), "cases": {}}
    for name, case in timed_cases(params):
        runs = {key: plan(case, e, record=False) for key, e in _engines(case).items()}
        report: dict[str, Any] = {}
        med = time_interleaved({e: r.execute for e, r in runs.items()}, trials, min_trial_s, report)
        ratio_bsm = med["basilisk_bsm"] / med["bsm"]
        samples = report["samples"]
        entry = {**{f"{k}_s": v for k, v in med.items()}, "speedup_bsm": ratio_bsm, "repeats": report["repeats"],
                 "trials_s": samples}
        for ratio, (theirs, ours) in RATIOS.items():
            if theirs in samples:
                entry[f"{ratio}_trials"] = paired_ratios(samples[theirs], samples[ours])
        row = [name, f"{med['bsm']:.4f}", f"{med['basilisk_bsm']:.4f}", f"{med['mujoco']:.4f}", "-",
               f"{ratio_bsm:.2f}", "-", "-", "-", "-"]
        if "basilisk_mjscene" in med:
            entry["speedup_mujoco"] = ratio_mj = med["basilisk_mjscene"] / med["mujoco"]
            row[4], row[6] = f"{med['basilisk_mjscene']:.4f}", f"{ratio_mj:.2f}"
        if "basilisk_ndof" in med:
            entry["speedup_ndof"] = med["basilisk_ndof"] / med["bsm"]
            entry["steps"] = case.grid.n_steps
            entry["basilisk_bsm_effector"] = "nHingedRigidBodyStateEffector"
            row[7:9] = [f"{med['basilisk_ndof']:.4f}", f"{entry['speedup_ndof']:.2f}"]
            # a chain case: free floating, no inputs (what MujocoStagesEngine accepts)
            entry.update(stages_share(runs["mujoco"], plan(case, "mujoco_stages", record=False)))
            row[9] = f"{entry['mujoco_over_stages']:.3f}"
        out["cases"][name] = entry
        rows.append(row)
    buf = _io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(HEADER)
    writer.writerows(rows)
    rs = ResultSet(resolve_results_dir(results_dir))
    rs.add_text("basilisk_runtime.csv", buf.getvalue())
    rs.add_text("basilisk_runtime.json", json_text(out))
    rs.commit()
    return out
