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


# ----------------------------------------------------------------------------- tables
def _e(v) -> str:
    from ..reporting import significant

    return "-" if v is None else significant(v)


def config_label(r: dict[str, Any]) -> str:
    """``rk4 dt=0.1 s`` / ``rkf45 tol=1e-08`` of a row or frontier point."""
    return f"{r['scheme']} tol={r['tol']:g}" if r.get("tol") is not None else f"{r['scheme']} dt={r['dt_s']:g} s"


def cheapest_table(summary: dict[str, Any]) -> str:
    """Per accuracy level: the cheapest configuration of each engine reaching it."""
    from ..reporting import markdown_table

    e = summary["engines"]
    rows = []
    for b, m in zip(e["bsm"]["cheapest_at_accuracy"], e["mujoco"]["cheapest_at_accuracy"]):
        if b["scheme"] is None and m["scheme"] is None:
            continue
        cells = [f"{b['level']:.0e}"]
        for x in (b, m):
            cells += ["not reached", "-", "-"] if x["scheme"] is None else \
                [config_label(x), _e(x["wall_s"]), _e(x["attitude_error_rad"])]
        rows.append(cells)
    return markdown_table(["attitude error at most [rad]", "BSM: cheapest", "wall [s]", "error [rad]",
                           "MuJoCo: cheapest", "wall [s]", "error [rad]"], rows)


def frontier_table(summary: dict[str, Any], block: str = "frontier_attitude") -> str:
    """The frontier points of each engine, cheapest first."""
    from ..reporting import markdown_table

    key = "attitude_error_rad" if block == "frontier_attitude" else "position_error_m"
    rows = []
    for engine, e in summary["engines"].items():
        for pt in e[block]["points"]:
            rows.append([ENGINE_SHORT[engine], config_label(pt), _e(pt["wall_s"]), _e(pt[key]), pt["rhs_evaluations"]])
    unit = "rad" if key == "attitude_error_rad" else "m"
    return markdown_table(["engine", "frontier point", "wall [s]", f"error [{unit}]", "rhs evaluations"], rows)


def _held_cell(c: dict[str, Any]) -> str:
    """The rule applied to one comparison, in a few words (the notes under the table say them in full)."""
    if c["compared"]:
        return "yes" if c["within"] else "NO"
    if "floor" in c["reason"]:
        return "near\u00a0floor"  # one line in a narrow column
    if c["engine"] != "bsm" and c["ours_rad"] is not None and "model" not in c["reason"]:
        return "shown"
    return c["reason"]


def basilisk_table(summary: dict[str, Any]) -> str:
    """Our errors beside Basilisk's published figures: one row per configuration, our BSM and
    our MuJoCo side by side, the rule applied to each; what the rule's words mean and the
    figures' source once, under the table."""
    from ..reporting import markdown_table

    by_config: dict[str, dict[str, Any]] = {}
    for c in summary["basilisk_comparison"]:
        by_config.setdefault(c["key"], {})[c["engine"]] = c
    rows = []
    for pair in by_config.values():
        first = next(iter(pair.values()))
        row = [config_label(first), _e(first["basilisk_rad"])]
        for engine in ENGINE_SHORT:
            c = pair.get(engine)
            if c is None:
                row += ["-", "-", "-"]
                continue
            rel = c["relative_difference"]
            row += [_e(c["ours_rad"]), "-" if rel is None else f"{100 * rel:+.2f} %", _held_cell(c)]
        rows.append(row)
    table = markdown_table(["configuration", "[Basilisk] [rad]", "BSM [rad]", "BSM/[Basilisk] - 1", "BSM held",
                            "MuJoCo [rad]", "MuJoCo/[Basilisk] - 1", "MuJoCo held"], rows)
    sources = sorted({c["source"] for c in summary["basilisk_comparison"]})
    tolerances = {("fixed steps" if c["tol"] is None else "adaptive pairs"): c["tolerance"]
                  for c in summary["basilisk_comparison"]}
    within = " or ".join(f"{100 * t:g} % ({kind})" for kind, t in sorted(tolerances.items(), reverse=True))
    notes = (f"*Held*: yes or NO, within {within}; *near floor*: the error is within the study's "
             "floor margin of the engine's reference floor, where it measures the reference as much as the "
             "configuration, and is not held; *shown*: a MuJoCo error beside the same figure, not held to it "
             "(Basilisk's figures are its BSM's; it states MJScene's errors only relative to them).")
    if sources:
        notes += " [Basilisk]: " + "; ".join(sources) + "."
    return table + "\n\n" + notes


