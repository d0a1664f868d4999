"""The experiments of scenarioCompareOrbitMultibody: the cause of Part B, and the floor of Part A.

* **Gravity experiment** (extended regime, :mod:`.compare_orbit_multibody_gravity`): four
  BSM-vs-MuJoCo combinations of gravity model and gravity-gradient torque, and MuJoCo in
  its other frame, attribute Part B's attitude difference to the gravity-gradient torque.
* **Torque along the trajectory** (:mod:`.compare_orbit_multibody_gradient`): that torque on
  a finely sampled run, integrated once and twice, against MuJoCo's momentum and the peak
  difference.
* **Compact floor ensemble** (:mod:`.compare_orbit_multibody_floor`): the compact regime
  from one-ulp-apart initial rates, on both engines.

Every case here is run by our engines only (:func:`experiment_cases`, picked up by
:func:`dyncompare.scenarios.common.run`); Basilisk's engines do not have the options. This
module joins the three: their parameters, cases, JSON blocks (:func:`summarize`) and checks
(:func:`check_experiments`, which judge the cause against the floor).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..case import Case
from . import compare_orbit_multibody_floor as floor_ensemble
from .common import require
from .compare_orbit_multibody_gradient import torque_along_trajectory
from .compare_orbit_multibody_gravity import FINE_LABEL, OPTION_PARAMETERS, check_options, gravity_cases
from .compare_orbit_multibody_gravity import gravity_experiment
from .parameters import Param

#: the notebook parameters of the experiments (defaults: the scenario as Basilisk runs it)
PARAMETERS: list[Param] = OPTION_PARAMETERS + floor_ensemble.PARAMETERS


def check_parameters(p: dict[str, Any]) -> None:
    """The options are accepted values; the ensemble horizon holds at least one sample."""
    check_options(p)
    floor_ensemble.check_parameters(p)


def experiment_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The experiment's cases beyond ``cases`` (the scenario's own, whose runs are reused
    where the options agree): the gravity experiment's single-engine runs and its finely
    recorded BSM run (:func:`.compare_orbit_multibody_gravity.gravity_cases`), then the
    ensemble draws (:func:`.compare_orbit_multibody_floor.ensemble_cases`)."""
    return {**gravity_cases(p, cases), **floor_ensemble.ensemble_cases(p, cases)}


def has_experiments(trajectories: dict) -> bool:
    """True when the experiment's runs are among ``trajectories`` (not on Basilisk's engines)."""
    return FINE_LABEL in trajectories


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The experiment's JSON blocks (``compact_floor_ensemble``, ``gravity_experiment``,
    ``gravity_gradient_along_trajectory``); empty when its runs are absent."""
    if not has_experiments(trajectories):
        return {}
    floor = floor_ensemble.compact_floor_ensemble(p, trajectories)
    return {
        "compact_floor_ensemble": floor,
        "gravity_experiment": gravity_experiment(p, trajectories, floor),
        "gravity_gradient_along_trajectory": torque_along_trajectory(p, cases, trajectories),
    }


# ---------------------------------------------------------------------- checks
def check_experiments(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The checks of the gravity experiment and the floor ensemble (``CheckFailed`` naming the
    check, the value and the bound).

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
