"""The experiment of scenarioCompareTorque: MuJoCo's orbiting-vs-at-rest floor as a random process.

The floor of the scenario (MuJoCo's attitude orbiting against at rest) is one draw of a
random process. :func:`experiment_cases` adds an ensemble of :data:`FLOOR_ENSEMBLE_DRAWS`
initial rates one ulp apart (:mod:`.floors`) at dt, dt/2, dt/4 and dt/8 over a shorter
horizon (:func:`ensemble_horizon`; MuJoCo only, orbiting and at rest), and MuJoCo orbiting in
the ``com_relative`` frame, where the floor is gone. :func:`summarize` gives the ensemble's
statistics per step and :func:`check_floor_ensemble` judges them: round-off, not truncation.
Every case here is run by our engines only (picked up by :func:`dyncompare.scenarios.common.run`).
"""

from __future__ import annotations

import math
from typing import Any

from .. import metrics
from ..case import Case, TimeGrid
from ..case.options import EngineOptions
from .common import require
from .compare_torque_analysis import MOTIONS
from .floors import dt_exponent, floor_stats, require_roundoff_law, ulp_cases

#: dt divisors of the floor ensemble: dt, dt/2, dt/4, dt/8
FLOOR_REFINEMENTS = (1, 2, 4, 8)
#: standard errors of the log-median difference allowed by the ensemble check
CHECK_SIGMAS = 4.0
#: one-ulp perturbations of omega0_B in the MuJoCo floor ensemble (of ``floors.MAX_DRAWS``)
FLOOR_ENSEMBLE_DRAWS = 16
#: horizon of each ensemble run [s], shorter than the scenario's to keep the ensemble cheap
#: (:func:`ensemble_horizon`: at most tf, on the record_dt grid)
FLOOR_ENSEMBLE_TF_S = 150.0


def ensemble_horizon(p: dict[str, Any]) -> float:
    """Horizon of the floor ensemble runs [s]: :data:`FLOOR_ENSEMBLE_TF_S` down to the record_dt
    grid (at least one sampling period), at most ``tf``."""
    n = max(1, math.floor(FLOOR_ENSEMBLE_TF_S / p["record_dt"] + 1e-9))
    return min(n * p["record_dt"], p["tf"])


def _floor_label(k: int, j: int, motion: str) -> str:
    return f"floor/dt{k}/ulp{j:02d}/{motion}"


def experiment_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """MuJoCo orbiting and at rest from each one-ulp perturbation of ``omega0_B`` at every
    step of :data:`FLOOR_REFINEMENTS` over :func:`ensemble_horizon`; MuJoCo orbiting in the
    ``com_relative`` frame at dt over the scenario's horizon."""
    out, tf = {}, ensemble_horizon(p)
    for k in FLOOR_REFINEMENTS:
        grid = TimeGrid.from_horizon(p["dt"] / k, tf, p["record_dt"], horizon_name="tf")
        for m in MOTIONS:
            out.update(ulp_cases(cases[m], FLOOR_ENSEMBLE_DRAWS, lambda j: _floor_label(k, j, m), grid=grid,
                                 engines=("mujoco",)))
    out["orbiting/mujoco/com_relative"] = cases["orbiting"].replace(
        options=EngineOptions(mujoco_frame="com_relative"), engines=("mujoco",), name="orbiting/mujoco/com_relative")
    return out


def floor_ensemble_by_dt(p: dict[str, Any], trajectories: dict) -> dict[str, dict[str, Any]]:
    """``{f"{dt:g}": ensemble_stats}`` of MuJoCo's orbiting-vs-at-rest attitude floor [rad]
    (max over the ensemble horizon) per step of :data:`FLOOR_REFINEMENTS`."""
    return {f"{p['dt'] / k:g}": floor_stats([trajectories[_floor_label(k, j, m)]["mujoco"] for m in MOTIONS]
                                            for j in range(FLOOR_ENSEMBLE_DRAWS)) for k in FLOOR_REFINEMENTS}


def summarize(p: dict[str, Any], trajectories: dict) -> dict[str, Any]:
    """The ensemble's statistics per step, their dt exponent, and MuJoCo in the com_relative
    frame against MuJoCo at rest (max principal angle [rad])."""
    ensemble = floor_ensemble_by_dt(p, trajectories)
    cr = trajectories["orbiting/mujoco/com_relative"]["mujoco"]
    return {
        "mujoco_motion_floor_ensemble_by_dt": ensemble,
        "mujoco_motion_floor_ensemble_horizon_s": float(ensemble_horizon(p)),
        "mujoco_motion_floor_dt_exponent": dt_exponent(ensemble),
        **metrics.max_differences(cr, trajectories["at_rest"]["mujoco"], ("attitude",), "mujoco_com_relative_motion_"),
    }


def check_floor_ensemble(summary: dict[str, Any]) -> None:
    """The floor is round-off, judged on the ensemble (``CheckFailed`` naming the check):
    each median lies in [1e-10, 1e-4] rad, the medians follow a round-off law under
    refinement within :data:`CHECK_SIGMAS` standard errors (:func:`.floors.require_roundoff_law`:
    a truncation error fails it), and MuJoCo in the com_relative frame is below 1e-3 of the
    median at dt."""
    by_dt = summary["mujoco_motion_floor_ensemble_by_dt"]
    for dt, stats in by_dt.items():
        require(f"MuJoCo floor ensemble median at dt = {dt} s [rad]", stats["median"], 1e-4, above=1e-10)
    require_roundoff_law("MuJoCo floor ensemble", by_dt, CHECK_SIGMAS)
    require("MuJoCo com_relative orbiting vs at rest, against 1e-3 x the ensemble median at dt [rad]",
            summary["mujoco_com_relative_motion_attitude_max_rad"], 1e-3 * next(iter(by_dt.values()))["median"])
