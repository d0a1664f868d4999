"""scenarioCompareOrbitMultibody: the wheel-and-panel spacecraft in orbit, two regimes.

``compact`` (hub + three wheels, every mass at the hub origin) sets the noise floor;
``extended`` (+ two hinged spring-damper panels with offset CoMs) shows the model
difference: BSM applies gravity once at the system CoM (no gravity-gradient torque),
MuJoCo applies it at every body's own CoM. The experiments that prove the cause and give
the floor its statistics are :mod:`.compare_orbit_multibody_experiments`; the notebook
parameters ``mujoco_gravity``, ``bsm_gravity_gradient`` and ``mujoco_frame`` set the
engine options of the two regimes themselves.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import metrics
from ..case import Case, TimeGrid, as_gravity
from . import common
from . import compare_orbit_multibody_experiments as experiments
from .common import final_state_block, initial_orbit_state, kepler_truth, orbit_elements, orbit_period, require
from .parameters import Param, common_parameters, validate
from .spacecraft_models import SPACECRAFT_PARAMETERS, build_spacecraft, check_spacecraft_parameters, initial_state, inputs

NAME = "scenarioCompareOrbitMultibody"
REGIMES = {"compact": "Compact (hub + wheels)", "extended": "Extended (+ offset panels)"}
TIMED = {regime: (lambda label: lambda p: label)(label) for regime, label in REGIMES.items()}
TIMING_HEADER = "Regime"

PARAMETERS: list[Param] = (
    common_parameters(dt=0.1, record_dt=60.0)
    + [Param("n_orbits", 1.0, "-", "horizon in orbit periods", low=0.0, low_open=True)]
    + SPACECRAFT_PARAMETERS
    + experiments.OPTION_PARAMETERS
)


def _check(p: dict[str, Any]) -> None:
    check_spacecraft_parameters(p)
    tf = horizon(p)
    if tf < p["record_dt"]:
        raise ValueError(
            f"parameter 'n_orbits' = {p['n_orbits']!r} is invalid: the horizon {tf:.6g} s is shorter than "
            f"record_dt = {p['record_dt']!r} s"
        )
    experiments.check_parameters(p)


def validate_parameters(**params: Any) -> dict[str, Any]:
    """Defaults filled in and every value checked (``ValueError`` naming the parameter)."""
    return validate(PARAMETERS, params, _check)


def horizon(p: dict[str, Any]) -> float:
    """``tf_s = dt * floor(n_orbits * period / dt)`` [s]."""
    return p["dt"] * math.floor(p["n_orbits"] * orbit_period(p["mu"], orbit_elements(p)) / p["dt"])


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """Both regimes on the initial orbit, with the engine options of the parameters."""
    r0, v0 = initial_orbit_state(p["mu"], orbit_elements(p))
    grid = TimeGrid.from_horizon(p["dt"], horizon(p), p["record_dt"], horizon_name="n_orbits")
    out = {}
    for regime in REGIMES:
        sc = build_spacecraft(p, regime == "extended")
        out[regime] = Case(sc, initial_state(p, sc, r0, v0), grid, as_gravity(p["mu"]), inputs(p, sc), name=regime,
                           options=experiments.options(p))
    return out


def experiment_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The gravity experiment and the floor ensemble (:mod:`.compare_orbit_multibody_experiments`)."""
    return experiments.experiment_cases(p, cases)


