"""Figures of scenarioCompareFlexPanels: cross-engine agreement and cost per step against N."""

from __future__ import annotations

import numpy as np

from ..plotting import LABELS, PALETTE, new_figure, project_style, semilogy_floor
from .compare_flex_panels_rows import BASILISK_BUILDS

ENGINE_LABELS = {"bsm": "BSM (ours)", "mujoco": "MuJoCo (ours)"}


@project_style()
def plot_validity(rows: list[dict], bound_rad: float | None = 1e-12):
    """Max hub attitude difference of BSM vs MuJoCo over the window against the DOF axis
    of Basilisk's script (``6 + 4 N``), semilog; the check's bound dashed."""
    fig, ax = new_figure()
    dof = np.array([r["dof"] for r in rows])
    err = np.array([r["cross_engine_attitude_max_rad"] for r in rows])
    ax.semilogy(dof, semilogy_floor(err), "o-", color=PALETTE["cross"], label=LABELS["cross"])
    for r in rows:
        ax.annotate(f"N={r['n_segments']}", (r["dof"], max(r["cross_engine_attitude_max_rad"], 1e-18)),
                    textcoords="offset points", xytext=(4, 4), fontsize=8)
    if bound_rad is not None:
        ax.axhline(bound_rad, ls="--", color="0.5", lw=0.8, label=f"check bound {bound_rad:g} rad")
    ax.set_xlabel("DOF, 6 + 4 N (Basilisk's axis)")
    ax.set_ylabel("max hub attitude difference [rad]")
    ax.set_title("Agreement over the window against model size")
    ax.legend()
    return fig


#: line style of each timed engine: ours solid with circles; Basilisk's builds dashed in the
#: colour of their formulation (back-substitution blue, MuJoCo red), one marker each
RUNTIME_STYLE = {
    "bsm": ("o-", PALETTE["bsm"]),
    "mujoco": ("o-", PALETTE["mujoco"]),
    "basilisk_nhinged": ("s--", PALETTE["bsm"]),
    "basilisk_ndof": ("^-.", PALETTE["bsm"]),
    "basilisk_mjscene": ("D--", PALETTE["mujoco"]),
}


def runtime_label(engine: str) -> str:
    """Legend and text label of a timed engine."""
    return ENGINE_LABELS.get(engine) or BASILISK_BUILDS[engine]


@project_style()
def plot_runtime(rows: list[dict], fits: dict):
    """Cost per RK4 step against the segments per array, one curve per timed engine (ours and,
    when timed, Basilisk's three builds), each with its affine fit ``a + b N`` dotted, log-log.

    A fit is drawn only where it is at least half the engine's smallest measured cost: an
    affine fit with a negative intercept (MuJoCo's, whose cost grows faster than linearly)
    would otherwise fall to zero, and off a log axis, between the first sizes."""
    n = np.array([r["n_segments"] for r in rows], float)
    engines = list(fits)
    fig, ax = new_figure(figsize=(7.0, 4.2 + 0.22 * len(engines)))
    grid = np.geomspace(n.min(), n.max(), 80) if n.min() < n.max() else n
    for e in engines:
        style, color = RUNTIME_STYLE[e]
        cost = np.array([r[f"{e}_s_per_step"] for r in rows]) * 1e6
        f = fits[e]
        label = runtime_label(e)
        if f is not None:
            label += f": {f['fixed_s'] * 1e6:.3g} us + {f['per_segment_s'] * 1e6:.3g} us x N"
            line = (f["fixed_s"] + f["per_segment_s"] * grid) * 1e6
            shown = line >= 0.5 * cost.min()
            ax.plot(grid[shown], line[shown], ":", color=color, lw=0.9, alpha=0.7)
        ax.plot(n, cost, style, color=color, ms=5, label=label)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(n, [f"{v:g}" for v in n])
    ax.minorticks_off()
    ax.set_xlabel("segments per array N")
    ax.set_ylabel("cost per RK4 step [us]")
    ax.set_title("Cost per step against model size (two arrays of N segments)")
    if len(engines) > 2:  # below the axes: the Basilisk curves leave no corner free
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=1, fontsize=8)
    else:
        ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_results(summary: dict, bound_rad: float) -> dict:
    """Figures ``validity`` (:func:`plot_validity` of the summary's rows against ``bound_rad``
    [rad]) and, when timing ran (``fit_affine`` in the summary), ``runtime`` (:func:`plot_runtime`)."""
    figs = {"validity": plot_validity(summary["rows"], bound_rad)}
    if "fit_affine" in summary:
        figs["runtime"] = plot_runtime(summary["rows"], summary["fit_affine"])
    return figs
