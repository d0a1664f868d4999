"""The analysis of scenarioCompareTorque: what the orbital motion does to each engine's attitude.

From the scenario's trajectories: each engine's inertial angular momentum against the
analytic ``H(t) = H0 + integral of [NB(t)] L_B dt`` (:func:`momentum`, from the every-step
runs), MuJoCo's attitude difference orbiting vs at rest per step ``dt / k``
(:func:`motion_by_dt`), and the motion metrics of the summary (:func:`motion_summary`: the
BSM bit-identical orbiting and at rest, MuJoCo's free-joint bias round-off, MuJoCo coasting);
:func:`check_momentum` judges the momentum errors.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..attitude.momentum import sampled_momentum_errors
from ..case import Case
from .common import require
from .floors import bias_roundoff_estimate

#: the two motions (the scenario's cases)
MOTIONS = ("orbiting", "at_rest")
#: dt divisors of the MuJoCo motion floor study: dt, dt/2, dt/4
DT_REFINEMENTS = (1, 2, 4)


def momentum(p: dict[str, Any], trajectories: dict) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """``{motion: {engine: (t_s, |H - H_analytic| / |H_analytic|)}}`` on the record_dt grid,
    from the every-step runs (the quadrature is then far below the engines' own error)."""
    every = int(round(p["record_dt"] / p["dt"]))
    return {m: sampled_momentum_errors({e: trajectories[f"{m}_fine"][e] for e in ("bsm", "mujoco")},
                                       np.diag(p["inertia_diag"]), p["torque_B"], every) for m in MOTIONS}


def momentum_maxima(p: dict[str, Any], trajectories: dict) -> dict[str, dict[str, float]]:
    """``{motion: {"<engine>_momentum_error_max": largest relative error}}`` of :func:`momentum`."""
    mom = momentum(p, trajectories)
    return {m: {f"{e}_momentum_error_max": float(mom[m][e][1].max()) for e in ("bsm", "mujoco")} for m in MOTIONS}


def motion_by_dt(p: dict[str, Any], trajectories: dict) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """MuJoCo attitude difference orbiting vs at rest per step ``dt / k``: ``{dt: (t_s, rad)}``."""
    out = {}
    for k in DT_REFINEMENTS:
        orb, rest = (trajectories[m if k == 1 else f"{m}_dt{k}"]["mujoco"] for m in MOTIONS)
        out[p["dt"] / k] = (orb.t_s, metrics.attitude_difference(orb.sigma_BN, rest.sigma_BN))
    return out


def motion_summary(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The motion metrics (orbiting vs at rest): the BSM's histories bit-identical, the maxima
    of each engine's difference [rad, rad/s], MuJoCo coasting vs at rest, the bias round-off
    estimate [rad/s^2] (:func:`.floors.bias_roundoff_estimate`), MuJoCo's maximum per step."""
    orb, rest, coast = trajectories["orbiting"], trajectories["at_rest"], trajectories["coasting"]["mujoco"]
    return {
        "tf_s": float(orb["bsm"].t_s[-1]),
        "bsm_motion_identical": bool(np.array_equal(orb["bsm"].sigma_BN, rest["bsm"].sigma_BN)
                                     and np.array_equal(orb["bsm"].omega_BN_B, rest["bsm"].omega_BN_B)),
        **metrics.max_differences(orb["bsm"], rest["bsm"], ("attitude",), "bsm_motion_"),
        **metrics.max_differences(orb["mujoco"], rest["mujoco"], ("attitude", "rate"), "mujoco_motion_"),
        **metrics.max_differences(coast, rest["mujoco"], ("attitude",), "mujoco_coasting_"),
        "bias_roundoff_estimate_radps2": bias_roundoff_estimate(p["mass"], cases["orbiting"].initial.v_CN_N,
                                                                p["inertia_diag"]),
        "mujoco_motion_attitude_max_rad_by_dt": {f"{dt:g}": float(a.max())
                                                 for dt, (_, a) in motion_by_dt(p, trajectories).items()},
    }


def check_momentum(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """Each engine's angular momentum follows the analytic H(t) (``CheckFailed`` naming the
    check, the value and the bound): orbiting within 1e-6 relative, scaled by (dt/0.1 s)^4
    for coarser steps (the RK4 truncation), at rest within a tenth of that."""
    rtol = 1e-6 * max(1.0, (p["dt"] / 0.1) ** 4)
    for m in MOTIONS:
        for e in ("bsm", "mujoco"):
            require(f"{e} momentum error, {m}", summary[m][f"{e}_momentum_error_max"],
                    rtol if m == "orbiting" else 0.1 * rtol)
