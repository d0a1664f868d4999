"""scenarioCompareParetoFlexPanels: work-precision near the stability limit.

The FlexPanels model (:mod:`dyncompare.scenarios.compare_flex_panels`) at ``n_segments`` =
16: a 600 kg hub, diag(400, 380, 360) kg m^2, with two 60 kg, 3 m arrays, each a chain of N
rigid segments (segment mass 60/N, half-length 1.5/N m) on root hinges at (+-0.8, 0, 0) m
with ``dcm_HB = I`` (both toward -x), every joint a light spring-damper (``panel_k`` 120
N m/rad, ``panel_c`` 0.05 N m s/rad), the root segments at 8 deg, hub rate [0.010, -0.020,
0.015] rad/s; horizon 10 s.

The fixed-step lists extend Basilisk's (rk2 1e-3 ... 3e-4, rk4 2.5e-3 ... 5e-4) to larger
steps until each scheme stops: RK2 diverges, RK4 is refused by the case's own stability
check beyond its limit for the fastest joint mode (reported as refused, never run).
Basilisk's rk2 3e-4 point is replaced by 2.5e-4: 10 s is not a whole number of 300 us
steps, and this study refuses such a step (Basilisk ran it to 9.9999 s and reported the
t = 0 sample as the final state, 0.267 rad).
"""

from __future__ import annotations

from typing import Any

from ..case import Case, TimeGrid
from ..scenarios import compare_flex_panels
from ..scenarios.parameters import Param
from ..scenarios.spacecraft_models import chain_case
from . import pareto, pareto_module
from .pareto import Config

NAME = "scenarioCompareParetoFlexPanels"

#: Basilisk's defective point: 10 s is not a whole number of these steps
BASILISK_DEFECT = ("rk2", 3.0e-4, 0.267)
#: the RK2 step of this study in its place (10 s / 250 us = 40000 steps)
BASILISK_DEFECT_REPLACEMENT_S = 2.5e-4

PARAMETERS = pareto.sweep_parameters(
    tf=10.0,
    euler_dts=[],
    rk2_dts=[5e-3, 4e-3, 2.5e-3, 2e-3, 1e-3, 8e-4, 5e-4, 2.5e-4],
    rk4_dts=[1.6e-2, 1.25e-2, 1e-2, 5e-3, 2.5e-3, 2e-3, 1e-3, 5e-4],
    adaptive_dt=0.1,
    rkf45_tols=[1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
    rkf78_tols=[1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
    compare_workers=[],
    basilisk_configs="basilisk_sweep",  # Basilisk's BSM took 522 s over its own list at 10 s
    basilisk_tf=1.0,
) + [
    Param("n_segments", 16, "-", "segments per array", kind="int", low=1, high=64),
    Param("panel_k", 120.0, "N m/rad", "stiffness of every joint", low=0.0, low_open=True),
    Param("panel_c", 0.05, "N m s/rad", "damping of every joint", low=0.0),
]

#: [Basilisk] final attitude error at 10 s of Basilisk's BSM (Basilisk's series)
BASILISK_ATTITUDE = {
    Config("rk4", 2.5e-3).key: 3.52e-10, Config("rk4", 5e-4).key: 1.25e-12,
    Config("rkf45", 0.1, 1e-4).key: 6.5e-8, Config("rkf45", 0.1, 1e-12).key: 6.3e-14,
    Config("rkf78", 0.1, 1e-6).key: 8.9e-11, Config("rkf78", 0.1, 1e-12).key: 3.8e-15,
}
BASILISK = {
    "source": pareto.BASILISK_SOURCE,
    "reference_floor_rad": 5.9e-15,
    "references_cross_engine_attitude_rad": 1.6e-14,
    "frontier": "adaptive only",
    "sweep_wall_s": {"total": 650.0, "bsm": 522.0, "mjscene": 128.0},
    "diverged": [],
    "rk2_3e-4_reported_rad": BASILISK_DEFECT[2],
}


def flex_panels_parameters(p: dict[str, Any]) -> dict[str, Any]:
    """scenarioCompareFlexPanels' parameters with this study's joints (``panel_k``,
    ``panel_c``) and segment count; the rest at its defaults (both chains toward -x)."""
    return compare_flex_panels.validate_parameters(panel_k=p["panel_k"], panel_c=p["panel_c"],
                                                   n_segments_list=[p["n_segments"]], panel_layout="toward_minus_x")


def base_case(p: dict[str, Any]) -> Case:
    """The flexible spacecraft of scenarioCompareFlexPanels (:func:`~dyncompare.scenarios.spacecraft_models.chain_case`
    of its parameters) on the reference configuration
    (rkf78 at ``adaptive_dt``, ``reference_tol``), final state recorded only; the system CoM
    at rest at the origin."""
    grid = TimeGrid.from_horizon(p["adaptive_dt"], p["tf"], None)
    return chain_case(flex_panels_parameters(p), p["n_segments"], grid, integrator="rkf78", tol=p["reference_tol"],
                      name=f"pareto flex panels N={p['n_segments']}")


def horizon_defect(p: dict[str, Any]) -> dict[str, Any]:
    """What this study does with Basilisk's rk2 3e-4 point (refuses it, naming dt)."""
    scheme, dt, reported = BASILISK_DEFECT
    try:
        n = pareto.check_horizon(p["tf"], dt, "rk2_dts")
        return {"scheme": scheme, "dt_s": dt, "tf_s": p["tf"], "status": "whole number of steps", "n_steps": n}
    except ValueError as exc:
        return {"scheme": scheme, "dt_s": dt, "tf_s": p["tf"], "status": "refused", "message": str(exc),
                "basilisk_reported_rad": reported,
                "note": "Basilisk ends this run after floor(tf/dt) steps, short of tf, and its tf recorder holds only "
                        "t = 0; this study refuses a step that does not divide the horizon, so the point is "
                        "replaced by rk2 dt = "
                        f"{BASILISK_DEFECT_REPLACEMENT_S:g} s"}


#: Basilisk's own configurations (its rk2 3e-4 point, which ends early there, excluded)
BASILISK_SWEEP = tuple(
    [Config("rk2", dt).key for dt in (1e-3, 8e-4, 5e-4)] + [Config("rk4", dt).key for dt in (2.5e-3, 2e-3, 1e-3, 5e-4)]
    + [Config("rkf45", 0.1, tol).key for tol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)]
    + [Config("rkf78", 0.1, 10.0**-k).key for k in range(6, 13)])
#: why RK4's fitted order is reported and not checked here
RK4_ORDER_NOTE = ("RK4's final-time attitude error on the flexible arrays is not a single power of dt between the "
                  "reference floor and the stability limit (the local slopes between neighbouring steps are listed); "
                  "its order is reported, not checked")

STUDY = pareto.Study(
    name=NAME, module=__name__, parameters=PARAMETERS, base_case=base_case,
    model_keys=("tf", "n_segments", "panel_k", "panel_c"), basilisk_attitude=BASILISK_ATTITUDE, basilisk=BASILISK,
    eval_cost_s={"bsm": 8e-6, "mujoco": 15e-6}, adaptive_steps_scale=1.1, no_divergence=False,
    order_checked=("rk2",), basilisk_sweep=BASILISK_SWEEP,
    notes={"basilisk_horizon_defect": horizon_defect, "stability_wall_schemes": ("rk2", "rk4"),
           "order_note": RK4_ORDER_NOTE},
)


#: the scenario-style functions of the study (:mod:`.pareto_module`)
validate_parameters, run, check = pareto_module.functions(STUDY)
