"""Figures of scenarioCompareVariableMass: orbit raising, masses, rates, slosh, the engines' attitude difference."""

from __future__ import annotations

import dataclasses
from typing import Any

from .. import metrics
from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor
from ..varmass_metrics import VarMassHistory, semi_major_axis

#: line styles of the two engines (MuJoCo dashed over the BSM's wide, light line)
_BSM = {"color": PALETTE["bsm"], "lw": 3.0, "alpha": 0.45, "label": LABELS["bsm"]}
_MJ = {"color": PALETTE["mujoco"], "lw": 1.0, "ls": "--", "label": LABELS["mujoco"]}
_COMPONENTS = ("x", "y", "z")
#: samples drawn per line at most (every step is recorded; the SVGs stay small)
MAX_POINTS = 1500


def _thin(h: VarMassHistory) -> VarMassHistory:
    """Every k-th sample of ``h`` (k so that at most :data:`MAX_POINTS` remain), the last kept."""
    k = max(1, -(-h.t.size // MAX_POINTS))
    idx = list(range(0, h.t.size, k))
    if idx[-1] != h.t.size - 1:
        idx.append(h.t.size - 1)
    return VarMassHistory(*(getattr(h, f.name)[idx] for f in dataclasses.fields(h)))


def _pair(ax, t, bsm_y, mj_y, label: str = "") -> None:
    ax.plot(t, bsm_y, **{**_BSM, "label": f"{LABELS['bsm']}{label}"})
    ax.plot(t, mj_y, **{**_MJ, "label": f"{LABELS['mujoco']}{label}"})


@project_style()
def plot_results(mu: float, bsm: VarMassHistory, mj: VarMassHistory, mj_other: VarMassHistory,
                 other_gravity: str) -> dict[str, Any]:
    """Figures ``orbit``, ``fuelMass``, ``rate``, ``slosh`` and ``attDiff`` (name -> figure)."""
    bsm, mj, mj_other = _thin(bsm), _thin(mj), _thin(mj_other)
    figs = {}
    t = bsm.t
    fig, ax = new_figure()
    for h, style in ((bsm, _BSM), (mj, _MJ)):
        a = semi_major_axis(mu, h.r_BN_N, h.v_BN_N)
        ax.plot(t, (a - a[0]) / 1e3, **style)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("semi-major-axis rise [km]")
    ax.set_title("Orbit raising (hub origin B)")
    ax.legend(loc="upper left")
    figs["orbit"] = fig

    fig, (ax0, ax1) = new_figure(2, 1, sharex=True, figsize=(7.0, 5.2))
    _pair(ax0, t, bsm.m_tank, mj.m_tank)
    ax0.set_ylabel("tank load [kg]")
    ax0.set_title("Propellant depletion")
    ax0.legend(loc="upper right")
    _pair(ax1, t, bsm.m_total, mj.m_total)
    ax1.set_ylabel("total mass [kg]")
    ax1.set_xlabel("time [s]")
    figs["fuelMass"] = fig

    fig, axes = new_figure(3, 1, sharex=True, figsize=(8.5, 6.0))
    for i, ax in enumerate(axes):
        _pair(ax, t, bsm.omega_BN_B[:, i] * 1e3, mj.omega_BN_B[:, i] * 1e3)
        ax.set_ylabel(f"omega_{_COMPONENTS[i]} [mrad/s]")
    axes[0].set_title("Body rate omega_BN_B")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)  # beside the data, not over it
    axes[-1].set_xlabel("time [s]")
    figs["rate"] = fig

    fig, (ax0, ax_z, ax1) = new_figure(3, 1, sharex=True, figsize=(9.0, 7.0))
    for i in range(bsm.rho.shape[1]):  # the z damper: its large initial offset on its own axes
        _pair(ax_z if i == 2 else ax0, t, bsm.rho[:, i] * 1e3, mj.rho[:, i] * 1e3, f", rho_{_COMPONENTS[i]}")
    ax0.set_ylabel("rho_x, rho_y [mm]")
    ax0.set_title("Slosh: spring-mass-dampers and spherical pendulum")
    ax_z.set_ylabel("rho_z [mm]")
    for ax in (ax0, ax_z):
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    _pair(ax1, t, bsm.phi, mj.phi, ", phi")
    ax1.plot(t, bsm.theta, color=PALETTE["analytic"], lw=3.0, alpha=0.45, label=f"{LABELS['bsm']}, theta")
    ax1.plot(t, mj.theta, color=PALETTE["cross"], lw=1.0, ls="--", label=f"{LABELS['mujoco']}, theta")
    ax1.set_ylabel("pendulum angles [rad]")
    ax1.set_xlabel("time [s]")
    ax1.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    figs["slosh"] = fig

    fig, ax = new_figure()
    ax.semilogy(t, semilogy_floor(metrics.attitude_difference(bsm.sigma_BN, mj.sigma_BN)), color=PALETTE["cross"],
                label=LABELS["cross"])
    ax.semilogy(t, semilogy_floor(metrics.attitude_difference(bsm.sigma_BN, mj_other.sigma_BN)), ":",
                color=PALETTE["basilisk"], label=f"{LABELS['cross']} (MuJoCo gravity {other_gravity})")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("attitude difference [rad]\n(exact zeros drawn at 1e-18)")
    ax.set_title("BSM against MuJoCo: principal angle between the attitudes")
    ax.legend(loc="lower right")
    figs["attDiff"] = fig
    return figs
