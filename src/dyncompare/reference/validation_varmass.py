"""Validation of the variable-mass scenario against Basilisk's BSM: three engines, not four.

scenarioCompareVariableMass has no place in :data:`dyncompare.reference.validation.CASES`:
Basilisk models it on its BSM only (``basilisk_mjscene`` refuses a
:class:`~dyncompare.case.varmass.VarMassCase`), so there is no MJScene to hold our MuJoCo
engine against. :func:`run_varmass` runs the scenario's case through
:func:`dyncompare.runner.run_case` on our BSM, our MuJoCo engine and Basilisk's BSM
(:mod:`dyncompare.reference.basilisk_varmass`), plus our MuJoCo engine once more with
``mujoco_gravity="uniform"`` (the BSM's field), and compares, sample by sample:

``bsm_vs_basilisk``
    our BSM against Basilisk's (the same variable-mass equations on the same RK4, with
    Basilisk's first-stage zero mass flow reproduced): round-off, tolerances below;
``mujoco_vs_bsm``
    our MuJoCo engine (per-body gravity, the scenario's default) against our BSM: the
    masses are identical; the rest is the model difference, reported, not bounded;
``mujoco_uniform_vs_bsm``
    our MuJoCo engine with uniform gravity against our BSM: the same ODE, round-off. That
    this pair agrees while ``mujoco_vs_bsm`` does not isolates the cause: per-body gravity.

:func:`burn_rows` puts the series' metrics (:func:`dyncompare.varmass_metrics.burn_metrics`)
of all four runs beside Basilisk's documented figures. SI units (m, m/s, kg, rad, rad/s, s).
Propagating needs PyPI ``bsk==2.12.1``; the module imports without it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import metrics
from ..case.varmass import VarMassCase
from ..engines import Trajectory
from ..runner import plan
from ..scenarios import compare_variable_mass as vm
from ..varmass_metrics import VarMassHistory, burn_metrics
from .documented import VARIABLE_MASS_COMPONENT_FIGURES, VARIABLE_MASS_FIGURES

__all__ = [
    "BURN_ANGLE_TOL_RAD",
    "BURN_REL_TOL",
    "ENGINES",
    "PAIRS",
    "SCENARIO",
    "SERIES_FIGURES",
    "VarMassResult",
    "burn_rows",
    "check_burn",
    "check_tolerances",
    "difference_rows",
    "history_differences",
    "run_varmass",
    "summary",
    "tolerance_margins",
    "tolerances",
]

SCENARIO = vm.NAME
#: the runs: our two engines and Basilisk's BSM on the scenario's case, and our MuJoCo engine
#: with the BSM's uniform gravity (the cause experiment)
ENGINES = ("bsm", "mujoco", "basilisk_bsm")
SAME_GRAVITY = "mujoco_uniform"
#: pair name -> (run, run)
PAIRS = {
    "bsm_vs_basilisk": ("bsm", "basilisk_bsm"),
    "mujoco_vs_bsm": ("mujoco", "bsm"),
    "mujoco_uniform_vs_bsm": (SAME_GRAVITY, "bsm"),
}

# --------------------------------------------------------------------------------------
# tolerances, sample by sample (check_tolerances)
# --------------------------------------------------------------------------------------

#: our BSM against Basilisk's BSM, the 900 s burn at the defaults, every step sampled (18001
#: samples). Measured: hub attitude 1.25e-11 rad at 900 s (growing like t^2: 1.9e-13 at 100 s,
#: 5.6e-12 at 600 s), body rate 2.9e-14 rad/s, system CoM 1.4e-7 m (hub origin 1.1e-7 m; one
#: ulp of the 7000 km position is 9.3e-10 m, 18000 steps of it 1.7e-5 m), CoM velocity
#: 6.3e-10 m/s, total and tank mass identical (0 kg), CoM in B 4.2e-15 m, spring-mass-damper
#: displacements 3.3e-14 m, pendulum angles 7.5e-14 rad. The bounds are those of the other
#: BSM cases (validation.BSM_*: 1e-9 rad, 1e-6 m) where they fit, else ~100x the measured.
VARMASS_BSM_TOL = {
    "attitude_rad": 1e-9,
    "rate_radps": 1e-11,
    "com_position_m": 1e-6,
    "com_velocity_mps": 1e-8,
    "mass_kg": 1e-9,
    "tank_mass_kg": 1e-9,
    "com_B_m": 1e-12,
    "rho_m": 1e-9,
    "pendulum_rad": 1e-9,
}
#: our MuJoCo engine (either gravity) against our BSM: the same depletion law in the same
#: arithmetic, so the masses are identical (measured 0 kg); the bound is the BSM's
MASS_TOL_KG = VARMASS_BSM_TOL["mass_kg"]
#: our MuJoCo engine with uniform gravity against our BSM: the same ODE by two codes.
#: Measured over the burn: attitude 2.6e-12 rad (the scenario's bound
#: compare_variable_mass.SAME_MODEL_ATTITUDE_RAD = 1e-9 rad), body rate 5.3e-15 rad/s, CoM
#: 7.4e-8 m, CoM velocity 1.8e-10 m/s, CoM in B 1.8e-15 m, slosh 1.7e-14 m and 3.1e-14 rad:
#: the BSM-vs-Basilisk bounds hold for it too.
SAME_GRAVITY_TOL = {**VARMASS_BSM_TOL, "attitude_rad": vm.SAME_MODEL_ATTITUDE_RAD}

#: issue 15's bounds on the burn metrics, ours against Basilisk's live run: mass, CoM shift and
#: semi-major-axis rise within 1e-9 relative (measured: mass identical, CoM shift 3e-14,
#: a rise 1.3e-12), the angle to the velocity frame at 900 s within 1e-6 rad (measured 6e-12)
BURN_REL_TOL = 1e-9
BURN_ANGLE_TOL_RAD = 1e-6
#: the metrics held to BURN_REL_TOL (the angle is held to BURN_ANGLE_TOL_RAD)
BURN_REL_KEYS = ("mass_final_kg", "propellant_used_kg", "com_shift_z_m", "semi_major_axis_rise_m",
                 "speed_change_m_s", "pitch_rate_retention")

#: Basilisk's documented figures (bsk 2.12.1, the defaults): metric -> (value, half a unit of
#: its last digit). The burn metrics' and the CoM shift and damper amplitudes (:mod:`.documented`).
SERIES_FIGURES: dict[str, tuple[float, float]] = {**VARIABLE_MASS_FIGURES, **VARIABLE_MASS_COMPONENT_FIGURES}

#: the rows of burn_rows: (metric key, what it is)
BURN_METRICS = (
    ("mass_initial_kg", "initial mass [kg]"),
    ("mass_final_kg", "final mass [kg]"),
    ("propellant_used_kg", "propellant used [kg]"),
    ("propellant_depleted_fraction", "tank load depleted [-]"),
    ("wet_mass_change_fraction", "wet-mass change [-]"),
    ("com_shift_z_m", "CoM shift along body z [m]"),
    ("semi_major_axis_rise_m", "semi-major-axis rise (hub origin) [m]"),
    ("speed_change_m_s", "speed change (hub origin) [m/s]"),
    ("rocket_delta_v_m_s", "rocket-equation delta-v [m/s]"),
    ("angle_to_velocity_frame_rad", "angle to the velocity frame at the end [rad]"),
    ("pitch_rate_retention", "pitch-rate retention [-]"),
    ("max_abs_rho_x_m", "max abs rho_x [m]"),
    ("max_abs_rho_y_m", "max abs rho_y [m]"),
    ("max_abs_phi_rad", "max abs phi [rad]"),
    ("max_abs_theta_rad", "max abs theta [rad]"),
)

#: Basilisk's sphericalPendulum changes chart after a step where |cos theta| < sqrt(2)/2
#: (tests/test_varmass_basilisk.py); ours keeps its fixed chart, so the angles compare only
#: while |theta| stays below pi/4 (the bob position enters the CoM in B, compared always)
_CHART_THETA_RAD = math.pi / 4.0


def history_differences(a: VarMassHistory, b: VarMassHistory, angles: bool = True) -> dict[str, np.ndarray]:
    """Per-sample differences of two variable-mass histories on the same grid.

    Keys: ``attitude_rad`` (principal angle), ``rate_radps``, ``com_position_m``,
    ``com_velocity_mps`` (norms), ``mass_kg``, ``tank_mass_kg`` (abs), ``com_B_m`` (norm of the
    CoM in B), ``rho_m`` (max abs over the dampers) and, with ``angles``, ``pendulum_rad``
    (max abs of phi and theta).
    """
    if a.t.shape != b.t.shape or not np.allclose(a.t, b.t, rtol=1e-12, atol=1e-9):
        raise ValueError("the histories are on different time grids")
    out = {
        "attitude_rad": metrics.attitude_difference(a.sigma_BN, b.sigma_BN),
        "rate_radps": metrics.vector_difference(a.omega_BN_B, b.omega_BN_B),
        "com_position_m": metrics.position_difference(a.r_CN_N, b.r_CN_N),
        "com_velocity_mps": metrics.position_difference(a.v_CN_N, b.v_CN_N),
        "mass_kg": np.abs(a.m_total - b.m_total),
        "tank_mass_kg": np.abs(a.m_tank - b.m_tank),
        "com_B_m": np.linalg.norm(a.c_B - b.c_B, axis=1),
    }
    if a.rho.shape[1] and a.rho.shape == b.rho.shape:
        out["rho_m"] = np.abs(a.rho - b.rho).max(axis=1)
    if angles:
        out["pendulum_rad"] = np.maximum(np.abs(a.phi - b.phi), np.abs(a.theta - b.theta))
    return out


@dataclass
class VarMassResult:
    """The variable-mass case on our two engines, Basilisk's BSM and our MuJoCo with uniform gravity.

    Attributes
    ----------
    params : dict
        The validated scenario parameters.
    case : VarMassCase
        The scenario's ``main`` case (the one every run was built from).
    trajectories : dict
        ``bsm``, ``mujoco``, ``basilisk_bsm``, ``mujoco_uniform``: each with ``extras["history"]``.
    runtime_s : dict
        Propagation wall time of each run [s].
    """

    params: dict
    case: VarMassCase
    trajectories: dict
    runtime_s: dict = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def label(self) -> str:
        return SCENARIO

    @property
    def tf_s(self) -> float:
        return float(self.case.grid.tf)

    @property
    def n_steps(self) -> int:
        return int(self.case.grid.n_steps)

    def history(self, run: str) -> VarMassHistory:
        return self.trajectories[run].extras["history"]

    @property
    def angles_comparable(self) -> bool:
        """The pendulum stayed in the chart region of Basilisk's sphericalPendulum."""
        return bool(np.abs(self.history("bsm").theta).max() < _CHART_THETA_RAD)

    def differences(self) -> dict[str, dict[str, np.ndarray]]:
        """Per-sample differences of each of :data:`PAIRS` (:func:`history_differences`)."""
        if "differences" not in self._cache:
            self._cache["differences"] = {
                name: history_differences(self.history(a), self.history(b), self.angles_comparable)
                for name, (a, b) in PAIRS.items()}
        return self._cache["differences"]

    def burn(self) -> dict[str, dict[str, Any]]:
        """The series' metrics of each run (:func:`~dyncompare.varmass_metrics.burn_metrics`),
        with ``com_shift_z_m`` and ``max_abs_rho_x_m`` / ``_y_m`` / ``_z_m`` split out."""
        if "burn" not in self._cache:
            isp = self.case.spacecraft.thruster.isp
            out = {}
            for run in self.trajectories:
                m = burn_metrics(self.history(run), self.params["mu"], isp)
                m["com_shift_z_m"] = m["com_shift_B_m"][2]
                for axis, rho in zip("xyz", m["max_abs_rho_m"]):
                    m[f"max_abs_rho_{axis}_m"] = rho
                out[run] = m
            self._cache["burn"] = out
        return self._cache["burn"]

    def metrics(self) -> dict[str, Any]:
        """The maxima of :meth:`differences` per pair, the burn metrics per run, the header."""
        return {
            "scenario": SCENARIO,
            "dt": float(self.case.grid.dt),
            "n_steps": self.n_steps,
            "tf_s": self.tf_s,
            "n_samples": int(self.history("bsm").t.size),
            "first_stage_zero_flow": bool(self.case.first_stage_zero_flow),
            "mujoco_gravity": self.case.options.mujoco_gravity,
            "pendulum_angles_compared": self.angles_comparable,
            **{name: {k: float(np.max(v)) for k, v in d.items()} for name, d in self.differences().items()},
            "burn": self.burn(),
            "runtime_s": dict(self.runtime_s),
        }


