"""Figures of scenarioCompareRwPanels: hub rates, panel angles, hub attitude difference."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..engines import Trajectory
from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor

#: second line of the y label of the log-scale differences (semilogy_floor's floor)
ZEROS = "exact zeros drawn at 1e-18"


@project_style()
def plot_results(bsm: Trajectory, mj: Trajectory, mj_massless: Trajectory, rw_mass_kg: float, massless_kg: float) -> dict[str, Any]:
    """Figures ``rate``, ``panels`` and ``attError`` (name -> figure); ``rw_mass_kg`` is the
    wheel-body mass of the ``mj`` run."""
    figs = {}
    fig, axes = new_figure(nrows=3, figsize=(7.0, 6.0), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(bsm.t_s, bsm.omega_BN_B[:, i], color=PALETTE["bsm"], lw=5, alpha=0.3, label=LABELS["bsm"])
        ax.plot(mj.t_s, mj.omega_BN_B[:, i], "--", color=PALETTE["mujoco"], lw=1.0, label=LABELS["mujoco"])
        ax.set_ylabel(f"$\\omega_{'xyz'[i]}$ [rad/s]")
    axes[0].set_title("Hub body rates, free floating")
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    figs["rate"] = fig

    fig, (ax, ax_d) = new_figure(nrows=2, figsize=(7.0, 5.6), sharex=True)
    for j, (name, style) in enumerate((("+x panel", "-"), ("-x panel", ":"))):
        ax.plot(bsm.t_s, np.degrees(bsm.panel_theta[:, j]), style, color=PALETTE["bsm"], lw=4, alpha=0.35,
                label=f"{LABELS['bsm']}, {name}")
        ax.plot(mj.t_s, np.degrees(mj.panel_theta[:, j]), style, color=PALETTE["mujoco"], lw=1.0,
                label=f"{LABELS['mujoco']}, {name}")
        ax_d.semilogy(bsm.t_s, semilogy_floor(np.abs(bsm.panel_theta[:, j] - mj.panel_theta[:, j])), style,
                      color=PALETTE["cross"], label=f"{LABELS['cross']}, {name}")
    ax.set_ylabel("hinge angle [deg]")
    ax.set_title("Panel hinge angles (spring-damper)")
    ax.legend(fontsize=8, loc="upper right")
    ax_d.set_xlabel("time [s]")
    ax_d.set_ylabel(f"hinge angle difference [rad]\n({ZEROS})")
    ax_d.legend(fontsize=8, loc="lower right")
    figs["panels"] = fig

    fig, ax = new_figure()
    ax.semilogy(bsm.t_s, semilogy_floor(metrics.attitude_difference(bsm.sigma_BN, mj.sigma_BN)), color=PALETTE["cross"],
                label=f"{LABELS['cross']}, MuJoCo wheels of {rw_mass_kg:g} kg")
    ax.semilogy(bsm.t_s, semilogy_floor(metrics.attitude_difference(bsm.sigma_BN, mj_massless.sigma_BN)), "--",
                color=PALETTE["cross"], alpha=0.7,
                label=f"{LABELS['cross']}, MuJoCo wheels of {massless_kg:g} kg")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"hub attitude difference [rad]\n({ZEROS})")
    ax.set_title("BSM against MuJoCo: hub attitude")
    ax.legend(loc="lower right")
    figs["attError"] = fig
    return figs
