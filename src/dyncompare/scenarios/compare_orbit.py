"""scenarioCompareOrbit: a point-mass spacecraft on a Keplerian orbit, both engines.

BSM side: translation-only hub with point-mass gravity. MuJoCo side: one body on three
orthogonal slide joints with the same gravity applied at its CoM. Both are compared with
each other and with the analytic Kepler truth.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import metrics
from ..case import Case, TimeGrid, as_gravity
from ..spacecraft import Hub, Spacecraft
from . import common
from .common import kepler_errors, kepler_truth, orbit_elements, orbit_period, require
from .parameters import Param, check_horizon, common_parameters, validator

NAME = "scenarioCompareOrbit"

PARAMETERS: list[Param] = common_parameters(dt=10.0, record_dt=60.0) + [
    Param("mass", 750.0, "kg", "spacecraft mass", low=0.0, low_open=True),
    Param("inertia_diag", [900.0, 800.0, 600.0], "kg m^2", "principal inertia (MuJoCo body; irrelevant to translation)",
          kind="list", length=3, low=0.0, low_open=True),
    Param("n_orbits", 2.0, "-", "horizon in orbit periods", low=0.0, low_open=True),
]
#: case label -> runtime-table row
TIMED = {"main": lambda p: f"Two-body orbit ({p['n_orbits']:g} orbits, dt={p['dt']:g} s)"}
TIMING_HEADER = "Case"


def _check(p: dict[str, Any]) -> None:
    from ..spacecraft.description import check_inertia

    check_inertia("inertia_diag", p["inertia_diag"])
    check_horizon(p, "n_orbits", horizon(p)[0])


validate_parameters = validator(PARAMETERS, _check)


def horizon(p: dict[str, Any]) -> tuple[float, float]:
    """``(requested_tf_s, tf_s)``: ``n_orbits`` periods, aligned down to the sampling grid."""
    requested = p["n_orbits"] * orbit_period(p["mu"], orbit_elements(p))
    return requested, p["record_dt"] * math.floor(requested / p["record_dt"])


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """One case: the point mass on the initial orbit."""
    grid = TimeGrid.from_horizon(p["dt"], horizon(p)[1], p["record_dt"], horizon_name="n_orbits")
    sc = Spacecraft(Hub(p["mass"], np.diag(p["inertia_diag"])))
    return {"main": Case(sc, common.orbit_initial_state(p), grid, as_gravity(p["mu"]), translational_only=True,
                         name="two-body orbit")}


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The JSON metrics of the scenario contract and the final states."""
    bsm, mj = trajectories["main"]["bsm"], trajectories["main"]["mujoco"]
    requested, tf = horizon(p)
    return common.case_summary(
        trajectories["main"], ("position",), attitude=False, requested_tf_s=requested, tf_s=tf,
        orbit_period_s=orbit_period(p["mu"], orbit_elements(p)), **kepler_errors(p, trajectories["main"]),
        bsm_energy_drift=metrics.energy_drift(p["mu"], bsm.r_CN_N, bsm.v_CN_N),
        mujoco_energy_drift=metrics.energy_drift(p["mu"], mj.r_CN_N, mj.v_CN_N))


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``trajectory``, ``accuracy``, ``crossError``."""
    from .compare_orbit_figures import plot_results

    bsm, mj = trajectories["main"]["bsm"], trajectories["main"]["mujoco"]
    return plot_results(bsm, mj, kepler_truth(p["mu"], orbit_elements(p), bsm.t_s))


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound).

    Each engine is within a bound of Kepler that scales with dt^4 (calibrated at 3.05e-2 m
    for dt = 10 s over two orbits of the default orbit), the engines agree to 1e-6 m, the
    specific orbital energy drifts by less than 1e-9 (scaled by the same dt^4 factor above
    dt = 10 s), and the sample grid is the contract's.
    """
    dt_scale = (p["dt"] / 10.0) ** 4 * (summary["tf_s"] / 11640.0)
    kepler_bound = 0.05 * dt_scale + 1e-6  # RK4 truncation (generous for other orbits) + round-off
    require("BSM vs Kepler [m]", summary["bsm_vs_kepler_max_m"], kepler_bound)
    require("MuJoCo vs Kepler [m]", summary["mujoco_vs_kepler_max_m"], kepler_bound)
    require("BSM vs MuJoCo [m]", summary["cross_engine_position_max_m"], 1e-6)
    energy_bound = 1e-9 * max(1.0, dt_scale)  # the energy error is RK4 truncation too
    require("BSM energy drift", summary["bsm_energy_drift"], energy_bound)
    require("MuJoCo energy drift", summary["mujoco_energy_drift"], energy_bound)
    common.require_sample_count(summary["n_samples"], common.sample_count(summary["tf_s"], p["record_dt"]))


run, bench = common.entry_points(__name__)
