"""The experiments of scenarioCompareVariableMass: the causes of the cross-engine differences.

Two runs beside the scenario's burn, each on one of our engines (picked up by
:func:`dyncompare.scenarios.common.run`; Basilisk's engines do not have the options):
MuJoCo with the other gravity model (per body against the field at the system CoM), which
isolates the gravity model from the formulations, and the BSM with the other first-stage
mass flow (Basilisk's zero flow at the first derivative evaluation, or not), which gives
that lag's share of the burn metrics.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from .. import metrics
from ..case.options import CHOICES
from ..case.varmass import VarMassCase
from ..varmass_metrics import burn_metrics

#: the burn metrics whose change under the other first-stage flow is reported
LAG_METRICS = ("propellant_used_kg", "semi_major_axis_rise_m", "speed_change_m_s", "angle_to_velocity_frame_rad")


def experiment_cases(p: dict[str, Any], cases: dict[str, VarMassCase]) -> dict[str, VarMassCase]:
    """MuJoCo with the other gravity model, the BSM with the other first-stage flow (the
    scenario's ``main`` case otherwise)."""
    main = cases["main"]
    other = next(g for g in CHOICES["mujoco_gravity"] if g != p["mujoco_gravity"])
    return {"other_gravity": main.replace(options=dataclasses.replace(main.options, mujoco_gravity=other),
                                          engines=("mujoco",), name=f"MuJoCo, gravity {other}"),
            "other_lag": main.replace(first_stage_zero_flow=not main.first_stage_zero_flow, engines=("bsm",),
                                      name="BSM, other first-stage flow")}


def summarize(p: dict[str, Any], cases: dict, trajectories: dict, bsm_metrics: dict[str, Any]) -> dict[str, Any]:
    """The ``experiments`` block: the other gravity's BSM-vs-MuJoCo attitude difference (max)
    [rad] and angle to the velocity frame [rad]; the other flow's change of
    :data:`LAG_METRICS` against the scenario's BSM (``bsm_metrics``, its burn metrics)."""
    isp = cases["main"].spacecraft.thruster.isp
    h_bsm = trajectories["main"]["bsm"].extras["history"]
    h_other = trajectories["other_gravity"]["mujoco"].extras["history"]
    att_other = metrics.attitude_difference(h_bsm.sigma_BN, h_other.sigma_BN)
    m_lag = burn_metrics(trajectories["other_lag"]["bsm"].extras["history"], p["mu"], isp)
    return {
        "other_gravity": {"mujoco_gravity": cases["other_gravity"].options.mujoco_gravity,
                          "attitude_max_rad": float(att_other.max()),
                          "angle_to_velocity_frame_rad":
                              burn_metrics(h_other, p["mu"], isp)["angle_to_velocity_frame_rad"]},
        "other_lag": {"first_stage_zero_flow": cases["other_lag"].first_stage_zero_flow,
                      **{f"{k}_change": m_lag[k] - bsm_metrics[k] for k in LAG_METRICS}},
    }


def uniform_gravity_attitude(summary: dict[str, Any], p: dict[str, Any]) -> float:
    """The largest BSM-vs-MuJoCo attitude difference with uniform gravity [rad]: the scenario's
    own when its ``mujoco_gravity`` is ``uniform``, else that of the other-gravity run."""
    if p["mujoco_gravity"] == "uniform":
        return summary["cross_engine"]["attitude_max_rad"]
    return summary["experiments"]["other_gravity"]["attitude_max_rad"]
