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
