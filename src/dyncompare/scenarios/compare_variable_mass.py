"""scenarioCompareVariableMass: an orbit-raising burn of a depleting, sloshing spacecraft.

A 1500 kg dry hub with a constant-volume tank whose 1500 kg of propellant is a non-sloshing
load, a spherical pendulum and three spring-mass-dampers, all depleting in proportion to
their masses, and a 445 N thruster firing along body z for 900 s from a velocity-aligned
attitude (``use_thruster=False``: no thrust, the same mass flow as a leak). Our BSM
(Basilisk's variable-mass back-substitution equations) and our MuJoCo model (the masses
rewritten at every evaluation, the mass-rate terms as generalized forces) run the same
:class:`~dyncompare.case.varmass.VarMassCase`. Two experiments give the causes of the
differences: MuJoCo with the other gravity model, and the BSM without (or with) Basilisk's
first-stage mass-flow lag (:mod:`.compare_variable_mass_experiments`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..attitude import dcm_to_quaternion, quaternion_to_mrp
from ..case import InitialState, TimeGrid, as_gravity
from ..case.options import CHOICES, EngineOptions
from ..case.varmass import VarMassCase
from ..reference.documented import VARIABLE_MASS_COMPONENT_FIGURES, VARIABLE_MASS_FIGURES as BASILISK_FIGURES
from ..spacecraft.propulsion import series_spacecraft
from ..varmass_metrics import velocity_frame
from . import common
from . import compare_variable_mass_analysis as analysis
from . import compare_variable_mass_experiments as experiments
from .compare_variable_mass_experiments import experiment_cases  # noqa: F401  (the scenario API)
from .parameters import Param, at_defaults as _at_defaults, check_whole_multiple, common_parameters, validator

NAME = "scenarioCompareVariableMass"

#: the circular orbit of the series (argument of latitude 85.3 deg as the true anomaly); every
#: step recorded: the slosh maxima Basilisk documents are over every step (1 s samples miss 3 % of them)
PARAMETERS: list[Param] = common_parameters(dt=0.05, record_dt=0.05, eccentricity=0.0, arg_periapsis_deg=0.0,
                                            true_anomaly_deg=85.3) + [
    Param("duration_s", 900.0, "s", "burn duration, a whole multiple of record_dt", low=0.0, low_open=True),
    Param("use_thruster", True, kind="bool", doc="thrust on (False: no thrust, the same mass flow as a leak)"),
    Param("first_stage_zero_flow", True, kind="bool",
          doc="Basilisk's zero mass flow at the first derivative evaluation, on both engines"),
    Param("mujoco_gravity", "per_body", kind="str", choices=CHOICES["mujoco_gravity"],
          doc="MuJoCo's gravity: at every body's CoM (physical) or the field at the system CoM (the BSM's)"),
]
#: case label -> runtime-table row
TIMED = {"main": lambda p: f"Variable-mass burn ({p['duration_s']:g} s, dt={p['dt']:g} s)"}
TIMING_HEADER = "Case"
#: the mass budget: 18000 RK4 updates of five masses <= 1000 kg, 18000 x 5 x ulp(1000 kg) [kg]
MASS_BUDGET_KG = 1e-8
#: BSM vs MuJoCo with the same (uniform) gravity: the round-off floor over the burn [rad]
SAME_MODEL_ATTITUDE_RAD = 1e-9


def _check(p: dict[str, Any]) -> None:
    check_whole_multiple(p, "duration_s", "record_dt")


validate_parameters = validator(PARAMETERS, _check)


def initial_state(p: dict[str, Any]) -> InitialState:
    """The system CoM on the initial orbit, body z along v and y along r x v, omega = (0, n, 0)."""
    r, v = common.initial_orbit_state(p["mu"], common.orbit_elements(p))
    sigma = quaternion_to_mrp(dcm_to_quaternion(velocity_frame(r, v)[0]))
    n = math.sqrt(p["mu"] / p["semi_major_axis_m"] ** 3)
    return InitialState(r, v, sigma, np.array([0.0, n, 0.0]))


def cases(p: dict[str, Any]) -> dict[str, VarMassCase]:
    """One case: the burn (or the leak) on both engines."""
    grid = TimeGrid.from_horizon(p["dt"], p["duration_s"], p["record_dt"], horizon_name="duration_s")
    return {"main": VarMassCase(series_spacecraft(p["use_thruster"]), initial_state(p), grid, as_gravity(p["mu"]),
                                name="main", first_stage_zero_flow=p["first_stage_zero_flow"],
                                options=EngineOptions(mujoco_gravity=p["mujoco_gravity"], mujoco_frame="com_relative"))}


def summarize(p: dict[str, Any], cases: dict, trajectories: dict) -> dict[str, Any]:
    """The series' metrics per engine, the mass budget and the cross-engine differences
    (:func:`.compare_variable_mass_analysis.burn_summary`), then the experiments."""
    s = analysis.burn_summary(p, cases["main"], trajectories["main"])
    return {**s, "experiments": experiments.summarize(p, cases, trajectories, s["bsm"])}


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``orbit``, ``fuelMass``, ``rate``, ``slosh``, ``attDiff``."""
    from .compare_variable_mass_figures import plot_results

    runs = trajectories["main"]
    return plot_results(p["mu"], runs["bsm"].extras["history"], runs["mujoco"].extras["history"],
                        trajectories["other_gravity"]["mujoco"].extras["history"],
                        summary["experiments"]["other_gravity"]["mujoco_gravity"])


def at_defaults(p: dict[str, Any]) -> bool:
    """True when every parameter that changes our BSM has its default (MuJoCo's gravity aside)."""
    return _at_defaults(PARAMETERS, p, ignore=("mujoco_gravity",))


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound).

    * mass budget: each engine's final mass is the initial mass minus the integral of the
      flow to :data:`MASS_BUDGET_KG` (round-off of 18000 RK4 updates), and the engines' mass
      histories are identical (the same depletion law, the same arithmetic;
      :func:`.compare_variable_mass_analysis.check_mass_budget`);
    * with the same (uniform) gravity the engines' attitudes agree to
      :data:`SAME_MODEL_ATTITUDE_RAD`, so a larger per-body difference is the gravity model;
    * at the defaults our BSM reproduces Basilisk's documented figures to the digits they are
      quoted to (:data:`~dyncompare.reference.documented.VARIABLE_MASS_FIGURES`; the 1e-9 agreement with a live Basilisk run is the
      validation tests').
    """
    analysis.check_mass_budget(summary, MASS_BUDGET_KG)
    common.require("BSM vs MuJoCo, uniform gravity, attitude [rad]", experiments.uniform_gravity_attitude(summary, p),
                   SAME_MODEL_ATTITUDE_RAD)
    if at_defaults(p):
        for key, (want, tol) in BASILISK_FIGURES.items():
            common.require(f"BSM {key} vs Basilisk {want}", abs(summary["bsm"][key] - want), tol)
        want, tol = VARIABLE_MASS_COMPONENT_FIGURES["com_shift_z_m"]
        common.require(f"BSM CoM shift z vs Basilisk {want} m", abs(summary["bsm"]["com_shift_B_m"][2] - want), tol)
    common.require_sample_count(summary["n_samples"], common.sample_count(summary["tf_s"], p["record_dt"]))


run, bench = common.entry_points(__name__)