def _same_gravity(case: VarMassCase) -> VarMassCase:
    return case.replace(options=dataclasses.replace(case.options, mujoco_gravity="uniform"),
                        name=f"{case.name}, MuJoCo gravity uniform")


def run_varmass(**overrides: Any) -> VarMassResult:
    """Build the scenario's ``main`` case and run it on :data:`ENGINES` and on our MuJoCo
    engine with uniform gravity, every run through the runner from that one case.

    Parameters
    ----------
    **overrides
        Parameters of scenarioCompareVariableMass (``ValueError`` for unknown names or bad
        values), e.g. ``duration_s=40.0``. ``mujoco_gravity`` must stay ``"per_body"`` (the
        uniform run is the experiment), the thruster on (``use_thruster=False`` has no burn).
    """
    params = vm.validate_parameters(**overrides)
    if params["mujoco_gravity"] != "per_body":
        raise ValueError(f"parameter 'mujoco_gravity' = {params['mujoco_gravity']!r} is invalid here: expected "
                         "'per_body' (the validation runs the uniform field itself)")
    if not params["use_thruster"]:
        raise ValueError("parameter 'use_thruster' = False is invalid here: the validation compares a burn")
    case = vm.cases(params)["main"]
    runs = {**{e: plan(case, e) for e in ENGINES}, SAME_GRAVITY: plan(_same_gravity(case), "mujoco")}
    tr: dict[str, Trajectory] = {}
    runtime = {}
    for key, run in runs.items():
        start = time.perf_counter()
        traj = run.execute()
        wall = time.perf_counter() - start
        runtime[key] = float(traj.runtime_s) if math.isfinite(traj.runtime_s) else wall
        tr[key] = traj
    n = {k: v.n_samples for k, v in tr.items()}
    if len(set(n.values())) != 1:
        raise RuntimeError(f"the runs have different numbers of samples: {n}")
    return VarMassResult(params, case, tr, runtime)


