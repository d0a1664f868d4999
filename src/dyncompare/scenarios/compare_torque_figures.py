"""Figures of scenarioCompareTorque: rates, each engine orbiting vs at rest, BSM vs MuJoCo, momentum."""

from __future__ import annotations

from typing import Any

from .. import metrics
from ..engines import Trajectory
from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor

CASES = {"orbiting": "Orbiting", "at_rest": "At rest"}


def _rate_figure(tr: dict[str, Trajectory]):
    fig, axes = new_figure(nrows=3, figsize=(7.0, 6.0), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(tr["bsm"].t_s, tr["bsm"].omega_BN_B[:, i], color=PALETTE["bsm"], lw=5, alpha=0.3, label=LABELS["bsm"])
        ax.plot(tr["mujoco"].t_s, tr["mujoco"].omega_BN_B[:, i], "--", color=PALETTE["mujoco"], lw=1.0,
                label=LABELS["mujoco"])
        ax.set_ylabel(f"$\\omega_{'xyz'[i]}$ [rad/s]")
    axes[0].set_title("Body rates under the constant torque (orbiting case)")
    axes[0].legend(loc="upper left")
    axes[-1].set_xlabel("time [s]")
    return fig


def _motion_figure(trajectories, motion_by_dt, coasting):
    orb, rest = trajectories["orbiting"], trajectories["at_rest"]
    fig, ax = new_figure()
    styles = ["-", "--", ":"]
    for (dt, (t, a)), style in zip(motion_by_dt.items(), styles):
        ax.semilogy(t, semilogy_floor(a), style, color=PALETTE["mujoco"], lw=1.2,
                    label=f"{LABELS['mujoco']}, dt = {dt:g} s")
    ax.semilogy(coasting.t_s, semilogy_floor(metrics.attitude_difference(coasting.sigma_BN, rest["mujoco"].sigma_BN)),
                color=PALETTE["mujoco"], lw=3, alpha=0.25,
                label=f"{LABELS['mujoco']}, coasting at orbital speed, no gravity")
    bsm = metrics.attitude_difference(orb["bsm"].sigma_BN, rest["bsm"].sigma_BN)
    ax.semilogy(orb["bsm"].t_s, semilogy_floor(bsm), color=PALETTE["bsm"], lw=2, label=LABELS["bsm"])
    if not bsm.any():
        ax.annotate("BSM: exactly 0 (bit-identical histories), drawn at 1e-18", (orb["bsm"].t_s[-1], 1e-18),
                    xytext=(-8, 8), textcoords="offset points", ha="right", color=PALETTE["bsm"])
    ax.set_ylim(1e-19, None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("attitude difference [rad]")
    ax.set_title("Each engine: orbiting against at rest")
    ax.legend(loc="center right", fontsize=8)
    return fig


@project_style()
def plot_results(trajectories: dict[str, dict[str, Trajectory]], momentum: dict, motion_by_dt: dict,
                 coasting: Trajectory) -> dict[str, Any]:
    """Figures ``rate``, ``motionAttError``, ``attError`` and ``momentum`` (name -> figure)."""
    figs = {"rate": _rate_figure(trajectories["orbiting"]),
            "motionAttError": _motion_figure(trajectories, motion_by_dt, coasting)}

    fig, ax = new_figure()
    for case, style in (("orbiting", "-"), ("at_rest", "--")):
        b, m = trajectories[case]["bsm"], trajectories[case]["mujoco"]
        ax.semilogy(b.t_s, semilogy_floor(metrics.attitude_difference(b.sigma_BN, m.sigma_BN)), style,
                    color=PALETTE["cross"], label=f"{LABELS['cross']}, {CASES[case].lower()}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("attitude difference [rad]")
    ax.set_title("BSM against MuJoCo, each case")
    ax.legend()
    figs["attError"] = fig

    fig, ax = new_figure()
    for case, style in (("orbiting", "-"), ("at_rest", "--")):
        for engine in ("bsm", "mujoco"):
            t, err = momentum[case][engine]
            underlay = engine == "bsm" and case == "orbiting"  # the two BSM curves coincide
            ax.semilogy(t, semilogy_floor(err), style, color=PALETTE[engine], lw=4 if underlay else 1.2,
                        alpha=0.35 if underlay else 1.0, label=f"{LABELS[engine]}, {CASES[case].lower()}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$|H - H_{analytic}| / |H_{analytic}|$")
    ax.set_title(r"Inertial angular momentum against $H_0 + \int [NB]\,L_B\,dt$")
    ax.legend(fontsize=8)
    figs["momentum"] = fig
    return figs


@project_style()
def plot_floor_ensemble(by_dt: dict[str, dict[str, Any]], horizon_s: float):
    """MuJoCo's orbiting-vs-at-rest floor of every one-ulp draw against the step (dots), the
    ensemble median (line), and two laws through the median at the largest step: a random
    walk of per-step rounding errors (``dt^(1/2)``) and RK4 truncation (``dt^4``)."""
    import numpy as np

    dts = np.array([float(k) for k in by_dt])
    med = np.array([b["median"] for b in by_dt.values()])
    fig, ax = new_figure()
    for dt, b in zip(dts, by_dt.values()):
        ax.loglog(np.full(b["n"], dt), b["values"], "o", color=PALETTE["mujoco"], ms=3, alpha=0.35)
    ax.loglog(dts, med, "-o", color=PALETTE["mujoco"], lw=1.5, label=f"{LABELS['mujoco']}: median of each ensemble")
    ax.loglog(dts, med[0] * (dts / dts[0]) ** 0.5, "--", color="black", lw=0.8,
              label=r"random walk of per-step rounding, $\propto\Delta t^{1/2}$")
    ax.loglog(dts, med[0] * (dts / dts[0]) ** 4, ":", color="black", lw=0.8, label=r"RK4 truncation, $\propto\Delta t^{4}$")
    ax.set_xlabel("step dt [s]")
    ax.set_ylabel("attitude difference, orbiting vs at rest [rad]")
    ax.set_title(f"MuJoCo's floor, one dot per one-ulp draw ({horizon_s:g} s horizon)")
    ax.legend(fontsize=8)
    return fig
