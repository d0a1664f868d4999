"""scenarioCompareRwPanels: the wheel-and-panel spacecraft free floating, both engines.

The multibody spacecraft of scenarioCompareOrbitMultibody (hub, three motor-driven
reaction wheels, two spring-damper panels), at the origin with zero CoM velocity and no
gravity. Without orbital speed the two formulations must agree to round-off; what remains
at the defaults is the one deliberate model difference, the 3e-6 kg the MuJoCo wheel bodies
carry and the BSM's balanced wheels do not (checked by a run with near-massless wheels).

Both panels extend toward -x from their hinges by default (``panel_layout =
"toward_minus_x"``), as in Basilisk's script of the same name; ``"outboard"`` is the
layout this scenario had before (and scenarioCompareOrbitMultibody keeps).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..case import Case, TimeGrid
from . import common
from .common import require, require_above, require_maxima, require_sample_count, sample_count
from .parameters import FREE_FLOATING, Param, at_defaults, check_whole_multiple, common_parameters, validator
from .spacecraft_models import check_spacecraft_parameters, multibody_case, spacecraft_parameters, wheel_mass_fraction

NAME = "scenarioCompareRwPanels"
#: wheel-body mass [kg] of the diagnostic run that removes the wheel-mass model difference
NEAR_MASSLESS_WHEEL_KG = 1.0e-12
TIMED = {"main": lambda p: f"Free floating ({p['tf']:g} s, dt={p['dt']:g} s)"}
TIMING_HEADER = "Case"
#: near-massless wheels: attitude bound in units of eps per layout. Toward -x the system CoM
#: sits 0.17 m off B, the panels shake the hub harder, and the RK4 truncation errors of the
#: two attitude parameterizations (MRP, quaternion) differ by more than round-off: measured
#: 9.9e-13, 6.9e-14, 1.5e-14 rad over 30 s at dt = 0.02, 0.01, 0.005 s (dt^4), 1.0e-12 rad
#: over the default 120 s (outboard: 5e-15 rad)
NEAR_MASSLESS_ATTITUDE_UNITS = {"toward_minus_x": 2e4, "outboard": 5e3}
#: measured cross-engine maxima at the defaults, per layout, as bounds (about 10x the level;
#: toward -x: attitude 1.2e-10 rad, rate and wheel speed 1.2e-10 rad/s, hinge 3.2e-10 rad,
#: the wheel-mass model difference acting through the 0.17 m CoM offset)
DEFAULT_BOUNDS = {
    "toward_minus_x": {"attitude_max_rad": 1e-9, "rate_max_radps": 1e-9, "wheel_speed_max_radps": 1e-9,
                       "panel_theta_max_rad": 5e-9},
    "outboard": {"attitude_max_rad": 1e-10, "rate_max_radps": 5e-12, "wheel_speed_max_radps": 5e-12,
                 "panel_theta_max_rad": 5e-9},
}

PARAMETERS: list[Param] = common_parameters(dt=0.02, record_dt=0.5) + [
    Param("tf", 120.0, "s", "horizon, a whole multiple of record_dt", low=0.0, low_open=True),
] + spacecraft_parameters(panel_layout="toward_minus_x")  # Basilisk's script: both panels toward -x


def _check(p: dict[str, Any]) -> None:
    check_spacecraft_parameters(p)
    check_whole_multiple(p, "tf", "record_dt")


validate_parameters = validator(PARAMETERS, _check, FREE_FLOATING)


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """The free flyer on both engines, and MuJoCo again with near-massless wheel bodies (the
    BSM's balanced wheels carry no mass at all)."""
    grid = TimeGrid.from_horizon(p["dt"], p["tf"], p["record_dt"])
    return {"main": multibody_case(p, True, grid, name="free floating"),
            "massless_wheels": multibody_case({**p, "rw_mass": NEAR_MASSLESS_WHEEL_KG}, True, grid, engines=("mujoco",),
                                              name="near-massless MuJoCo wheels")}


def cross_engine_metrics(bsm, mj) -> dict[str, float]:
    """Maximum BSM-vs-MuJoCo differences of hub attitude, hub rate, wheel speeds, hinge angles.

    ``cross_engine_panel_theta_max_rad`` is the larger difference of either panel;
    ``panel_angle_error_max_rad`` is Basilisk's ``panelAngleErrorMax``, the norm over both
    panels per sample (up to sqrt(2) larger): only the latter is comparable with
    Basilisk's figure.
    """
    return {**metrics.max_differences(bsm, mj, ("attitude", "rate", "wheel_speed", "panel_theta")),
            **metrics.max_differences(bsm, mj, ("panel_angle_error",), prefix="")}


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """Cross-engine maxima, the wheel-mass diagnostic, the hinge amplitude, final states."""
    bsm, mj = trajectories["main"]["bsm"], trajectories["main"]["mujoco"]
    massless = trajectories["massless_wheels"]["mujoco"]
    return common.case_summary(
        trajectories["main"], tf_s=float(bsm.t_s[-1]), **cross_engine_metrics(bsm, mj),
        wheel_mass_fraction=wheel_mass_fraction(cases["main"].spacecraft),
        near_massless_wheels={"rw_mass_kg": NEAR_MASSLESS_WHEEL_KG, **cross_engine_metrics(bsm, massless)},
        panel_theta_amplitude_rad=float(np.abs(bsm.panel_theta).max()))


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``rate``, ``panels``, ``attError``."""
    from .compare_rw_panels_figures import plot_results

    t = trajectories
    return plot_results(t["main"]["bsm"], t["main"]["mujoco"], t["massless_wheels"]["mujoco"], p["rw_mass"],
                        NEAR_MASSLESS_WHEEL_KG)


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound): with
    near-massless MuJoCo wheels the engines agree to round-off (bounds in units of the
    machine epsilon, grown with the horizon and dt^4); at the given wheel mass the hinge
    difference is the wheel-mass model difference; at the defaults (either ``panel_layout``)
    the measured agreement."""
    eps = np.finfo(float).eps
    growth = max(1.0, (p["tf"] / 120.0) ** 2) * max(1.0, (p["dt"] / 0.02) ** 4)
    nm = summary["near_massless_wheels"]
    units = {"attitude_max_rad": NEAR_MASSLESS_ATTITUDE_UNITS[p["panel_layout"]], "rate_max_radps": 1e2,
             "wheel_speed_max_radps": 1e4, "panel_theta_max_rad": 1e2}
    require_maxima("near-massless wheels", nm, {key: u * eps * growth for key, u in units.items()})
    model_bound = 3.0 * summary["wheel_mass_fraction"] * summary["panel_theta_amplitude_rad"]
    require("hinge difference within the wheel-mass model bound [rad]", summary["cross_engine_panel_theta_max_rad"],
            model_bound + 1e2 * eps * growth)
    if p["rw_mass"] > 1e3 * nm["rw_mass_kg"]:
        require_above("hinge difference above 1e3 x its near-massless value [rad]",
                      summary["cross_engine_panel_theta_max_rad"], 1e3 * nm["cross_engine_panel_theta_max_rad"])
    if at_defaults(PARAMETERS, p, ignore=("panel_layout",)):
        require_maxima(f"defaults ({p['panel_layout']})", summary, DEFAULT_BOUNDS[p["panel_layout"]])
    require_sample_count(summary["n_samples"], sample_count(p["tf"], p["record_dt"]))


run, bench = common.entry_points(__name__)