def tolerances(result: VarMassResult) -> dict[str, dict[str, float]]:
    """The tolerance of each checked quantity of each pair (the same at every sample)."""
    return {
        "bsm_vs_basilisk": dict(VARMASS_BSM_TOL),
        "mujoco_vs_bsm": {"mass_kg": MASS_TOL_KG, "tank_mass_kg": MASS_TOL_KG},
        "mujoco_uniform_vs_bsm": dict(SAME_GRAVITY_TOL),
    }


def check_tolerances(result: VarMassResult) -> list[str]:
    """Every quantity exceeding its tolerance at some sample, as text (empty: it passes)."""
    return metrics.tolerance_failures(SCENARIO, result.differences(), tolerances(result), result.history("bsm").t)


def tolerance_margins(result: VarMassResult) -> dict[str, dict[str, float]]:
    """``max over samples of difference / tolerance`` per checked quantity (< 1 passes)."""
    return metrics.tolerance_margins(result.differences(), tolerances(result))


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b) if b != 0 else (0.0 if a == b else math.inf)


def check_burn(result: VarMassResult) -> list[str]:
    """The burn metrics against issue 15's bounds, as text (empty: they pass).

    Our BSM against Basilisk's live run: :data:`BURN_REL_KEYS` within :data:`BURN_REL_TOL`
    relative, the final angle to the velocity frame within :data:`BURN_ANGLE_TOL_RAD`. At the
    defaults, Basilisk's live run also reproduces its documented figures (:data:`SERIES_FIGURES`, to the
    digits quoted).
    """
    b = result.burn()
    ours, bsk = b["bsm"], b["basilisk_bsm"]
    failures = [f"burn {k}: our BSM {ours[k]!r} vs Basilisk {bsk[k]!r}, relative {_rel(ours[k], bsk[k]):.3g} > "
                f"{BURN_REL_TOL:g}" for k in BURN_REL_KEYS if not _rel(ours[k], bsk[k]) <= BURN_REL_TOL]
    k = "angle_to_velocity_frame_rad"
    if not abs(ours[k] - bsk[k]) <= BURN_ANGLE_TOL_RAD:
        failures.append(f"burn {k}: our BSM {ours[k]!r} vs Basilisk {bsk[k]!r} > {BURN_ANGLE_TOL_RAD:g} rad apart")
    if vm.at_defaults(result.params):
        for key, (want, tol) in SERIES_FIGURES.items():
            if not abs(bsk[key] - want) <= tol:
                failures.append(f"burn {key}: Basilisk {bsk[key]!r} vs its documented {want!r} (+- {tol:g})")
    return failures


