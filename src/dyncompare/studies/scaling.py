"""How cost grows with work: cost per RK4 step against the number of hinged panels.

A ring of ``n`` identical spring-damper panels around the hub (free floating, the hub
and wheels of the multibody scenarios) is propagated by both engines; the median cost per
step under the runtime protocol is fitted by ``cost = a + b n`` (a fixed cost per step and
a cost per panel), least squares over every count.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..case import Case, TimeGrid
from ..plotting import PALETTE, new_figure, project_style
from ..scenarios.common import ScenarioResult, summary_header
from ..scenarios.parameters import Param, validate
from ..runner import plan
from ..scenarios.compare_rw_panels import validate_parameters as validate_free_flyer
from ..scenarios.spacecraft_models import build_spacecraft, initial_state, inputs
from ..spacecraft import HingedPanel, Spacecraft
from ..timing import fit_affine, machine_description, time_interleaved  # noqa: F401  (fit_affine re-exported)

NAME = "benchmarkScaling"

PARAMETERS: list[Param] = [
    Param("results_dir", "results", kind="path", doc="where the CSV and figure go"),
    Param("panel_counts", [1, 2, 4, 8, 16, 32], "-", "numbers of hinged panels", kind="list", low=1.0),
    Param("dt", 0.02, "s", "integrator step", low=0.0, low_open=True),
    Param("n_steps", 2000, "-", "RK4 steps per timed propagation", kind="int", low=1),
    Param("timing_trials", 5, kind="int", low=1, doc="measured trials per case"),
    Param("include_basilisk", True, kind="bool", doc="also time Basilisk's engines when the extra is installed"),
]


def validate_parameters(**params: Any) -> dict[str, Any]:
    """Defaults filled in and every value checked."""
    params = dict(params)
    for k in ("panel_counts",):
        if k in params and not all(float(v).is_integer() for v in params[k]):
            raise ValueError(f"parameter {k!r} = {params[k]!r} is invalid: expected whole numbers >= 1")
    out = validate(PARAMETERS, params)
    out["panel_counts"] = [int(v) for v in out["panel_counts"]]
    return out


def ring_dcm_HB(phi: float) -> np.ndarray:
    """Hinge frame of a panel at azimuth ``phi`` that extends outward (rotation of
    ``phi + pi`` about z: ``phi = 0`` gives diag(-1, -1, 1), ``phi = pi`` the identity)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[-c, -s, 0.0], [s, -c, 0.0], [0.0, 0.0, 1.0]])


def ring_spacecraft(n_panels: int) -> Spacecraft:
    """Hub + wheels of the multibody scenarios (default parameters) with ``n_panels``
    of its panels equally spaced in azimuth."""
    p = validate_free_flyer()
    base = build_spacecraft(p, False)
    panels = []
    for k in range(n_panels):
        phi = 2.0 * math.pi * k / n_panels
        r_H = p["panel_hinge_x"] * np.array([math.cos(phi), math.sin(phi), 0.0])
        panels.append(HingedPanel(f"panel_{k}", p["panel_mass"], p["panel_inertia"], p["panel_d"], p["panel_k"],
                                  p["panel_c"], r_H, ring_dcm_HB(phi)))
    return Spacecraft(base.hub, base.wheels, panels)


def ring_case(n_panels: int, p: dict[str, Any]) -> Case:
    """The ring spacecraft free floating (the free flyer's initial state and wheel torques),
    ``n_steps`` steps of ``dt``, recorders off."""
    q = validate_free_flyer()
    sc = ring_spacecraft(n_panels)
    return Case(sc, initial_state(q, sc, np.zeros(3), np.zeros(3)), TimeGrid(p["dt"], p["n_steps"], 0), None,
                inputs(q, sc), name=f"ring of {n_panels} panels")


def _basilisk_installed() -> bool:
    try:
        from ..reference import basilisk  # noqa: F401
    except ImportError:
        return False
    return True