def orders_table(summary: dict[str, Any]) -> str:
    """Fitted orders: asymptotic (checked), over every point (Basilisk's way), Basilisk's."""
    from ..reporting import markdown_table

    theirs = summary["basilisk"].get("fitted_orders", {})
    rows = []
    for engine, e in summary["engines"].items():
        for s, f in e["fitted_orders"].items():
            rows.append([s, ENGINE_SHORT[engine], f["formal_order"], _e(f["order"]),
                         ", ".join(f"{d:g}" for d in f["fit_dt"]), _e(f["order_all_points"]),
                         _e(theirs.get(s)) if engine == "bsm" else "-"])
    return markdown_table(["scheme", "engine", "formal order", "fitted order (smallest steps)", "fit steps [s]",
                           "fitted over every point", "[Basilisk] over every point"], rows)


def _near_floor(summary, engine, err) -> bool:
    e = summary["engines"][engine]
    return err is not None and err <= e["floor_margin"] * e["reference_floor_attitude_rad"]


def _err_cell(summary, engine, err) -> str:
    return _e(err) + (" (near floor)" if _near_floor(summary, engine, err) else "")


def variants_table(summary: dict[str, Any]) -> str:
    """Each adaptive point with Basilisk's semantics and the two alternatives; errors within
    the study's floor margin x the reference floor are marked (their ratios measure the reference)."""
    from ..reporting import markdown_table

    rows = []
    for engine, e in summary["engines"].items():
        for v in e["variant_shift"]:
            cells = [ENGINE_SHORT[engine], v["scheme"], f"{v['tol']:g}"]
            base = v["basilisk"]
            cells += [_err_cell(summary, engine, base["attitude_error_rad"]), base["rhs_evaluations"]]
            for name in ("extrapolate", "components"):
                x = v.get(name)
                if x is None:
                    cells += ["same as Basilisk's" if name == "components" and engine == "mujoco" else "-", "-"]
                elif x["status"] != "ok":
                    cells += [x["status"], "-"]
                else:
                    cells += [f"{_err_cell(summary, engine, x['attitude_error_rad'])} (x{_e(x.get('error_ratio'))})",
                              f"{x['rhs_evaluations']} (x{_e(x.get('evaluations_ratio'))})"]
            rows.append(cells)
    return markdown_table(["engine", "scheme", "tol", "Basilisk: error [rad]", "evaluations",
                           "extrapolate: error (ratio)", "evaluations (ratio)", "components: error (ratio)",
                           "evaluations (ratio)"], rows)


def variants_text(summary: dict[str, Any]) -> str:
    """What the two options do to the adaptive points, from the points above the floor margin:
    the range of error and evaluation ratios, and the BSM with one norm per component beside
    MuJoCo (which groups per component)."""
    lines = []
    above = {}
    for engine, e in summary["engines"].items():
        for name in ("extrapolate", "components"):
            pts = [(v, v[name]) for v in e["variant_shift"] if v.get(name) and "error_ratio" in v[name]
                   and not _near_floor(summary, engine, v["basilisk"]["attitude_error_rad"])
                   and not _near_floor(summary, engine, v[name]["attitude_error_rad"])]
            above[(engine, name)] = pts
            if not pts:
                continue
            r = sorted(x["error_ratio"] for _, x in pts)
            n = sorted(x["evaluations_ratio"] for _, x in pts)
            cost = ("exactly the same evaluations" if n[0] == n[-1] == 1.0 else
                    f"{n[0]:.3g} to {n[-1]:.3g} times the evaluations")
            what = "propagating the higher-order solution" if name == "extrapolate" else "one error norm per component"
            lines.append(f"- **{ENGINE_SHORT[engine]}, {what}** ({len(pts)} points above the floor margin): the error "
                         f"changes by a factor {r[0]:.2g} to {r[-1]:.2g} (median {r[len(r) // 2]:.2g}), with {cost}.")
    mj = {(v["scheme"], v["tol"]): v["basilisk"] for v in summary["engines"]["mujoco"]["variant_shift"]}
    pairs = [(v["basilisk"], x, mj.get((v["scheme"], v["tol"]))) for v, x in above.get(("bsm", "components"), [])]
    pairs = [(b, x, m) for b, x, m in pairs if m and m["attitude_error_rad"]
             and not _near_floor(summary, "mujoco", m["attitude_error_rad"])]
    if pairs:
        d = [abs(x["attitude_error_rad"] / m["attitude_error_rad"] - 1.0) for _, x, m in pairs]
        g = [abs(b["attitude_error_rad"] / m["attitude_error_rad"] - 1.0) for b, _, m in pairs]
        lines.append(f"- **BSM beside MuJoCo** (whose norm is per component), {len(pairs)} points: with one norm per "
                     f"component the BSM's errors are within {100 * max(d):.2g} % of MuJoCo's; with Basilisk's "
                     f"grouping (one norm per registered state) they differ by up to {100 * max(g):.2g} %.")
    return "\n".join(lines) + "\n"


