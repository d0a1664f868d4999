"""Figures and tables of the Pareto studies (:mod:`.pareto`), from the JSON summary alone.

- ``pareto`` / ``paretoPosition``: every converged point of the sweep, error against wall
  time; colour = scheme, filled = BSM, open = MuJoCo; each engine's reference floor dashed.
- ``frontier`` / ``frontierPosition``: one panel per engine, the frontier drawn over the
  points, labelled with the configurations it is made of.
- ``errorVsStep``: the fixed schemes' error against the step with the fitted asymptotic
  lines; diverged steps (crosses on the top edge) and steps refused by the case's RK4
  stability check (shaded, beyond the limit line): the stability wall.
- ``variants``: the adaptive ladders against their right-hand-side evaluations with
  Basilisk's semantics, local extrapolation and one error norm per component.

Divergences and refusals are never drawn as results (no error exists for them). The
``*_table`` functions give the notebooks' Markdown tables.
"""

from __future__ import annotations

from itertools import groupby
from typing import Any

import numpy as np

from .. import parallel_capacity
from ..plotting import LABELS, new_figure, project_style, semilogy_floor

#: colour and marker per scheme (colour-blind safe, Paul Tol's bright scheme)
SCHEME_STYLE = {
    "euler": ("#4477AA", "o", "Euler"),
    "rk2": ("#EE6677", "s", "RK2 (Heun)"),
    "rk4": ("#228833", "^", "RK4"),
    "rkf45": ("#CCBB44", "D", "RKF45 (adaptive)"),
    "rkf78": ("#AA3377", "v", "RKF78 (adaptive)"),
}
VARIANT_STYLE = {"basilisk": ("-", "o", "Basilisk (lower order, grouped norms)"),
                 "extrapolate": ("--", "^", "extrapolate=True (higher order)"),
                 "components": (":", "s", "error_norm='components'")}
ENGINE_SHORT = {"bsm": "BSM", "mujoco": "MuJoCo"}
ERROR = {"attitude_error_rad": ("final attitude error [rad]", "reference_floor_attitude_rad"),
         "position_error_m": ("final hub position error [m]", "reference_floor_position_m")}
#: errors are clipped here on log axes (an exact zero)
FLOOR = 1e-17


def _points(summary, engine=None, variant="basilisk"):
    return [r for r in summary["rows"] if r["status"] == "ok" and r["attitude_error_rad"] is not None
            and (engine is None or r["engine"] == engine) and r["variant"] == variant]


def _scatter(ax, rows, key, engine, *, alpha=1.0, size=36, legend=True):
    for s, (color, marker, label) in SCHEME_STYLE.items():
        pts = [r for r in rows if r["scheme"] == s]
        if not pts:
            continue
        x = [r["wall_s"] for r in pts]
        y = semilogy_floor([r[key] for r in pts], FLOOR)
        face = color if engine == "bsm" else "none"
        ax.scatter(x, y, s=size, marker=marker, facecolors=face, edgecolors=color, linewidths=1.2, alpha=alpha,
                   label=f"{label}, {ENGINE_SHORT[engine]}" if legend else None, zorder=3)


def _floor_line(ax, summary, engine, key):
    floor = summary["engines"][engine][ERROR[key][1]]
    if floor:
        ax.axhline(max(floor, FLOOR), color="0.35", ls="--" if engine == "bsm" else ":", lw=1.0,
                   label=f"{ENGINE_SHORT[engine]} reference floor")


def _unplotted_note(summary) -> str:
    n_div, n_ref = len(summary["diverged"]), len(summary["refused"])
    parts = []
    if n_div:
        parts.append(f"{n_div} diverged")
    if n_ref:
        parts.append(f"{n_ref} refused (stability)")
    return ("not plotted: " + ", ".join(parts)) if parts else "nothing diverged"


def pareto_figure(summary: dict[str, Any], key: str):
    """Every point: error ``key`` against wall time, both engines on one axes."""
    fig, ax = new_figure(figsize=(9.0, 4.6))
    for engine in ("bsm", "mujoco"):
        _scatter(ax, _points(summary, engine), key, engine)
        _floor_line(ax, summary, engine, key)
    _finish(ax, ERROR[key][0], summary)
    ax.set_title(f"{summary['scenario']}: every configuration ({_unplotted_note(summary)})", fontsize=10)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return fig