def gravity_gradient_rate_estimate(case: Case, a: float) -> float:
    """``3 (mu/a^3) dI / (trace(I_sys)/3)`` [rad/s^2] of a case's spacecraft at t = 0.

    ``dI`` is the eigenvalue spread of the point-mass inertia of the lumped body centres
    about the system CoM; ``I_sys`` is the full system inertia about the CoM.
    """
    sc, theta = case.spacecraft, case.initial.hinge_theta
    m, r = sc.body_mass_distribution(theta)
    c = (m[:, None] * r).sum(axis=0) / m.sum()
    point = sum(mi * (np.dot(ri - c, ri - c) * np.eye(3) - np.outer(ri - c, ri - c)) for mi, ri in zip(m, r))
    ev = np.linalg.eigvalsh(point)
    return float(3.0 * (case.mu / a**3) * (ev[-1] - ev[0]) / (np.trace(sc.system_inertia_about_com(theta)) / 3.0))


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The gravity-gradient estimate and, per regime, the metrics of the scenario contract; then the
    experiments' blocks when they ran (``compact_floor_ensemble``, ``gravity_experiment``,
    ``gravity_gradient_along_trajectory``)."""
    s: dict[str, Any] = {"gravity_gradient_rate_estimate_radps2": gravity_gradient_rate_estimate(
        cases["extended"], orbit_elements(p).a)}
    for regime in REGIMES:
        bsm, mj = trajectories[regime]["bsm"], trajectories[regime]["mujoco"]
        truth = kepler_truth(p["mu"], orbit_elements(p), bsm.t_s)
        att = metrics.attitude_difference(bsm.sigma_BN, mj.sigma_BN)
        s[regime] = {
            "n_samples": bsm.n_samples,
            "bsm_vs_kepler_max_m": float(metrics.position_difference(bsm.r_CN_N, truth.r_CN_N).max()),
            "mujoco_vs_kepler_max_m": float(metrics.position_difference(mj.r_CN_N, truth.r_CN_N).max()),
            "cross_engine_orbit_max_m": float(metrics.position_difference(bsm.r_CN_N, mj.r_CN_N).max()),
            "cross_engine_attitude_max_rad": float(att.max()),
            "cross_engine_wheel_speed_max_radps": float(metrics.vector_difference(bsm.wheel_speeds, mj.wheel_speeds).max()),
            "attitude_accel_scale_from_peak_radps2": float(2.0 * att.max() / float(bsm.t_s[-1]) ** 2),
            "final_state": {"bsm": final_state_block(bsm, True), "mujoco": final_state_block(mj, True)},
        }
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
        figs.update(plot_gravity_experiment(experiments.combination_runs(p, trajectories), summary))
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
    n = int(horizon(p) // p["record_dt"]) + 1
    common.require_true("sample count", c["n_samples"] == e["n_samples"] == n)
    require("compact: cross-engine CoM [m]", c["cross_engine_orbit_max_m"], 1e-6 * steps_scale)
    if p["bsm_gravity_gradient"] != "system_inertia":  # else the BSM turns the hub's own inertia, MuJoCo does not
        require("compact: cross-engine wheel speed [rad/s]", c["cross_engine_wheel_speed_max_radps"], 1e-6)
        require("compact: cross-engine attitude [rad]", c["cross_engine_attitude_max_rad"], 1e-3)
    require("compact: BSM vs Kepler [m]", c["bsm_vs_kepler_max_m"], 2e-7 * steps_scale * p["n_orbits"] ** 1.5)
    require("extended: cross-engine CoM [m]", e["cross_engine_orbit_max_m"], 2e-5 * steps_scale)
    if (p["mujoco_gravity"], p["bsm_gravity_gradient"]) == ("per_body", "none"):
        require("extended attitude difference over 100 x the compact floor [rad]", e["cross_engine_attitude_max_rad"],
                np.inf, above=100 * c["cross_engine_attitude_max_rad"])
    defaults = validate_parameters()
    if all(p[k] == defaults[k] for k in defaults if k not in ("results_dir", "save_timing", "timing_trials")):
        require("defaults: |extended attitude - 0.7944| [rad]", abs(e["cross_engine_attitude_max_rad"] - 0.7944), 0.01)
        require("defaults: extended cross-engine CoM [m]", e["cross_engine_orbit_max_m"], 2e-6)
    if "gravity_experiment" in summary:
        check_experiments(summary, p)


def check_experiments(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The checks of the gravity experiment and the floor ensemble.

    A round-off floor is a random draw: the compact floor of the parameters' MuJoCo frame is
    the larger of the experiment's single run (BSM without gradient torque against MuJoCo
    with per-body gravity) and the ensemble's largest draw, and the inertial frame's floor
    (the gyroscopic-bias floor) the larger of the inertial single run and, when the
    ensemble ran inertial, its largest draw. The ensemble is a floor unless the scenario's
    own BSM carries the full-inertia gradient torque (``bsm_gravity_gradient =
    "system_inertia"`` turns the hub's own inertia, which MuJoCo does not: the compact
    regime is then not the same physics in the two engines, and its checks are skipped).
    Then:

    1. every ensemble draw of the compact regime stays within the compact bound (1e-3 rad),
       and the BSM's own one-ulp sensitivity is negligible (below 1e-9 rad): the floor is
       MuJoCo's;
    2. with MuJoCo's per-body gravity and no gradient torque on the BSM the extended
       difference exceeds 100 x the inertial floor; with uniform gravity in MuJoCo it falls
       below 100 x the compact floor; with the bodies' gradient torque on the BSM below a
       thousandth of the first (the torque of the bodies' CoMs is all but that of Part B);
    3. MuJoCo's angular momentum about its CoM changes by the integral of the bodies'
       gravity-gradient torque (mismatch below 1 % of the change), the BSM's not at all;
    4. the two MuJoCo frames agree on the extended regime within 10 x the inertial floor;
       with the ensemble in the inertial frame, the com_relative compact floor is below the
       ensemble's median and MuJoCo's one-ulp sensitivity there below 1e-3 of the inertial one.
    """
    ens, ge = summary["compact_floor_ensemble"], summary["gravity_experiment"]
    gt = summary["gravity_gradient_along_trajectory"]
    cr = ge["com_relative"]
    inertial = ge["mujoco_frame"] == "inertial"
    is_floor = p["bsm_gravity_gradient"] != "system_inertia"
    single = cr["compact_bsm_vs_inertial_attitude_max_rad"] if inertial else cr["compact_floor_rad"]
    floor = max(single, ens["max"] if is_floor else 0.0)
    inertial_floor = max(cr["compact_bsm_vs_inertial_attitude_max_rad"], ens["max"] if inertial and is_floor else 0.0)
    if is_floor:
        require(f"compact floor ensemble ({ens['n']} one-ulp draws): largest draw [rad]", ens["max"], 1e-3)
        require("compact floor ensemble: BSM one-ulp sensitivity, largest [rad]", ens["bsm_ulp_sensitivity_rad"]["max"],
                1e-9)
    part_b = ge["per_body+none"]["attitude_max_rad"]
    require(f"gravity experiment (per_body, none): extended attitude over 100 x the inertial floor {inertial_floor:.3g} "
            "rad [rad]", part_b, np.inf, above=100.0 * inertial_floor)
    require(f"gravity experiment (uniform, none): extended attitude below 100 x the compact floor {floor:.3g} rad [rad]",
            ge["uniform+none"]["attitude_max_rad"], 100.0 * floor)
    require(f"gravity experiment (per_body, bodies): extended attitude below 1e-3 x that of (per_body, none) "
            f"{part_b:.4g} rad [rad]", ge["per_body+bodies"]["attitude_max_rad"], 1e-3 * part_b)
    change = gt["mujoco_momentum_change_max_kgm2ps"]
    require("MuJoCo momentum change against the integrated gravity-gradient torque [kg m^2/s]",
            gt["momentum_mismatch_max_kgm2ps"], 0.01 * change)
    require("BSM momentum change (uniform gravity) [kg m^2/s]", gt["bsm_momentum_change_max_kgm2ps"], 0.01 * change)
    require("extended regime: MuJoCo inertial vs com_relative within 10 x the inertial floor [rad]",
            cr["extended_inertial_vs_com_relative_attitude_max_rad"], 10.0 * inertial_floor)
    if inertial and is_floor:
        require("com_relative compact floor below the inertial ensemble median [rad]", cr["compact_floor_rad"],
                ens["median"])
        require("com_relative one-ulp sensitivity below 1e-3 x the inertial one [rad]", cr["ulp_sensitivity_rad"]["max"],
                1e-3 * ens["mujoco_ulp_sensitivity_rad"]["median"])


run, bench = common.entry_points(__name__)
