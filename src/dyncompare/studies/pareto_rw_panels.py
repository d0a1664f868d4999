"""scenarioCompareParetoRwPanels: work-precision of the integrator family on the
wheel-and-panel free flyer (Basilisk's series), both engines.

The spacecraft of scenarioCompareRwPanels at its defaults (hub 600 kg, three motor-driven
wheels, two 50 kg spring-damper panels) with **both panels toward -x** (``dcm_HB = I`` for
both, Basilisk's script of this study; the +x panel folds back across the hub), free
floating with the system CoM at rest at the origin, over ``tf`` = 30 s. The sweep is
Basilisk's: Euler, RK2, RK4 over six steps each, RKF45 and RKF78 at a 0.5 s macro step
over their tolerance ladders; every engine against its own rkf78 reference at tolerance
1e-13 (:mod:`.pareto`).
"""

from __future__ import annotations

from typing import Any

from ..case import Case, TimeGrid
from ..scenarios import compare_rw_panels
from ..scenarios.spacecraft_models import build_spacecraft, multibody_case
from ..spacecraft import Spacecraft
from . import pareto, pareto_module
from .pareto import Config

NAME = "scenarioCompareParetoRwPanels"

PARAMETERS = pareto.sweep_parameters(
    tf=30.0,
    euler_dts=[0.1, 0.05, 0.02, 0.01, 0.005, 0.002],
    rk2_dts=[0.2, 0.1, 0.05, 0.02, 0.01, 0.005],
    rk4_dts=[0.4, 0.2, 0.1, 0.05, 0.02, 0.01],
    adaptive_dt=0.5,
    rkf45_tols=[1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
    rkf78_tols=[1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
    compare_workers=[1],
)

#: [Basilisk] final attitude error at 30 s of Basilisk's BSM (Basilisk's series)
BASILISK_ATTITUDE = {
    Config("rk4", 0.4).key: 3.97e-4, Config("rk4", 0.2).key: 1.77e-5, Config("rk4", 0.1).key: 8.62e-7,
    Config("rk4", 0.05).key: 4.61e-8, Config("rk4", 0.02).key: 1.06e-9, Config("rk4", 0.01).key: 6.27e-11,
    Config("rk2", 0.2).key: 1.05e-3, Config("rk2", 0.005).key: 1.48e-6,
    Config("euler", 0.1).key: 3.71e-2, Config("euler", 0.002).key: 5.00e-4,
    Config("rkf45", 0.5, 1e-4).key: 2.66e-4, Config("rkf45", 0.5, 1e-8).key: 8.78e-8,
    Config("rkf45", 0.5, 1e-12).key: 3.58e-11,
    Config("rkf78", 0.5, 1e-6).key: 9.19e-8, Config("rkf78", 0.5, 1e-9).key: 2.07e-9,
    Config("rkf78", 0.5, 1e-12).key: 6.22e-12,
}
#: Basilisk's other numbers of this study
BASILISK = {
    "source": pareto.BASILISK_SOURCE,
    "reference_floor_rad": 6.2e-12,
    "references_cross_engine_attitude_rad": 4.7e-11,
    "fitted_orders": {"euler": 1.20, "rk2": 1.85, "rk4": 4.24},
    "mjscene_vs_bsm_relative": {"fixed": [1e-5, 3e-3], "adaptive": [1e-3, 8e-2]},
    "sweep_wall_s": {"total": 19.0, "bsm": 11.3, "mjscene": 7.9},
    "diverged": [],
}


def rw_panels_parameters() -> dict[str, Any]:
    """scenarioCompareRwPanels' parameters at their defaults, both panels toward -x."""
    return compare_rw_panels.validate_parameters(panel_layout="toward_minus_x")


def spacecraft() -> Spacecraft:
    """scenarioCompareRwPanels' spacecraft at its defaults with both panels toward -x
    (``dcm_HB = I`` for both)."""
    return build_spacecraft(rw_panels_parameters(), True)


def base_case(p: dict[str, Any]) -> Case:
    """The free flyer on the reference configuration (rkf78 at ``adaptive_dt``,
    ``reference_tol``), final state recorded only."""
    grid = TimeGrid.from_horizon(p["adaptive_dt"], p["tf"], None)
    return multibody_case(rw_panels_parameters(), True, grid, integrator="rkf78", tol=p["reference_tol"],
                          name="pareto rw panels")


STUDY = pareto.Study(
    name=NAME, module=__name__, parameters=PARAMETERS, base_case=base_case, model_keys=("tf",),
    basilisk_attitude=BASILISK_ATTITUDE, basilisk=BASILISK, eval_cost_s={"bsm": 2e-6, "mujoco": 5e-6},
    adaptive_steps_scale=0.15, no_divergence=True,
)


#: the scenario-style functions of the study (:mod:`.pareto_module`)
validate_parameters, run, check = pareto_module.functions(STUDY)