def measure(p: dict[str, Any]) -> list[dict[str, Any]]:
    """Median cost per step [s] of each engine for every panel count (setup not timed; each
    Basilisk call builds and initialises a fresh run, whose propagation alone is timed)."""
    rows = []
    engines = ["bsm", "mujoco"]
    if p["include_basilisk"] and _basilisk_installed():
        engines += ["basilisk_bsm", "basilisk_mjscene"]
    for n in p["panel_counts"]:
        case = ring_case(n, p)
        calls = {e: (plan(case, e, record=False).execute if not e.startswith("basilisk")
                     else (lambda e=e: plan(case, e, record=False).execute().runtime_s)) for e in engines}
        med = time_interleaved(calls, p["timing_trials"])
        rows.append({"n_panels": n, **{f"{k}_s_per_step": v / p["n_steps"] for k, v in med.items()}})
    return rows


ENGINE_LABELS = {"bsm": "BSM (ours)", "mujoco": "MuJoCo (ours)", "basilisk_bsm": "Basilisk spacecraft",
                 "basilisk_mjscene": "Basilisk MJScene"}
ENGINE_COLORS = {"bsm": PALETTE["bsm"], "mujoco": PALETTE["mujoco"], "basilisk_bsm": PALETTE["bsm"],
                 "basilisk_mjscene": PALETTE["mujoco"]}


@project_style()
def plot_scaling(n: np.ndarray, rows: list[dict], engines: list[str], fits: dict):
    """Cost per step against the number of panels, one curve per engine with its affine fit (dotted)."""
    fig, ax = new_figure()
    for e in engines:
        cost = np.array([r[f"{e}_s_per_step"] for r in rows]) * 1e6
        style = "o-" if not e.startswith("basilisk") else "s--"
        f = fits[e]
        ax.plot(n, cost, style, color=ENGINE_COLORS[e],
                label=f"{ENGINE_LABELS[e]}: {f['fixed_s'] * 1e6:.3g} us + {f['per_panel_s'] * 1e6:.3g} us/panel")
        grid = np.linspace(0.0, float(n.max()), 50)
        ax.plot(grid, (f["fixed_s"] + f["per_panel_s"] * grid) * 1e6, ":", color=ENGINE_COLORS[e], lw=0.8)
    ax.set_xlabel("number of hinged panels")
    ax.set_ylabel("cost per RK4 step [us]")
    ax.set_title("Cost per step against the number of panels (free floating)")
    ax.set_xlim(0.0, None)
    ax.set_ylim(0.0, None)
    # below the axes: with Basilisk's engines the curves can start anywhere, no corner is always free
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8)
    return fig


def run(save_json: bool = True, results_dir=None, **params: Any) -> ScenarioResult:
    """Measure, fit, plot; write ``scaling_runtime.csv``, ``scaling_runtime.svg`` and a JSON."""
    if results_dir is not None:
        params["results_dir"] = results_dir
    p = validate_parameters(**params)
    rows = measure(p)
    engines = [k[: -len("_s_per_step")] for k in rows[0] if k.endswith("_s_per_step")]
    n = np.array([r["n_panels"] for r in rows])
    fits = {e: fit_affine(n, [r[f"{e}_s_per_step"] for r in rows]) for e in engines}
    fig = plot_scaling(n, rows, engines, fits)
    header = ["Panels"] + [f"{ENGINE_LABELS[e]} [us/step]" for e in engines]
    lines = [",".join(header)] + [
        ",".join([str(r["n_panels"])] + [f"{r[f'{e}_s_per_step'] * 1e6:.3f}" for e in engines]) for r in rows
    ]
    csv_text = "\n".join(lines) + "\n"
    summary = summary_header(NAME, p)
    summary["machine"] = machine_description()
    summary["rows"] = rows
    summary["fit_affine"] = fits
    result = ScenarioResult(p, {}, summary, {"runtime": fig}, csv_text)
    if save_json:
        from ..io import ResultSet
        from ..paths import resolve_results_dir

        rs = ResultSet(resolve_results_dir(p["results_dir"]))
        rs.add_text("scaling_runtime.csv", csv_text)
        rs.add_figure("scaling_runtime.svg", fig)
        rs.add_json("scaling_runtime.json", summary)
        result.files = rs.commit()
    return result
