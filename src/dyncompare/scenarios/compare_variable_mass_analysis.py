"""The analysis of scenarioCompareVariableMass: each engine's burn reduced to the series' metrics.

From the ``main`` runs: each engine's burn metrics (:func:`~dyncompare.varmass_metrics.burn_metrics`),
the mass budget (each engine's final mass against the initial mass minus the integral of
the flow) and the engines against each other (:func:`~dyncompare.varmass_metrics.burn_differences`);
:func:`check_mass_budget` judges the budget and the identity of the two mass histories.
"""

from __future__ import annotations

from typing import Any

from ..case.varmass import VarMassCase
from ..varmass_metrics import burn_differences, burn_metrics
from .common import require, require_true


def burn_summary(p: dict[str, Any], main: VarMassCase, runs: dict) -> dict[str, Any]:
    """``n_samples``, ``tf_s`` [s], ``mass_flow_kg_s`` [kg/s], the burn metrics per engine
    (``bsm``, ``mujoco``), ``mass_budget`` (the expected final mass and each engine's residual
    [kg], from the state after the last step) and ``cross_engine`` of the run ``main``
    (``runs``: its trajectory per engine)."""
    h = {e: runs[e].extras["history"] for e in ("bsm", "mujoco")}
    m_end = main.expected_final_mass
    m = {e: burn_metrics(h[e], p["mu"], main.spacecraft.thruster.isp) for e in h}
    return {
        "n_samples": runs["bsm"].n_samples,
        "tf_s": main.grid.tf,
        "mass_flow_kg_s": main.spacecraft.mass_flow,
        **m,
        "mass_budget": {"expected_final_kg": m_end,
                        **{f"{e}_residual_kg": float(runs[e].final.extras["history"].m_total[0] - m_end) for e in h}},
        "cross_engine": burn_differences(h["bsm"], h["mujoco"], m["bsm"], m["mujoco"]),
    }


def check_mass_budget(summary: dict[str, Any], bound_kg: float) -> None:
    """Each engine's final mass within ``bound_kg`` [kg] of the budget, and the engines' system
    and tank mass histories identical (``CheckFailed`` naming the check)."""
    for e in ("bsm", "mujoco"):
        require(f"{e} mass budget [kg]", abs(summary["mass_budget"][f"{e}_residual_kg"]), bound_kg)
    cross = summary["cross_engine"]
    same = cross["mass_max_abs_kg"] == 0.0 and cross["tank_mass_max_abs_kg"] == 0.0
    require_true("BSM vs MuJoCo mass identical", same, f"max |dm| {cross['mass_max_abs_kg']!r} kg")