def difference_rows(result: VarMassResult) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)``: per pair and quantity the largest difference over the samples, its
    value at the end, the tolerance ("-" where the difference is the model's, not bounded) and
    difference / tolerance (< 1 passes)."""
    header = ["pair", "quantity", "max over the burn", "at the end", "tolerance", "max / tolerance"]
    names = {"bsm_vs_basilisk": "our BSM vs Basilisk BSM", "mujoco_vs_bsm": "our MuJoCo (per-body gravity) vs our BSM",
             "mujoco_uniform_vs_bsm": "our MuJoCo (uniform gravity) vs our BSM"}
    tol = tolerances(result)
    rows = []
    for pair, d in result.differences().items():
        for q, v in d.items():
            lim = tol[pair].get(q)
            rows.append([names[pair], q, float(np.max(v)), float(v[-1]), "-" if lim is None else lim,
                         "-" if lim is None else float(np.max(v)) / lim])
    return header, rows


def burn_rows(result: VarMassResult) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)``: per metric of the series, Basilisk's documented figure (where the case is
    the default and the documentation gives one, else "-"), Basilisk's BSM run here, our BSM, our
    MuJoCo with per-body and with uniform gravity, and |our BSM - Basilisk| (relative)."""
    header = ["metric", "[Basilisk] documented", "Basilisk BSM", "our BSM", "our MuJoCo (per-body)",
              "our MuJoCo (uniform)", "our BSM vs Basilisk (relative)"]
    b = result.burn()
    defaults = vm.at_defaults(result.params)
    rows = []
    for key, name in BURN_METRICS:
        fig = SERIES_FIGURES.get(key) if defaults else None
        rows.append([name, "-" if fig is None else fig[0], b["basilisk_bsm"][key], b["bsm"][key], b["mujoco"][key],
                     b[SAME_GRAVITY][key], _rel(b["bsm"][key], b["basilisk_bsm"][key])])
    return header, rows


def summary(result: VarMassResult) -> dict[str, Any]:
    """JSON-able: :meth:`VarMassResult.metrics`, the tolerances, the margins and any failure."""
    return {
        **result.metrics(),
        "tolerances": tolerances(result),
        "burn_rel_tol": BURN_REL_TOL,
        "burn_angle_tol_rad": BURN_ANGLE_TOL_RAD,
        "series_figures": {k: v[0] for k, v in SERIES_FIGURES.items()},
        "tolerance_margins": tolerance_margins(result),
        "tolerance_failures": check_tolerances(result) + check_burn(result),
    }