def frontier_figure(summary: dict[str, Any], key: str):
    """One panel per engine: the points (faint) and the frontier of error ``key``."""
    fig, axes = new_figure(ncols=2, figsize=(11.0, 4.6), sharey=True, squeeze=False)
    block = "frontier_attitude" if key == "attitude_error_rad" else "frontier_position"
    for ax, engine in zip(axes[0], ("bsm", "mujoco")):
        rows = _points(summary, engine)
        _scatter(ax, rows, key, engine, alpha=0.25, size=22, legend=False)
        front = summary["engines"][engine][block]
        if front:
            by_key = {r["key"]: r for r in rows}
            pts = [by_key[k] for k in front["keys"]]
            x = [r["wall_s"] for r in pts]
            y = semilogy_floor([r[key] for r in pts], FLOOR)
            ax.step(x, y, where="post", color="k", lw=1.0, alpha=0.7, zorder=2)
            # one collection per run of consecutive points of one scheme: the markers are
            # drawn in the frontier's order as with one scatter per point, in fewer artists
            start = 0
            for scheme, run in groupby(r["scheme"] for r in pts):
                n = len(list(run))
                color, marker, label = SCHEME_STYLE[scheme]
                ax.scatter(x[start:start + n], y[start:start + n], s=44, marker=marker, color=color, edgecolors="k",
                           linewidths=0.6, zorder=4,
                           label=label if label not in ax.get_legend_handles_labels()[1] else None)
                start += n
        _floor_line(ax, summary, engine, key)
        _finish(ax, ERROR[key][0] if engine == "bsm" else "", summary)
        ax.set_title(f"{LABELS[engine]}: frontier", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"{summary['scenario']}: cheapest configuration for each accuracy", fontsize=11)
    return fig


def _finish(ax, ylabel: str, summary) -> None:
    from matplotlib.ticker import NullFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("wall time of the propagation [s] (median, recorders off)")
    if ylabel:
        ax.set_ylabel(ylabel)


def error_vs_step_figure(summary: dict[str, Any]):
    """Fixed schemes: error against step with the fitted lines and the stability wall."""
    from matplotlib.transforms import blended_transform_factory

    fig, axes = new_figure(ncols=2, figsize=(11.0, 4.6), sharey=True, squeeze=False)
    limit = summary["rk4_stability_limit"]["dt_limit_s"]
    for ax, engine in zip(axes[0], ("bsm", "mujoco")):
        top = blended_transform_factory(ax.transData, ax.transAxes)
        rows = [r for r in summary["rows"] if r["engine"] == engine and r["kind"] == "fixed"]
        fits = summary["engines"][engine]["fitted_orders"]
        for s in ("euler", "rk2", "rk4"):
            color, marker, label = SCHEME_STYLE[s]
            pts = [r for r in rows if r["scheme"] == s and r["status"] == "ok"]
            if pts:
                fit = fits.get(s, {})
                order = fit.get("order")
                ax.loglog([r["dt_s"] for r in pts], semilogy_floor([r["attitude_error_rad"] for r in pts], FLOOR),
                          marker=marker, color=color, lw=1.0,
                          label=label + (f" (fitted order {order:.2f})" if order is not None else ""))
                if order is not None:
                    d = np.array([min(fit["fit_dt"]), max(fit["fit_dt"])])
                    ax.loglog(d, fit["coefficient"] * d**order, color=color, lw=4, alpha=0.25)
            div = [r["dt_s"] for r in rows if r["scheme"] == s and r["status"] == "diverged"]
            if div:
                ax.plot(div, [0.97] * len(div), "x", color=color, ms=9, mew=2, transform=top,
                        label=f"{label}: diverged")
            ref = [r["dt_s"] for r in rows if r["scheme"] == s and r["status"] == "refused"]
            if ref:
                ax.plot(ref, [0.97] * len(ref), marker="|", ls="none", color=color, ms=14, mew=2, transform=top,
                        label=f"{label}: refused (beyond the stability limit)")
        if limit is not None and any(r["status"] == "refused" for r in rows):
            ax.axvline(limit, color="k", lw=1.0, ls="--", label=f"RK4 stability limit {limit:.3g} s")
            ax.axvspan(limit, ax.get_xlim()[1] * 1.5, color="0.5", alpha=0.12, lw=0)
        floor = summary["engines"][engine]["reference_floor_attitude_rad"]
        if floor:
            ax.axhline(max(floor, FLOOR), color="0.35", ls=":", lw=1.0, label="reference floor")
        ax.set_xlabel("step dt [s]")
        if engine == "bsm":
            ax.set_ylabel("final attitude error [rad]")
        ax.set_title(f"{LABELS[engine]}: fixed steps", fontsize=10)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{summary['scenario']}: error against step (the stability wall where a scheme stops)", fontsize=11)
    return fig


