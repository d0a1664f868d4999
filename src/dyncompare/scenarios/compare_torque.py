"""scenarioCompareTorque: one free rigid body under a constant body torque, orbiting and at rest.

Both engines integrate the same torque-driven rigid body twice: ``orbiting`` (default orbit,
point-mass gravity) and ``at_rest`` (origin, zero velocity, no gravity). The BSM's attitude
equations never see the orbital state, so its two attitude histories are bit-identical;
MuJoCo's free-joint bias force is formed from the orbital velocity and carries round-off
of order ``eps m |v|^2``, which leaves a ~1e-6 rad difference that does not shrink with dt.
Each engine's inertial angular momentum is checked against
``H(t) = H0 + integral of [NB(t)] L_B dt`` taken along its own attitude history.

The floor is one draw of a random process; the experiments (:mod:`.compare_torque_experiments`)
give it an ensemble of one-ulp draws at four steps, and run MuJoCo orbiting in the
``com_relative`` frame, where the floor is gone.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..case import Case, Inputs, InitialState, TimeGrid, as_gravity
from ..spacecraft import Hub, Spacecraft
from ..spacecraft.description import check_inertia
from . import common
from .common import initial_orbit_state, orbit_elements, require, require_sample_count, require_true
from . import compare_torque_analysis as analysis
from . import compare_torque_experiments as experiments
from .compare_torque_experiments import check_floor_ensemble, experiment_cases  # noqa: F401  (the scenario API)
from .parameters import Param, check_whole_multiple, common_parameters, validator

NAME = "scenarioCompareTorque"
#: the two cases of the scenario (also the ``bench`` regimes), with their table labels
CASES = {"orbiting": "Orbiting", "at_rest": "At rest"}
TIMED = common.fixed_rows(CASES)
TIMING_HEADER = "Case"

PARAMETERS: list[Param] = common_parameters(dt=0.1, record_dt=1.0) + [
    Param("mass", 750.0, "kg", "body mass", low=0.0, low_open=True),
    Param("inertia_diag", [900.0, 800.0, 600.0], "kg m^2", "principal inertia about the CoM",
          kind="list", length=3, low=0.0, low_open=True),
    Param("torque_B", [0.2, -0.3, 0.4], "N m", "constant external torque, body frame", kind="list", length=3),
    Param("omega0_B", [0.02, -0.01, 0.03], "rad/s", "initial body rate (attitude identity)", kind="list", length=3),
    Param("tf", 600.0, "s", "horizon, a whole multiple of record_dt", low=0.0, low_open=True),
]


def _check(p: dict[str, Any]) -> None:
    check_inertia("inertia_diag", p["inertia_diag"])
    check_whole_multiple(p, "tf", "record_dt")


validate_parameters = validator(PARAMETERS, _check)


def _case(p: dict[str, Any], motion: str, dt: float, every_step: bool = False, engines=("bsm", "mujoco")) -> Case:
    """``orbiting``: the parameters' orbit and ``mu``; ``at_rest``: origin, zero velocity, no
    gravity; ``coasting`` (diagnostic): origin, the orbit's initial velocity, no gravity."""
    r0, v0 = initial_orbit_state(p["mu"], orbit_elements(p))
    r, v, mu = {"orbiting": (r0, v0, p["mu"]), "at_rest": (np.zeros(3), np.zeros(3), 0.0),
                "coasting": (np.zeros(3), v0, 0.0)}[motion]
    grid = TimeGrid.from_horizon(dt, p["tf"], dt if every_step else p["record_dt"])
    sc = Spacecraft(Hub(p["mass"], np.diag(p["inertia_diag"])))
    return Case(sc, InitialState(r, v, omega_BN_B=p["omega0_B"]), grid, as_gravity(mu),
                Inputs.build(0, 0, torque_B=p["torque_B"]), engines=engines, name=motion)


def cases(p: dict[str, Any]) -> dict[str, Case]:
    """Both motions on both engines; each again with every step recorded (the momentum
    check); MuJoCo at dt/2 and dt/4; MuJoCo coasting."""
    out = {m: _case(p, m, p["dt"]) for m in CASES}
    out.update({f"{m}_fine": _case(p, m, p["dt"], every_step=True) for m in CASES})
    for k in analysis.DT_REFINEMENTS[1:]:
        out.update({f"{m}_dt{k}": _case(p, m, p["dt"] / k, engines=("mujoco",)) for m in CASES})
    out["coasting"] = _case(p, "coasting", p["dt"], engines=("mujoco",))
    return out


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The motion metrics (:func:`.compare_torque_analysis.motion_summary`), then one block
    per motion, with each engine's largest momentum error (:func:`.compare_torque_analysis.momentum_maxima`)."""
    s = analysis.motion_summary(p, cases, trajectories)
    if "orbiting/mujoco/com_relative" in trajectories:  # the experiments (our engines only)
        s.update(experiments.summarize(p, trajectories))
    mom = analysis.momentum_maxima(p, trajectories)
    return {**s, **{m: common.case_summary(trajectories[m], ("attitude", "rate"), **mom[m]) for m in CASES}}


def figures(p: dict[str, Any], trajectories: dict, summary: dict) -> dict[str, Any]:
    """Figures ``rate``, ``motionAttError``, ``attError``, ``momentum`` (the floor ensemble's
    figure is :func:`.compare_torque_figures.plot_floor_ensemble`, drawn by the notebook)."""
    from .compare_torque_figures import plot_results

    main = {m: trajectories[m] for m in CASES}
    return plot_results(main, analysis.momentum(p, trajectories), analysis.motion_by_dt(p, trajectories),
                        trajectories["coasting"]["mujoco"])


def check(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The physics checks (``CheckFailed`` naming the check, the value and the bound):

    1. the BSM's attitude and rate histories are bit-identical orbiting and at rest;
    2. MuJoCo's differ by a round-off amount, between 1e-10 and 1e-4 rad;
    3. that amount is round-off, not truncation, judged on the ensemble of one-ulp draws
       (:func:`.compare_torque_experiments.check_floor_ensemble`); in the com_relative frame it is gone (below 1e-3 of
       the ensemble median at dt);
    4. both engines' angular momentum follows the analytic H(t) within 1e-6 relative
       (scaled by (dt/0.1 s)^4 for coarser steps), and at rest within 1e-7
       (:func:`.compare_torque_analysis.check_momentum`).
    """
    require_true("BSM orbiting vs at rest bit-identical", summary["bsm_motion_identical"])
    require("BSM orbiting vs at rest [rad]", summary["bsm_motion_attitude_max_rad"], np.nextafter(0.0, 1.0))
    require("MuJoCo orbiting vs at rest [rad]", summary["mujoco_motion_attitude_max_rad"], 1e-4, above=1e-10)
    require("MuJoCo coasting vs at rest [rad]", summary["mujoco_coasting_attitude_max_rad"], 1e-4, above=1e-10)
    check_floor_ensemble(summary)
    for dt, f in summary["mujoco_motion_attitude_max_rad_by_dt"].items():
        require(f"MuJoCo orbiting vs at rest at dt = {dt} s [rad]", f, 1e-4, above=1e-10)
    analysis.check_momentum(summary, p)
    for m in CASES:
        require_sample_count(summary[m]["n_samples"], common.sample_count(p["tf"], p["record_dt"]))


run, bench = common.entry_points(__name__)
