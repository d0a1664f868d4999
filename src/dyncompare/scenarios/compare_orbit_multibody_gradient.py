"""The gravity-gradient torque along the trajectory of scenarioCompareOrbitMultibody.

The ``bodies`` torque about the system CoM evaluated on the finely sampled extended BSM run
(:data:`.compare_orbit_multibody_gravity.FINE_LABEL`), integrated once (the change of angular
momentum it causes, against MuJoCo's own) and twice (the attitude it accumulates), which
reconciles the instantaneous estimate ``3 (mu/a^3) dI / I`` with the scale from the peak
difference.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..attitude.momentum import cumulative_integral
from ..case import Case
from ..case.options import EngineOptions
from ..diagnostics import diagnostics
from ..gravity_torque import torque_history
from ..sampling import samples_per
from .compare_orbit_multibody_gravity import FINE_LABEL, combination_runs, trajectory


def torque_along_trajectory(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The ``gravity_gradient_along_trajectory`` block, from the finely sampled BSM run with
    the ``bodies`` torque (within the attitude floor of MuJoCo's own trajectory):

    * ``torque_max_Nm``, ``torque_rms_Nm``: ``|sum (r_i - c) x m_i g(r_i)|``;
    * ``system_inertia_torque_max_Nm`` and ``own_inertia_torque_max_Nm`` (the
      GravityGradientEffector torque less the bodies' one: the gradient within each body);
    * ``accel_peak_radps2`` = ``max |tau| / I_mean``, the instantaneous scale of
      ``gravity_gradient_rate_estimate_radps2``;
    * ``momentum_change_from_torque_max_kgm2ps`` = ``max |integral tau_N dt|`` against
      ``mujoco_momentum_change_max_kgm2ps`` (MuJoCo's own ``H_C`` about its CoM) and
      ``bsm_momentum_change_max_kgm2ps`` (uniform gravity: none), and their mismatch;
    * ``accel_scale_from_torque_radps2`` = ``2 max |double integral tau_N| / (I_mean t^2)``,
      the same measure as ``accel_scale_from_peak_radps2`` = ``2 max(attitude difference) /
      t^2`` of the ``(per_body, none)`` combination (the extended block's
      ``attitude_accel_scale_from_peak_radps2`` at the default options).

    The two MuJoCo and BSM runs are per-body gravity without gradient torque (in the
    parameters' MuJoCo frame), whatever the options of the scenario's own cases.
    """
    case = cases["extended"]
    sc, mu = case.spacecraft, case.mu
    fine = trajectories[FINE_LABEL]["bsm"]
    tau_N, own_N = torque_history(sc, mu, fine)
    dt = float(fine.t_s[1] - fine.t_s[0])
    dH = cumulative_integral(tau_N, dt)
    i_mean = float(np.trace(sc.system_inertia_about_com(case.initial.hinge_theta)) / 3.0)
    scenario_pair = combination_runs(p, trajectories)["per_body+none"]
    t_end = float(scenario_pair[0].t_s[-1])  # the last main sample, as attitude_accel_scale_from_peak_radps2
    frame = p["mujoco_frame"]
    H = {e: diagnostics(case, trajectory(p, trajectories, "extended", e, EngineOptions("per_body", frame))).H_C_N
         for e in ("bsm", "mujoco")}
    dH_mj = H["mujoco"] - H["mujoco"][0]
    every = samples_per(fine, scenario_pair[1])
    dH_on_main = dH[::every]
    norm = lambda a: np.linalg.norm(a, axis=1)  # noqa: E731
    return {
        "record_dt_s": dt,
        "torque_max_Nm": float(norm(tau_N).max()),
        "torque_rms_Nm": float(np.sqrt(np.mean(norm(tau_N) ** 2))),
        "system_inertia_torque_max_Nm": float(norm(tau_N + own_N).max()),
        "own_inertia_torque_max_Nm": float(norm(own_N).max()),
        "accel_peak_radps2": float(norm(tau_N).max() / i_mean),
        "momentum_change_from_torque_max_kgm2ps": float(norm(dH).max()),
        "mujoco_momentum_change_max_kgm2ps": float(norm(dH_mj).max()),
        "bsm_momentum_change_max_kgm2ps": float(norm(H["bsm"] - H["bsm"][0]).max()),
        "momentum_mismatch_max_kgm2ps": float(norm(dH_mj - dH_on_main).max()),
        "accel_scale_from_torque_radps2": float(2.0 * norm(cumulative_integral(dH, dt)[::every]).max()
                                                / (i_mean * t_end**2)),
        "accel_scale_from_peak_radps2": float(2.0 * metrics.max_difference(*scenario_pair, "attitude") / t_end**2),
    }
