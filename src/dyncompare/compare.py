"""``dyncompare compare my_case.toml``: a user's own case on every engine, with the same
outputs a scenario writes.

Builds the case from the file (:mod:`dyncompare.user_case`), runs it on its engines
(ours, and Basilisk's when the extra is installed and the file asks for them), and writes
into the results folder, all together or nothing:

* ``<name>.json``: the case as run, every pairwise comparison (max over the samples of
  the hub attitude principal angle, rate, CoM position, wheel speeds, hinge angles), the
  conservation diagnostics of every engine (:mod:`dyncompare.diagnostics`) and the
  propagation times;
* ``<name>_attitude.svg``, ``<name>_com.svg``, ``<name>_rate.svg``;
* ``<name>_<engine>.npz``: the trajectory itself, arrays named as in
  :class:`~dyncompare.engines.Trajectory`, with a ``units`` entry (JSON) naming each unit.
"""

from __future__ import annotations

import io
import itertools
import json
from typing import Any

import numpy as np

from . import metrics
from .case import Case
from .diagnostics import diagnostics
from .engines import Trajectory
from .io import ResultSet, provenance
from .paths import resolve_results_dir
from .plotting import PALETTE, new_figure, project_style, semilogy_floor
from .runner import run_case
from .user_case import load_case

#: units of the Trajectory arrays written to the .npz files
UNITS = {"t_s": "s", "r_CN_N": "m", "v_CN_N": "m/s", "sigma_BN": "MRP (-)", "omega_BN_B": "rad/s",
         "wheel_speeds": "rad/s", "panel_theta": "rad", "panel_theta_dot": "rad/s"}
ENGINE_COLORS = {"bsm": PALETTE["bsm"], "mujoco": PALETTE["mujoco"], "basilisk_bsm": PALETTE["analytic"],
                 "basilisk_mjscene": PALETTE["cross"]}


def npz_bytes(traj: Trajectory) -> bytes:
    """The trajectory as an ``.npz`` (arrays of :data:`UNITS` that it has, and ``units``)."""
    arrays = {k: np.asarray(getattr(traj, k)) for k in UNITS if getattr(traj, k) is not None}
    buf = io.BytesIO()
    np.savez(buf, **arrays, engine=np.array(traj.engine), units=np.array(json.dumps({k: UNITS[k] for k in arrays})))
    return buf.getvalue()


def comparisons(trajectories: dict[str, Trajectory]) -> dict[str, dict[str, float]]:
    """``{"a_vs_b": {quantity: max difference}}`` for every pair of engines."""
    out = {}
    for a, b in itertools.combinations(trajectories, 2):
        ta, tb = trajectories[a], trajectories[b]
        d = {"com_position_max_m": float(metrics.position_difference(ta.r_CN_N, tb.r_CN_N).max())}
        if ta.sigma_BN is not None:
            d["attitude_max_rad"] = float(metrics.attitude_difference(ta.sigma_BN, tb.sigma_BN).max())
            d["rate_max_radps"] = float(metrics.vector_difference(ta.omega_BN_B, tb.omega_BN_B).max())
        if ta.wheel_speeds.size:
            d["wheel_speed_max_radps"] = float(metrics.vector_difference(ta.wheel_speeds, tb.wheel_speeds).max())
        if ta.panel_theta.size:
            d["hinge_theta_max_rad"] = float(np.abs(ta.panel_theta - tb.panel_theta).max())
        out[f"{a}_vs_{b}"] = d
    return out


def _diagnostics_block(case: Case, traj: Trajectory) -> dict[str, float]:
    if traj.sigma_BN is None:
        return {"orbital_energy_drift": metrics.energy_drift(case.mu, traj.r_CN_N, traj.v_CN_N)} if case.mu else {}
    d = diagnostics(case, traj)
    return {"total_energy_drift": d.drift("total_energy_J"), "angular_momentum_about_com_drift": d.drift("H_C_N"),
            "angular_momentum_about_N_drift": d.drift("H_N"), "initial_total_energy_J": float(d.total_energy_J[0])}