def stops_table(summary: dict[str, Any]) -> str:
    """Every configuration that diverged or was refused, with the first words of its message."""
    from ..reporting import markdown_table

    rows = [[config_label(r), ENGINE_SHORT[r["engine"]], r["status"], (r["message"] or "")[:160]]
            for r in summary["rows"] if r["status"] != "ok"]
    return markdown_table(["configuration", "engine", "status", "message"], rows) if rows else "Nothing diverged.\n"


def harness_table(summary: dict[str, Any]) -> str:
    """Where the study's wall time goes, and the sweep's wall time at each worker count."""
    from ..reporting import markdown_table

    h = summary["harness"]
    rows = [["study wall time", _e(h["study_wall_s"])], ["ideal (compile + propagate, busiest worker)",
                                                         _e(h["ideal_wall_s"])],
            ["of which compiling", _e(h["compile_critical_worker_s"])],
            ["of which propagating", _e(h["runs_critical_worker_s"])],
            ["harness (the rest)", _e(h["harness_s"])]]
    rows += [[f"  {k.replace('_', ' ')}", _e(v)] for k, v in h["parts_s"].items()]
    rows += [["compile, all workers", _e(h["compile_s"])], ["  CPU time of it", _e(h["compile_cpu_s"])],
             ["propagation, all workers", _e(h["runs_s"])], ["  CPU time of it", _e(h["runs_cpu_s"])],
             ["engine builds (excluded from the wall times)", _e(h["build_s"])]]
    text = markdown_table(["part", "time [s]"], rows)
    wrows = [[k, _e(v["sweep_wall_s"]), _e(v["startup_s"]), _e(v["compile_s"]), _e(v["compile_cpu_s"]),
              _e(v["runs_s"]), _e(v["runs_cpu_s"])]
             for k, v in summary["by_workers"].items()]
    text += "\n" + markdown_table(["workers", "sweep wall [s]", "cluster start-up [s]", "compile, summed [s]",
                                    "its CPU time [s]", "propagation, summed [s]", "its CPU time [s]"], wrows)
    note = parallel_capacity.describe(summary.get("by_workers_capacity"))
    return text + ("\n\n" + note if note else "")


BASILISK_SHORT = {"basilisk_bsm": "Basilisk spacecraft", "basilisk_mjscene": "Basilisk MJScene"}