def variants_figure(summary: dict[str, Any]):
    """The adaptive ladders of each variant: error against right-hand-side evaluations."""
    fig, axes = new_figure(ncols=2, figsize=(11.0, 4.6), sharey=True, squeeze=False)
    for ax, engine in zip(axes[0], ("bsm", "mujoco")):
        for variant, (ls, marker, vlabel) in VARIANT_STYLE.items():
            rows = [r for r in _points(summary, engine, variant) if r["kind"] == "adaptive"]
            for s in ("rkf45", "rkf78"):
                pts = sorted((r for r in rows if r["scheme"] == s), key=lambda r: -r["tol"])
                if not pts:
                    continue
                color = SCHEME_STYLE[s][0]
                ax.loglog([r["rhs_evaluations"] for r in pts],
                          semilogy_floor([r["attitude_error_rad"] for r in pts], FLOOR), ls=ls, marker=marker,
                          color=color, ms={"basilisk": 5, "extrapolate": 6, "components": 10}[variant], lw=1.0,
                          mfc="none" if variant != "basilisk" else color,
                          label=f"{s}: {vlabel}")
        floor = summary["engines"][engine]["reference_floor_attitude_rad"]
        if floor:
            ax.axhline(max(floor, FLOOR), color="0.35", ls=":", lw=1.0, label="reference floor")
        skipped = [s for s in summary["skipped"] if s["engine"] == engine]
        title = f"{LABELS[engine]}" + (" (components = Basilisk's grouping here)" if skipped else "")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("right-hand-side evaluations")
        if engine == "bsm":
            ax.set_ylabel("final attitude error [rad]")
        ax.legend(fontsize=6.5, loc="best")
    fig.suptitle(f"{summary['scenario']}: adaptive pairs, Basilisk's semantics and the alternatives", fontsize=11)
    return fig


def plot_results(summary: dict[str, Any]) -> dict[str, Any]:
    """Every figure of a Pareto study: name -> matplotlib figure."""
    with project_style():
        figs = {
            "pareto": pareto_figure(summary, "attitude_error_rad"),
            "frontier": frontier_figure(summary, "attitude_error_rad"),
            "paretoPosition": pareto_figure(summary, "position_error_m"),
            "frontierPosition": frontier_figure(summary, "position_error_m"),
            "errorVsStep": error_vs_step_figure(summary),
        }
        if any(r["variant"] != "basilisk" for r in summary["rows"]):
            figs["variants"] = variants_figure(summary)
        for fig in figs.values():
            _minor_ticks_at_2_and_5(fig)
    return figs


#: the minor ticks of the log axes: 2 and 5 times each power of ten
MINOR_SUBS = (2.0, 5.0)


def _minor_ticks_at_2_and_5(fig) -> None:
    """Minor ticks at 2 and 5 of each decade on every log axis of ``fig`` spanning one to
    ten decades. matplotlib's default, 2 to 9, puts eight in a decade: about 50 tick objects
    per wall-time axis, each made and measured at every layout pass, nearly half of a Pareto
    figure's render. Its minor ticks are unlabelled at that span; an axis within a decade
    (where the default labels minor ticks) or over more than ten (where it draws none) keeps
    the default."""
    from matplotlib.ticker import LogLocator

    for ax in fig.axes:
        for axis, view in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            lo, hi = sorted(view)
            if (axis.get_scale() == "log" and type(axis.get_minor_locator()) is LogLocator and lo > 0
                    and 1.0 < np.log10(hi / lo) <= 10.0):
                axis.set_minor_locator(LogLocator(subs=MINOR_SUBS))