def _conserved(case: Case) -> dict[str, bool]:
    """Which diagnostics the physics conserves for this case (the drifts are meaningful
    as errors only where it does)."""
    no_inputs = all(s.is_zero for s in case.inputs.schedules)
    undamped = all(p.c == 0.0 for p in case.spacecraft.panels)
    return {"energy": no_inputs and undamped, "angular_momentum_about_com": no_inputs and case.mu == 0.0,
            "angular_momentum_about_N": no_inputs}


@project_style()
def figures(name: str, trajectories: dict[str, Trajectory]) -> dict[str, Any]:
    """``attitude`` and ``com`` (each engine against the first), ``rate`` (every engine)."""
    figs = {}
    if next(iter(trajectories.values())).sigma_BN is not None:
        figs["attitude"] = _difference_figure(name, trajectories, metrics.attitude_difference, "sigma_BN",
                                              "hub attitude", "hub attitude difference [rad]")
        fig, axes = new_figure(nrows=3, figsize=(7.0, 6.0), sharex=True)
        for i, ax in enumerate(axes):
            for e, tr in trajectories.items():
                ax.plot(tr.t_s, tr.omega_BN_B[:, i], color=ENGINE_COLORS.get(e), lw=1.0, label=e)
            ax.set_ylabel(f"$\\omega_{'xyz'[i]}$ [rad/s]")
        axes[0].set_title(f"{name}: hub rates")
        axes[0].legend(loc="best", fontsize=8)
        axes[-1].set_xlabel("time [s]")
        figs["rate"] = fig
    figs["com"] = _difference_figure(name, trajectories, metrics.position_difference, "r_CN_N", "system CoM",
                                     "system CoM difference [m]")
    return figs


def _difference_figure(name: str, trajectories: dict[str, Trajectory], difference, field: str, what: str,
                       ylabel: str):
    """Each engine's ``difference(first.field, engine.field)`` against the first engine over time
    [s], log scale (exact zeros at 1e-18); ``what`` names the quantity in the title, ``ylabel``
    carries its unit."""
    first, *others = list(trajectories)
    ref = trajectories[first]
    fig, ax = new_figure()
    for e in others:
        ax.semilogy(ref.t_s, semilogy_floor(difference(getattr(ref, field), getattr(trajectories[e], field))),
                    color=ENGINE_COLORS.get(e), label=f"{e} vs {first}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{ylabel} (exact zeros at 1e-18)")
    ax.set_title(f"{name}: {what}, each engine against {first}")
    ax.legend(loc="best")
    return fig


def summary(case: Case, trajectories: dict[str, Trajectory], source: str) -> dict[str, Any]:
    """The JSON summary of a compared case."""
    return {
        "case": case.name, "source": source, "description": case.describe(), "provenance": provenance(),
        "engines": list(trajectories), "n_samples": next(iter(trajectories.values())).n_samples,
        "dt_s": case.grid.dt, "n_steps": case.grid.n_steps,
        "comparisons": comparisons(trajectories),
        "diagnostics": {e: _diagnostics_block(case, t) for e, t in trajectories.items()},
        "conserved": _conserved(case),
        "runtime_s": {e: t.runtime_s for e, t in trajectories.items()},
    }


def compare_file(path, results_dir=None) -> tuple[dict[str, Any], list]:
    """Load, run and write one case file; returns ``(summary, files written)``."""
    case = load_case(path)
    if len(case.engines) < 2:
        raise ValueError(f"engines = {list(case.engines)!r} is invalid: expected at least two engines to compare")
    trajectories = run_case(case)
    s = summary(case, trajectories, str(path))
    rs = ResultSet(resolve_results_dir(results_dir if results_dir is not None else "results"))
    rs.add_json(f"{case.name}.json", s)
    for fig_name, fig in figures(case.name, trajectories).items():
        rs.add_figure(f"{case.name}_{fig_name}.svg", fig)
    for e, tr in trajectories.items():
        rs.add_bytes(f"{case.name}_{e}.npz", npz_bytes(tr))
    return s, rs.commit()
