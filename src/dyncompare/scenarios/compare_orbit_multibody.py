"""scenarioCompareOrbitMultibody: the wheel-and-panel spacecraft in orbit, two regimes.

``compact`` (hub + three wheels, every mass at the hub origin) sets the noise floor;
``extended`` (+ two hinged spring-damper panels with offset CoMs) shows the model
difference: BSM applies gravity once at the system CoM (no gravity-gradient torque),
MuJoCo applies it at every body's own CoM. The experiments that prove the cause and give
the floor its statistics are :mod:`.compare_orbit_multibody_experiments`; the notebook
parameters ``mujoco_gravity``, ``bsm_gravity_gradient`` and ``mujoco_frame`` set the
engine options of the two regimes themselves (:func:`.compare_orbit_multibody_gravity.options`).
"""

from __future__ import annotations

import math
from typing import Any

from .. import metrics
from ..case import Case, TimeGrid, as_gravity
from . import common
from . import compare_orbit_multibody_experiments as experiments
from . import compare_orbit_multibody_gravity as gravity
from ..gravity_torque import case_rate_estimate
from .common import initial_orbit_state, kepler_errors, kepler_truth, orbit_elements, orbit_period
from .common import require, require_above
from .compare_orbit_multibody_experiments import check_experiments, experiment_cases  # noqa: F401  (the scenario API)
from .parameters import Param, at_defaults, check_horizon, common_parameters, validator
from .spacecraft_models import SPACECRAFT_PARAMETERS, check_spacecraft_parameters, multibody_case

NAME = "scenarioCompareOrbitMultibody"
REGIMES = {"compact": "Compact (hub + wheels)", "extended": "Extended (+ offset panels)"}
TIMED = common.fixed_rows(REGIMES)
TIMING_HEADER = "Regime"

PARAMETERS: list[Param] = (
    common_parameters(dt=0.1, record_dt=60.0)
    + [Param("n_orbits", 1.0, "-", "horizon in orbit periods", low=0.0, low_open=True)]
    + SPACECRAFT_PARAMETERS
    + experiments.PARAMETERS
)


def _check(p: dict[str, Any]) -> None:
    check_spacecraft_parameters(p)
    check_horizon(p, "n_orbits", horizon(p))
    experiments.check_parameters(p)


validate_parameters = validator(PARAMETERS, _check)


def horizon(p: dict[str, Any]) -> float:
    """``tf_s = dt * floor(n_orbits * period / dt)`` [s]."""
    return p["dt"] * math.floor(p["n_orbits"] * orbit_period(p["mu"], orbit_elements(p)) / p["dt"])


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """Both regimes on the initial orbit, with the engine options of the parameters."""
    r0, v0 = initial_orbit_state(p["mu"], orbit_elements(p))
    grid = TimeGrid.from_horizon(p["dt"], horizon(p), p["record_dt"], horizon_name="n_orbits")
    return {regime: multibody_case(p, regime == "extended", grid, r0, v0, as_gravity(p["mu"]), name=regime,
                                   options=gravity.options(p)) for regime in REGIMES}


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The gravity-gradient estimate and, per regime, the metrics of the scenario contract; then the
    experiments' blocks when they ran (``compact_floor_ensemble``, ``gravity_experiment``,
    ``gravity_gradient_along_trajectory``)."""
    s: dict[str, Any] = {"gravity_gradient_rate_estimate_radps2": case_rate_estimate(cases["extended"],
                                                                                     orbit_elements(p).a)}
    for regime in REGIMES:
        bsm, mj = trajectories[regime]["bsm"], trajectories[regime]["mujoco"]
        s[regime] = common.case_summary(trajectories[regime], ("attitude", "wheel_speed"),
                                        **kepler_errors(p, trajectories[regime]),
                                        cross_engine_orbit_max_m=metrics.max_difference(bsm, mj, "position"))
        s[regime]["attitude_accel_scale_from_peak_radps2"] = float(
            2.0 * s[regime]["cross_engine_attitude_max_rad"] / float(bsm.t_s[-1]) ** 2)
    s.update(experiments.summarize(p, cases, trajectories))
    return s


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``compactOrbit``, ``attError``, ``regimes`` and, with the experiments,
    ``gravityExperiment``."""
    from .compare_orbit_multibody_figures import plot_gravity_experiment, plot_results

    with_truth = {r: {**trajectories[r], "kepler": kepler_truth(p["mu"], orbit_elements(p), trajectories[r]["bsm"].t_s)}
                  for r in REGIMES}
    figs = plot_results(with_truth)
    if experiments.has_experiments(trajectories):
        figs.update(plot_gravity_experiment(gravity.combination_runs(p, trajectories), summary))
    return figs


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound): the
    compact regime agrees to its round-off floor (unless the BSM carries the full-inertia
    gradient torque, which turns the hub's own inertia: then the regimes' physics differ),
    each engine follows Kepler to the RK4 bound, the extended regime's attitude difference
    dwarfs the compact floor (with per-body MuJoCo gravity and no BSM gradient torque), and
    at the defaults it is Basilisk's 0.7944 rad; then the experiments
    (:func:`check_experiments`) when they ran."""
    c, e = summary["compact"], summary["extended"]
    steps_scale = max(1.0, (p["dt"] / 0.1) ** 4)  # RK4 truncation grows as dt^4
    for block in (c, e):
        common.require_sample_count(block["n_samples"], int(horizon(p) // p["record_dt"]) + 1)
    require("compact: cross-engine CoM [m]", c["cross_engine_orbit_max_m"], 1e-6 * steps_scale)
    if p["bsm_gravity_gradient"] != "system_inertia":  # else the BSM turns the hub's own inertia, MuJoCo does not
        require("compact: cross-engine wheel speed [rad/s]", c["cross_engine_wheel_speed_max_radps"], 1e-6)
        require("compact: cross-engine attitude [rad]", c["cross_engine_attitude_max_rad"], 1e-3)
    require("compact: BSM vs Kepler [m]", c["bsm_vs_kepler_max_m"], 2e-7 * steps_scale * p["n_orbits"] ** 1.5)
    require("extended: cross-engine CoM [m]", e["cross_engine_orbit_max_m"], 2e-5 * steps_scale)
    if (p["mujoco_gravity"], p["bsm_gravity_gradient"]) == ("per_body", "none"):
        require_above("extended attitude difference over 100 x the compact floor [rad]",
                      e["cross_engine_attitude_max_rad"], 100 * c["cross_engine_attitude_max_rad"])
    if at_defaults(PARAMETERS, p):
        require("defaults: |extended attitude - 0.7944| [rad]", abs(e["cross_engine_attitude_max_rad"] - 0.7944), 0.01)
        require("defaults: extended cross-engine CoM [m]", e["cross_engine_orbit_max_m"], 2e-6)
    if "gravity_experiment" in summary:
        check_experiments(summary, p)  # :func:`.compare_orbit_multibody_experiments.check_experiments`


run, bench = common.entry_points(__name__)