def side_by_side_table(summary: dict[str, Any]) -> str:
    """Per configuration and engine: our wall time beside Basilisk's (same scheme, step and
    tolerance, timed in alternation), the speedup and the target; a note when Basilisk was not
    timed or both ran a shorter horizon (the wall times are then those of the shorter one)."""
    from ..reporting import markdown_table

    b = summary.get("basilisk_side_by_side")
    if not b or not b["included"]:
        return _not_timed(b)
    rows = []
    for e in b["rows"]:
        diff = e["final_attitude_difference_rad"]
        rows.append([config_label(e), ENGINE_SHORT[e["engine"]], BASILISK_SHORT[e["basilisk_engine"]],
                     _e(e["ours_wall_measured_s"]), _e(e["basilisk_wall_measured_s"]),
                     _speedup_cell(e), f"{e['target']:g}",
                     "-" if e["meets_target"] is None else ("yes" if e["meets_target"] else "no"),
                     "-" if diff is None else _e(diff), e["status"] if e["status"] != "ok" else ""])
    table = markdown_table(["configuration", "engine", "Basilisk's engine", "ours [s]", "Basilisk [s]",
                            "speedup", "target", "meets target", "final attitude ours vs Basilisk [rad]", "note"],
                           rows)
    horizon = (f"both over the first {b['horizon_s']:g} s of the {b['tf_s']:g} s horizon (the wall times of that "
               f"part, the attitudes compared at its end)" if b["scaled_to_tf"]
               else f"both over the whole {b['tf_s']:g} s horizon")
    which = "every configuration of the sweep with Basilisk's semantics" if b["configs"] == "all" \
        else "Basilisk's own list of configurations"
    trial = (f"trials of at least {b['min_trial_s']:g} s (a shorter run repeated back to back, timed as the mean)"
             if b.get("min_trial_s") else "trials of one run each")
    lines = [f"Basilisk timed on {which}, each configuration beside ours in one process, in alternating {trial}; "
             f"{horizon}. Benchmark numbers of a shared machine, reported, not asserted."]
    for engine, s in b["per_engine"].items():
        if s["n_timed"]:
            lines.append(f"- **{ENGINE_SHORT[engine]}** vs {BASILISK_SHORT[s['basilisk_engine']]}: speedup "
                         f"{s['speedup_min']:.3g} to {s['speedup_max']:.3g} (median {s['speedup_median']:.3g}); "
                         f"{s['n_meeting_target']} of {s['n_timed']} configurations at or above the target "
                         f"{s['target']:g}x{_passes_text(s)}; summed wall time {s['ours_wall_sum_s']:.3g} s (ours) "
                         f"vs {s['basilisk_wall_sum_s']:.3g} s (Basilisk).")
    if any(e.get("speedup_trials") and len(e["speedup_trials"]) > 1 for e in b["rows"]):
        lines.append("\nIn brackets after a speedup: its lowest and highest value within one pass of the trials "
                     "(Basilisk's trial and ours beside it), how far one reading moves on this machine.")
    return table + "\n\n" + "\n".join(lines)


def _not_timed(block: dict[str, Any] | None) -> str:
    """What a side-by-side table says when Basilisk's engines were not timed."""
    return f"Basilisk's engines were not timed: {block['reason'] if block else 'no side-by-side block'}."


def per_scheme_table(summary: dict[str, Any]) -> str:
    """Per engine and scheme of the side by side: the configurations timed, the median speedup,
    and the median cost of one derivative evaluation on each side (its wall time over the
    horizon divided by our count of evaluations over it: both sides take the same steps);
    a sentence instead when Basilisk was not timed or no evaluation was counted."""
    from ..reporting import markdown_table

    b = summary.get("basilisk_side_by_side")
    if not b or not b["included"]:
        return _not_timed(b)
    rows = []
    for engine, s in b["per_engine"].items():
        for scheme, agg in s.get("per_scheme", {}).items():
            theirs, ours = agg["basilisk_us_per_evaluation_median"], agg["ours_us_per_evaluation_median"]
            rows.append([ENGINE_SHORT[engine], BASILISK_SHORT[s["basilisk_engine"]], scheme, str(agg["n_timed"]),
                         f"{agg['speedup_median']:.3g}", "-" if theirs is None else f"{theirs:.3g}",
                         "-" if ours is None else f"{ours:.3g}"])
    if not rows:
        return "No configuration was timed on both sides."
    return markdown_table(["engine", "Basilisk's engine", "scheme", "configurations", "median speedup",
                           "Basilisk [us per evaluation]", "ours [us per evaluation]"], rows)


def _speedup_cell(e: dict[str, Any]) -> str:
    """A side-by-side speedup, with the range of its passes when there are several."""
    from ..reporting import ratio_with_range

    if e["speedup"] is None:
        return "-"
    return ratio_with_range(e["speedup"], e.get("speedup_trials"), lambda v: f"{v:.3g}")


def _passes_text(s: dict[str, Any]) -> str:
    """How many configurations met the target on every pass of the trials and on none."""
    if "n_meeting_target_every_pass" not in s:
        return ""
    return (f" ({s['n_meeting_target_every_pass']} on every pass of the trials, "
            f"{s['n_meeting_target_no_pass']} on none)")
