"""The compact floor ensemble of scenarioCompareOrbitMultibody: the floor of Part A as a random process.

The compact regime's BSM-vs-MuJoCo attitude floor is one draw of a random process. The
ensemble runs the compact regime, on both engines and with the scenario's engine options,
from ``floor_ensemble_draws`` initial rates one ulp apart (:mod:`.floors`) over
``floor_ensemble_orbits`` orbits (:func:`ensemble_horizon`), and MuJoCo alone from the first
:data:`COM_RELATIVE_DRAWS` of them in the ``com_relative`` frame: the floor's statistics and
each engine's sensitivity to those ulps (:func:`compact_floor_ensemble`).
"""

from __future__ import annotations

import math
from typing import Any

from .. import metrics
from ..case import Case, TimeGrid
from .common import orbit_elements, orbit_period
from .compare_orbit_multibody_gravity import options
from .floors import MAX_DRAWS, floor_stats, ulp_cases
from .parameters import Param, check_horizon

#: the notebook parameters of the ensemble
PARAMETERS: list[Param] = [
    Param("floor_ensemble_draws", 16, "-", "one-ulp perturbations of omega0_B in the compact floor ensemble",
          kind="int", low=2, high=MAX_DRAWS),
    Param("floor_ensemble_orbits", 0.5, "-", "horizon of each ensemble run in orbit periods (shorter than n_orbits "
          "to keep the ensemble cheap)", low=0.0, low_open=True),
]
#: com_relative draws for MuJoCo's one-ulp sensitivity in that frame (few: it is tiny and tight)
COM_RELATIVE_DRAWS = 4


def check_parameters(p: dict[str, Any]) -> None:
    """The ensemble horizon holds at least one sample (``ValueError`` naming ``floor_ensemble_orbits``)."""
    check_horizon(p, "floor_ensemble_orbits", ensemble_horizon(p), "the ensemble horizon")


def ensemble_horizon(p: dict[str, Any]) -> float:
    """``dt * floor(floor_ensemble_orbits * period / dt)`` [s], at most the scenario's horizon."""
    period = orbit_period(p["mu"], orbit_elements(p))
    return p["dt"] * math.floor(min(p["floor_ensemble_orbits"], p["n_orbits"]) * period / p["dt"])


def _draw_label(k: int, frame: str | None = None) -> str:
    return f"compact/ulp{k:02d}" + ("" if frame is None else f"/mujoco/{frame}")


def ensemble_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The draws of the compact regime of ``cases`` over :func:`ensemble_horizon`, their first
    :data:`COM_RELATIVE_DRAWS` on MuJoCo in the com_relative frame, and the unperturbed case
    over that horizon (when it is not the scenario's own, and in that frame)."""
    main = options(p)
    out: dict[str, Case] = {}
    compact = cases["compact"]
    grid = TimeGrid.from_horizon(p["dt"], ensemble_horizon(p), p["record_dt"], horizon_name="floor_ensemble_orbits")
    com_relative = main.replace(mujoco_frame="com_relative")
    for k, draw in enumerate(ulp_cases(compact, p["floor_ensemble_draws"], _draw_label, grid=grid,
                                       options=main).values()):
        out[_draw_label(k)] = draw
        if k < COM_RELATIVE_DRAWS and main.mujoco_frame != "com_relative":
            out[_draw_label(k, "com_relative")] = draw.replace(options=com_relative, engines=("mujoco",),
                                                               name=_draw_label(k, "com_relative"))
    if (grid.n_steps, grid.record_every) != (compact.grid.n_steps, compact.grid.record_every):
        # the unperturbed case over the ensemble horizon
        out["compact/nominal"] = compact.replace(grid=grid, options=main, name="compact/nominal")
    if main.mujoco_frame != "com_relative":
        out["compact/nominal/mujoco/com_relative"] = compact.replace(grid=grid, options=com_relative,
                                                                     engines=("mujoco",))
    return out


def compact_floor_ensemble(p: dict[str, Any], trajectories: dict) -> dict[str, Any]:
    """The ``compact_floor_ensemble`` block: the compact BSM-vs-MuJoCo attitude floor (max over
    the ensemble horizon ``horizon_s``) of every one-ulp draw (``median``, ``min``, ``max``,
    ``n``, ``values``), the same for the unperturbed case over that horizon, and each
    engine's one-ulp sensitivity (a draw against the unperturbed run)."""
    n = p["floor_ensemble_draws"]
    nominal = trajectories.get("compact/nominal", trajectories["compact"])
    draws = [trajectories[_draw_label(k)] for k in range(n)]
    block = floor_stats((d["bsm"], d["mujoco"]) for d in draws)
    block["horizon_s"] = float(nominal["bsm"].final.t_s[-1])
    block["nominal_rad"] = metrics.max_difference(nominal["bsm"], nominal["mujoco"], "attitude")
    block["mujoco_ulp_sensitivity_rad"] = floor_stats((d["mujoco"], nominal["mujoco"]) for d in draws)
    block["bsm_ulp_sensitivity_rad"] = floor_stats((d["bsm"], nominal["bsm"]) for d in draws)
    if p["mujoco_frame"] != "com_relative":
        ref = trajectories["compact/nominal/mujoco/com_relative"]["mujoco"]
        block["com_relative_ulp_sensitivity_rad"] = floor_stats(
            (trajectories[_draw_label(k, "com_relative")]["mujoco"], ref) for k in range(min(n, COM_RELATIVE_DRAWS)))
    else:
        block["com_relative_ulp_sensitivity_rad"] = block["mujoco_ulp_sensitivity_rad"]
    return block
