"""Figures of scenarioCompareOrbitMultibody: compact orbit, extended attitude, both regimes' CoM."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..engines import Trajectory
from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor

REGIMES = {"compact": "Compact (hub + wheels)", "extended": "Extended (+ offset panels)"}


@project_style()
def plot_results(trajectories: dict[str, dict[str, Trajectory]]) -> dict[str, Any]:
    """Figures ``compactOrbit``, ``attError`` and ``regimes`` (name -> figure)."""
    figs = {}
    c = trajectories["compact"]
    t_h = c["bsm"].t_s / 3600.0
    fig, ax = new_figure()
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(c["bsm"].r_CN_N, c["kepler"].r_CN_N)),
                color=PALETTE["bsm"], label=f"{LABELS['bsm']} vs Kepler")
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(c["mujoco"].r_CN_N, c["kepler"].r_CN_N)), "--",
                color=PALETTE["mujoco"], label=f"{LABELS['mujoco']} vs Kepler")
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(c["bsm"].r_CN_N, c["mujoco"].r_CN_N)), ":",
                color=PALETTE["cross"], label=LABELS["cross"])
    ax.set_xlabel("time [h]")
    ax.set_ylabel("system CoM position difference [m]")
    ax.set_title("Compact regime (hub + wheels): orbit of the system CoM")
    ax.legend()
    figs["compactOrbit"] = fig

    e = trajectories["extended"]
    fig, ax = new_figure()
    att = metrics.attitude_difference(e["bsm"].sigma_BN, e["mujoco"].sigma_BN)
    ax.plot(e["bsm"].t_s / 3600.0, np.degrees(att), color=PALETTE["cross"], label=LABELS["cross"])
    ax.set_xlabel("time [h]")
    ax.set_ylabel("hub attitude difference [deg]")
    ax.set_title("Extended regime: principal angle between the hub attitudes")
    ax.legend()
    figs["attError"] = fig

    fig, ax = new_figure()
    for regime, style in (("compact", "-"), ("extended", "--")):
        tr = trajectories[regime]
        ax.semilogy(tr["bsm"].t_s / 3600.0, semilogy_floor(metrics.position_difference(tr["bsm"].r_CN_N, tr["mujoco"].r_CN_N)),
                    style, color=PALETTE["cross"], alpha=1.0 if regime == "compact" else 0.7, label=REGIMES[regime])
    ax.set_xlabel("time [h]")
    ax.set_ylabel("BSM vs MuJoCo system CoM difference [m]")
    ax.set_title("Cross-engine CoM difference, compact against extended")
    ax.legend()
    figs["regimes"] = fig
    return figs


#: line style of each (mujoco_gravity + bsm_gravity_gradient) combination of the gravity experiment
COMBINATION_STYLE = {
    "per_body+none": ("-", "MuJoCo per-body gravity, BSM without gradient torque (the scenario)"),
    "uniform+none": ("--", "MuJoCo uniform gravity at the CoM, BSM without gradient torque"),
    "per_body+bodies": (":", "MuJoCo per-body gravity, BSM + torque of the bodies' CoMs"),
    "per_body+system_inertia": ("-.", "MuJoCo per-body gravity, BSM + GravityGradientEffector torque"),
}


@project_style()
def plot_gravity_experiment(combinations: dict[str, tuple[Trajectory, Trajectory]], summary: dict) -> dict[str, Any]:
    """Figure ``gravityExperiment``: the extended-regime hub attitude difference of the four
    combinations over time, with the compact floor ensemble (band: min to max; line: median)
    and the compact floor in MuJoCo's com_relative frame for scale."""
    fig, ax = new_figure(figsize=(7.5, 4.6))
    t_end = 0.0
    for name, (bsm, mj) in combinations.items():
        style, text = COMBINATION_STYLE[name]
        t_h = bsm.t_s / 3600.0
        t_end = max(t_end, t_h[-1])
        ax.semilogy(t_h, semilogy_floor(metrics.attitude_difference(bsm.sigma_BN, mj.sigma_BN)), style, lw=1.4,
                    label=text)
    floor = summary["compact_floor_ensemble"]
    h_ens = floor["horizon_s"] / 3600.0
    ax.fill_between([0.0, h_ens], floor["min"], floor["max"], color=PALETTE["cross"], alpha=0.15, lw=0,
                    label=f"compact floor, {floor['n']} one-ulp draws over {h_ens:.2g} h (min to max; line: median)")
    ax.plot([0.0, h_ens], [floor["median"]] * 2, color=PALETTE["cross"], lw=0.8, alpha=0.7)
    cr = summary["gravity_experiment"]["com_relative"]["compact_floor_rad"]
    ax.axhline(cr, color=PALETTE["mujoco"], lw=0.8, ls=(0, (1, 3)),
               label="compact floor over the horizon, MuJoCo in the com_relative frame")
    ax.set_xlim(0.0, t_end)
    ax.set_ylim(bottom=0.1 * cr)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("hub attitude difference, BSM vs MuJoCo [rad]")
    ax.set_title("Extended regime: which gravity model makes the difference")
    ax.legend(fontsize=7, loc="lower right")
    return {"gravityExperiment": fig}
