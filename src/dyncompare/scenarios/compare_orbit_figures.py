"""Figures of scenarioCompareOrbit: the orbit, each engine against Kepler, BSM against MuJoCo."""

from __future__ import annotations

from typing import Any

from .. import metrics
from ..engines import Trajectory
from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor

#: second line of the y label of the log-scale differences (semilogy_floor's floor)
ZEROS = "exact zeros drawn at 1e-18"


@project_style()
def plot_results(bsm: Trajectory, mj: Trajectory, truth: Trajectory) -> dict[str, Any]:
    """Figures ``trajectory``, ``accuracy`` and ``crossError`` (name -> figure)."""
    figs = {}
    fig, ax = new_figure(figsize=(5.6, 5.2))
    ax.plot(truth.r_CN_N[:, 0] / 1e3, truth.r_CN_N[:, 1] / 1e3, color=PALETTE["analytic"], lw=1.2, label=LABELS["analytic"])
    ax.plot(bsm.r_CN_N[:, 0] / 1e3, bsm.r_CN_N[:, 1] / 1e3, color=PALETTE["bsm"], lw=6, alpha=0.3, label=LABELS["bsm"])
    ax.plot(mj.r_CN_N[:, 0] / 1e3, mj.r_CN_N[:, 1] / 1e3, "--", color=PALETTE["mujoco"], lw=1.0, label=LABELS["mujoco"])
    ax.set_xlabel("inertial x [km]")
    ax.set_ylabel("inertial y [km]")
    ax.set_aspect("equal")
    ax.set_title("Orbit in the inertial x-y plane")
    ax.legend(loc="center")  # inside the orbit, where there is no data
    figs["trajectory"] = fig

    fig, ax = new_figure()
    t_h = truth.t_s / 3600.0
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(bsm.r_CN_N, truth.r_CN_N)), color=PALETTE["bsm"], lw=3,
                alpha=0.5, label=f"{LABELS['bsm']} vs Kepler")
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(mj.r_CN_N, truth.r_CN_N)), "--", color=PALETTE["mujoco"],
                label=f"{LABELS['mujoco']} vs Kepler")
    ax.set_xlabel("time [h]")
    ax.set_ylabel(f"position error [m]\n({ZEROS})")
    ax.set_title("Each engine against the analytic Kepler orbit")
    ax.legend(loc="lower right")
    figs["accuracy"] = fig

    fig, ax = new_figure()
    ax.semilogy(t_h, semilogy_floor(metrics.position_difference(bsm.r_CN_N, mj.r_CN_N)), color=PALETTE["cross"],
                label=LABELS["cross"])
    ax.set_xlabel("time [h]")
    ax.set_ylabel(f"position difference [m]\n({ZEROS})")
    ax.set_title("BSM against MuJoCo")
    ax.legend(loc="upper left")
    figs["crossError"] = fig
    return figs
