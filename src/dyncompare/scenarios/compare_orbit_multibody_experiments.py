"""The experiments of scenarioCompareOrbitMultibody: the cause of Part B, and the floor of Part A.

* **Gravity experiment** (extended regime): Part B's attitude difference is attributed to
  the gravity-gradient torque that MuJoCo's per-body forces produce and the BSM's uniform
  field lacks. Four BSM-vs-MuJoCo combinations test it from both sides:
  ``(per_body, none)`` (the scenario), ``(uniform, none)`` (MuJoCo given the BSM's
  gravity), ``(per_body, bodies)`` (the BSM given the torque of the bodies' CoMs) and
  ``(per_body, system_inertia)`` (the BSM given Basilisk's ``GravityGradientEffector``,
  which also resolves the gradient within each body). MuJoCo in the other frame
  (``com_relative``) is run beside them, on both regimes.
* **Torque along the trajectory**: the ``bodies`` torque about the system CoM evaluated
  on a finely sampled run, integrated once (the change of angular momentum it causes,
  against MuJoCo's own) and twice (the attitude it accumulates), which reconciles the
  instantaneous estimate ``3 (mu/a^3) dI / I`` with the scale from the peak difference.
* **Compact floor ensemble**: the compact regime from ``floor_ensemble_draws`` initial
  rates one ulp apart (:mod:`.floors`) over ``floor_ensemble_orbits`` orbits, on both
  engines; and MuJoCo's sensitivity to those ulps in each frame.

Every case here is run by our engines only (:func:`experiment_cases`, picked up by
:func:`dyncompare.scenarios.common.run`); Basilisk's engines do not have the options.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .. import metrics
from ..attitude.momentum import cumulative_integral
from ..case import Case, TimeGrid
from ..case.options import CHOICES, EngineOptions, check_choice
from ..diagnostics import diagnostics
from ..gravity_torque import torque_history
from .common import orbit_elements, orbit_period, require
from .floors import MAX_DRAWS, floor_stats, ulp_cases
from .parameters import Param, check_horizon

#: the notebook parameters of the experiments (defaults: the scenario as Basilisk runs it)
OPTION_PARAMETERS: list[Param] = [
    Param("mujoco_gravity", "per_body", kind="str", doc="MuJoCo gravity: 'per_body' (each body CoM) or 'uniform' "
          "(one field at the system CoM)"),
    Param("bsm_gravity_gradient", "none", kind="str", doc="BSM gravity-gradient torque: 'none', 'bodies' (from the "
          "bodies' CoMs) or 'system_inertia' (Basilisk's GravityGradientEffector)"),
    Param("mujoco_frame", "inertial", kind="str", doc="MuJoCo's world: 'inertial' or 'com_relative' (the "
          "non-rotating frame translating with the system CoM)"),
    Param("floor_ensemble_draws", 16, "-", "one-ulp perturbations of omega0_B in the compact floor ensemble",
          kind="int", low=2, high=MAX_DRAWS),
    Param("floor_ensemble_orbits", 0.5, "-", "horizon of each ensemble run in orbit periods (shorter than n_orbits "
          "to keep the ensemble cheap)", low=0.0, low_open=True),
]
#: the four (mujoco_gravity, bsm_gravity_gradient) combinations of the gravity experiment
COMBINATIONS = (("per_body", "none"), ("uniform", "none"), ("per_body", "bodies"), ("per_body", "system_inertia"))
#: com_relative draws for MuJoCo's one-ulp sensitivity in that frame (few: it is tiny and tight)
COM_RELATIVE_DRAWS = 4
#: samples per main sampling period in the finely recorded run of the torque integral
FINE_SAMPLES_PER_RECORD = 60


def check_parameters(p: dict[str, Any]) -> None:
    """The options are accepted values; the ensemble horizon holds at least one sample."""
    for name in CHOICES:
        try:
            check_choice(name, p[name])
        except ValueError:
            raise ValueError(f"parameter {name!r} = {p[name]!r} is invalid: expected one of "
                             f"{', '.join(map(repr, CHOICES[name]))}") from None
    check_horizon(p, "floor_ensemble_orbits", ensemble_horizon(p), "the ensemble horizon")


def options(p: dict[str, Any]) -> EngineOptions:
    """The engine options of the scenario's own cases (its notebook parameters)."""
    return EngineOptions(p["mujoco_gravity"], p["mujoco_frame"], p["bsm_gravity_gradient"])


def ensemble_horizon(p: dict[str, Any]) -> float:
    """``dt * floor(floor_ensemble_orbits * period / dt)`` [s], at most the scenario's horizon."""
    period = orbit_period(p["mu"], orbit_elements(p))
    return p["dt"] * math.floor(min(p["floor_ensemble_orbits"], p["n_orbits"]) * period / p["dt"])


# ---------------------------------------------------------------------- which runs
def _relevant(engine: str, o: EngineOptions) -> tuple[str, ...]:
    return (o.mujoco_gravity, o.mujoco_frame) if engine == "mujoco" else (o.bsm_gravity_gradient,)


def label(regime: str, engine: str, o: EngineOptions) -> str:
    """Case label of one engine's run of ``regime`` with options ``o``: ``"extended/mujoco/uniform,inertial"``."""
    return f"{regime}/{engine}/{','.join(_relevant(engine, o))}"


def _fine_label() -> str:
    return "extended/bsm/bodies/fine"


def _draw_label(k: int, frame: str | None = None) -> str:
    return f"compact/ulp{k:02d}" + ("" if frame is None else f"/mujoco/{frame}")


def _needed(p: dict[str, Any]) -> list[tuple[str, str, EngineOptions]]:
    """(regime, engine, options) of every single run of the gravity experiment."""
    frame = p["mujoco_frame"]
    runs = []
    for g, b in COMBINATIONS:
        o = EngineOptions(g, frame, b)
        runs.append(("extended", "mujoco", o))
        if b != "bodies":  # the BSM with the bodies' torque is the finely recorded run
            runs.append(("extended", "bsm", o))
    for f in CHOICES["mujoco_frame"]:
        for regime in ("compact", "extended"):
            runs.append((regime, "mujoco", EngineOptions("per_body", f, "none")))
    runs.append(("compact", "bsm", EngineOptions()))
    return runs


def experiment_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The experiment's cases beyond ``cases`` (the scenario's own, whose runs are reused
    where the options agree): one engine each, labelled by :func:`label`; the finely
    recorded BSM run with the ``bodies`` torque; the ensemble draws."""
    main = options(p)
    out: dict[str, Case] = {}
    for regime, engine, o in _needed(p):
        key = label(regime, engine, o)
        if _relevant(engine, o) != _relevant(engine, main) and key not in out:
            out[key] = cases[regime].replace(options=o, engines=(engine,), name=key)
    ext = cases["extended"]
    every = fine_record_every(ext.grid.record_every)
    out[_fine_label()] = ext.replace(options=EngineOptions(bsm_gravity_gradient="bodies"), engines=("bsm",),
                                     grid=dataclasses.replace(ext.grid, record_every=every), name=_fine_label())
    compact = cases["compact"]
    grid = TimeGrid.from_horizon(p["dt"], ensemble_horizon(p), p["record_dt"], horizon_name="floor_ensemble_orbits")
    com_relative = main.replace(mujoco_frame="com_relative")
    for k, draw in enumerate(ulp_cases(compact, p["floor_ensemble_draws"], _draw_label, grid=grid,
                                       options=main).values()):
        out[_draw_label(k)] = draw
        if k < COM_RELATIVE_DRAWS and main.mujoco_frame != "com_relative":
            out[_draw_label(k, "com_relative")] = draw.replace(options=com_relative, engines=("mujoco",),
                                                               name=_draw_label(k, "com_relative"))
    if (grid.n_steps, grid.record_every) != (compact.grid.n_steps, compact.grid.record_every):
        # the unperturbed case over the ensemble horizon
        out["compact/nominal"] = compact.replace(grid=grid, options=main, name="compact/nominal")
    if main.mujoco_frame != "com_relative":
        out["compact/nominal/mujoco/com_relative"] = compact.replace(grid=grid, options=com_relative,
                                                                     engines=("mujoco",))
    return out


def fine_record_every(every: int) -> int:
    """The largest divisor of the main sampling ``every`` [steps] that is at most
    ``every / FINE_SAMPLES_PER_RECORD`` (so the fine samples contain the main ones)."""
    target = max(1, every // FINE_SAMPLES_PER_RECORD)
    return max(d for d in range(1, target + 1) if every % d == 0)


def trajectory(p: dict[str, Any], trajectories: dict, regime: str, engine: str, o: EngineOptions):
    """One engine's run of ``regime`` with options ``o``: the scenario's own when the options
    that matter to that engine agree, else the experiment's."""
    if _relevant(engine, o) == _relevant(engine, options(p)):
        return trajectories[regime][engine]
    return trajectories[label(regime, engine, o)][engine]


def has_experiments(trajectories: dict) -> bool:
    """True when the experiment's runs are among ``trajectories`` (not on Basilisk's engines)."""
    return _fine_label() in trajectories


# ---------------------------------------------------------------------- summaries
def _attitude(a, b) -> np.ndarray:
    return metrics.attitude_difference(a.sigma_BN, b.sigma_BN)


def _samples_per(fine, main) -> int:
    """Fine samples per main sampling period (both grids start at t = 0)."""
    if main.t_s.size < 2:
        return 1
    return int(round((main.t_s[1] - main.t_s[0]) / (fine.t_s[1] - fine.t_s[0])))


def _on_main_samples(fine, main):
    """The finely recorded trajectory ``fine`` at the samples of ``main`` (a copy with only those)."""
    pick = slice(0, None, _samples_per(fine, main))
    picked = dataclasses.replace(fine, t_s=fine.t_s[pick], r_CN_N=fine.r_CN_N[pick], v_CN_N=fine.v_CN_N[pick],
                                 sigma_BN=fine.sigma_BN[pick], omega_BN_B=fine.omega_BN_B[pick],
                                 wheel_speeds=fine.wheel_speeds[pick], panel_theta=fine.panel_theta[pick],
                                 panel_theta_dot=fine.panel_theta_dot[pick], extras={})
    if not np.array_equal(picked.t_s, main.t_s):
        raise RuntimeError("the fine run's samples do not contain the main samples")
    return picked


def combination_runs(p: dict[str, Any], trajectories: dict) -> dict[str, tuple]:
    """``{"<gravity>+<gradient>": (bsm, mujoco)}`` trajectories of the four combinations (extended)."""
    frame = p["mujoco_frame"]
    out = {}
    for g, b in COMBINATIONS:
        o = EngineOptions(g, frame, b)
        mj = trajectory(p, trajectories, "extended", "mujoco", o)
        if b == "bodies":
            bsm = _on_main_samples(trajectories[_fine_label()]["bsm"], mj)
        else:
            bsm = trajectory(p, trajectories, "extended", "bsm", o)
        out[f"{g}+{b}"] = (bsm, mj)
    return out


def gravity_experiment(p: dict[str, Any], trajectories: dict, floor: dict[str, Any]) -> dict[str, Any]:
    """The ``gravity_experiment`` block: per combination the extended-regime attitude difference
    (max, final) [rad]; MuJoCo's two frames; the compact floor in the com_relative frame."""
    block: dict[str, Any] = {"regime": "extended", "mujoco_frame": p["mujoco_frame"]}
    for name, (bsm, mj) in combination_runs(p, trajectories).items():
        att = _attitude(bsm, mj)
        g, b = name.split("+")
        final = _attitude(bsm.final, mj.final)[-1]  # after the last step (end of the horizon)
        block[name] = {"mujoco_gravity": g, "bsm_gravity_gradient": b, "attitude_max_rad": float(att.max()),
                       "attitude_final_rad": float(final)}
    frames = {}
    for regime in ("compact", "extended"):
        inertial, com_rel = (trajectory(p, trajectories, regime, "mujoco", EngineOptions("per_body", f, "none"))
                             for f in CHOICES["mujoco_frame"])
        bsm = trajectory(p, trajectories, regime, "bsm", EngineOptions())
        frames[regime] = {
            "bsm_vs_com_relative_attitude_max_rad": float(_attitude(bsm, com_rel).max()),
            "bsm_vs_inertial_attitude_max_rad": float(_attitude(bsm, inertial).max()),
            "inertial_vs_com_relative_attitude_max_rad": float(_attitude(inertial, com_rel).max()),
            "com_relative_orbit_vs_bsm_max_m": float(metrics.position_difference(bsm.r_CN_N, com_rel.r_CN_N).max()),
        }
    block["com_relative"] = {
        "compact_floor_rad": frames["compact"]["bsm_vs_com_relative_attitude_max_rad"],
        **{f"{regime}_{k}": v for regime, d in frames.items() for k, v in d.items()},
        "ulp_sensitivity_rad": floor.get("com_relative_ulp_sensitivity_rad"),
    }
    return block


def torque_along_trajectory(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The ``gravity_gradient_along_trajectory`` block, from the finely sampled BSM run with
    the ``bodies`` torque (within the attitude floor of MuJoCo's own trajectory):

    * ``torque_max_Nm``, ``torque_rms_Nm``: ``|sum (r_i - c) x m_i g(r_i)|``;
    * ``system_inertia_torque_max_Nm`` and ``own_inertia_torque_max_Nm`` (the
      GravityGradientEffector torque less the bodies' one: the gradient within each body);
    * ``accel_peak_radps2`` = ``max |tau| / I_mean``, the instantaneous scale of
      ``gravity_gradient_rate_estimate_radps2``;
    * ``momentum_change_from_torque_max_kgm2ps`` = ``max |integral tau_N dt|`` against
      ``mujoco_momentum_change_max_kgm2ps`` (MuJoCo's own ``H_C`` about its CoM) and
      ``bsm_momentum_change_max_kgm2ps`` (uniform gravity: none), and their mismatch;
    * ``accel_scale_from_torque_radps2`` = ``2 max |double integral tau_N| / (I_mean t^2)``,
      the same measure as ``accel_scale_from_peak_radps2`` = ``2 max(attitude difference) /
      t^2`` of the ``(per_body, none)`` combination (the extended block's
      ``attitude_accel_scale_from_peak_radps2`` at the default options).

    The two MuJoCo and BSM runs are per-body gravity without gradient torque (in the
    parameters' MuJoCo frame), whatever the options of the scenario's own cases.
    """
    case = cases["extended"]
    sc, mu = case.spacecraft, case.mu
    fine = trajectories[_fine_label()]["bsm"]
    tau_N, own_N = torque_history(sc, mu, fine)
    dt = float(fine.t_s[1] - fine.t_s[0])
    dH = cumulative_integral(tau_N, dt)
    i_mean = float(np.trace(sc.system_inertia_about_com(case.initial.hinge_theta)) / 3.0)
    scenario_pair = combination_runs(p, trajectories)["per_body+none"]
    t_end = float(scenario_pair[0].t_s[-1])  # the last main sample, as attitude_accel_scale_from_peak_radps2
    frame = p["mujoco_frame"]
    H = {e: diagnostics(case, trajectory(p, trajectories, "extended", e, EngineOptions("per_body", frame))).H_C_N
         for e in ("bsm", "mujoco")}
    dH_mj = H["mujoco"] - H["mujoco"][0]
    every = _samples_per(fine, scenario_pair[1])
    dH_on_main = dH[::every]
    norm = lambda a: np.linalg.norm(a, axis=1)  # noqa: E731
    return {
        "record_dt_s": dt,
        "torque_max_Nm": float(norm(tau_N).max()),
        "torque_rms_Nm": float(np.sqrt(np.mean(norm(tau_N) ** 2))),
        "system_inertia_torque_max_Nm": float(norm(tau_N + own_N).max()),
        "own_inertia_torque_max_Nm": float(norm(own_N).max()),
        "accel_peak_radps2": float(norm(tau_N).max() / i_mean),
        "momentum_change_from_torque_max_kgm2ps": float(norm(dH).max()),
        "mujoco_momentum_change_max_kgm2ps": float(norm(dH_mj).max()),
        "bsm_momentum_change_max_kgm2ps": float(norm(H["bsm"] - H["bsm"][0]).max()),
        "momentum_mismatch_max_kgm2ps": float(norm(dH_mj - dH_on_main).max()),
        "accel_scale_from_torque_radps2": float(2.0 * norm(cumulative_integral(dH, dt)[::every]).max()
                                                / (i_mean * t_end**2)),
        "accel_scale_from_peak_radps2": float(2.0 * _attitude(*scenario_pair).max() / t_end**2),
    }


def compact_floor_ensemble(p: dict[str, Any], trajectories: dict) -> dict[str, Any]:
    """The ``compact_floor_ensemble`` block: the compact BSM-vs-MuJoCo attitude floor (max over
    the ensemble horizon ``horizon_s``) of every one-ulp draw (``median``, ``min``, ``max``,
    ``n``, ``values``), the same for the unperturbed case over that horizon, and each
    engine's one-ulp sensitivity (a draw against the unperturbed run)."""
    n = p["floor_ensemble_draws"]
    nominal = trajectories.get("compact/nominal", trajectories["compact"])
    draws = [trajectories[_draw_label(k)] for k in range(n)]
    block = floor_stats((d["bsm"], d["mujoco"]) for d in draws)
    block["horizon_s"] = float(nominal["bsm"].final.t_s[-1])
    block["nominal_rad"] = float(_attitude(nominal["bsm"], nominal["mujoco"]).max())
    block["mujoco_ulp_sensitivity_rad"] = floor_stats((d["mujoco"], nominal["mujoco"]) for d in draws)
    block["bsm_ulp_sensitivity_rad"] = floor_stats((d["bsm"], nominal["bsm"]) for d in draws)
    if p["mujoco_frame"] != "com_relative":
        ref = trajectories["compact/nominal/mujoco/com_relative"]["mujoco"]
        block["com_relative_ulp_sensitivity_rad"] = floor_stats(
            (trajectories[_draw_label(k, "com_relative")]["mujoco"], ref) for k in range(min(n, COM_RELATIVE_DRAWS)))
    else:
        block["com_relative_ulp_sensitivity_rad"] = block["mujoco_ulp_sensitivity_rad"]
    return block


def summarize(p: dict[str, Any], cases: dict[str, Case], trajectories: dict) -> dict[str, Any]:
    """The experiment's JSON blocks (``compact_floor_ensemble``, ``gravity_experiment``,
    ``gravity_gradient_along_trajectory``); empty when its runs are absent."""
    if not has_experiments(trajectories):
        return {}
    floor = compact_floor_ensemble(p, trajectories)
    return {
        "compact_floor_ensemble": floor,
        "gravity_experiment": gravity_experiment(p, trajectories, floor),
        "gravity_gradient_along_trajectory": torque_along_trajectory(p, cases, trajectories),
    }


# ---------------------------------------------------------------------- checks
def check_experiments(summary: dict[str, Any], p: dict[str, Any]) -> None:
    """The checks of the gravity experiment and the floor ensemble (``CheckFailed`` naming the
    check, the value and the bound).

    A round-off floor is a random draw: the compact floor of the parameters' MuJoCo frame is
    the larger of the experiment's single run (BSM without gradient torque against MuJoCo
    with per-body gravity) and the ensemble's largest draw, and the inertial frame's floor
    (the gyroscopic-bias floor) the larger of the inertial single run and, when the
    ensemble ran inertial, its largest draw. The ensemble is a floor unless the scenario's
    own BSM carries the full-inertia gradient torque (``bsm_gravity_gradient =
    "system_inertia"`` turns the hub's own inertia, which MuJoCo does not: the compact
    regime is then not the same physics in the two engines, and its checks are skipped).
    Then:

    1. every ensemble draw of the compact regime stays within the compact bound (1e-3 rad),
       and the BSM's own one-ulp sensitivity is negligible (below 1e-9 rad): the floor is
       MuJoCo's;
    2. with MuJoCo's per-body gravity and no gradient torque on the BSM the extended
       difference exceeds 100 x the inertial floor; with uniform gravity in MuJoCo it falls
       below 100 x the compact floor; with the bodies' gradient torque on the BSM below a
       thousandth of the first (the torque of the bodies' CoMs is all but that of Part B);
    3. MuJoCo's angular momentum about its CoM changes by the integral of the bodies'
       gravity-gradient torque (mismatch below 1 % of the change), the BSM's not at all;
    4. the two MuJoCo frames agree on the extended regime within 10 x the inertial floor;
       with the ensemble in the inertial frame, the com_relative compact floor is below the
       ensemble's median and MuJoCo's one-ulp sensitivity there below 1e-3 of the inertial one.
    """
    ens, ge = summary["compact_floor_ensemble"], summary["gravity_experiment"]
    gt = summary["gravity_gradient_along_trajectory"]
    cr = ge["com_relative"]
    inertial = ge["mujoco_frame"] == "inertial"
    is_floor = p["bsm_gravity_gradient"] != "system_inertia"
    single = cr["compact_bsm_vs_inertial_attitude_max_rad"] if inertial else cr["compact_floor_rad"]
    floor = max(single, ens["max"] if is_floor else 0.0)
    inertial_floor = max(cr["compact_bsm_vs_inertial_attitude_max_rad"], ens["max"] if inertial and is_floor else 0.0)
    if is_floor:
        require(f"compact floor ensemble ({ens['n']} one-ulp draws): largest draw [rad]", ens["max"], 1e-3)
        require("compact floor ensemble: BSM one-ulp sensitivity, largest [rad]", ens["bsm_ulp_sensitivity_rad"]["max"],
                1e-9)
    part_b = ge["per_body+none"]["attitude_max_rad"]
    require(f"gravity experiment (per_body, none): extended attitude over 100 x the inertial floor {inertial_floor:.3g} "
            "rad [rad]", part_b, np.inf, above=100.0 * inertial_floor)
    require(f"gravity experiment (uniform, none): extended attitude below 100 x the compact floor {floor:.3g} rad [rad]",
            ge["uniform+none"]["attitude_max_rad"], 100.0 * floor)
    require(f"gravity experiment (per_body, bodies): extended attitude below 1e-3 x that of (per_body, none) "
            f"{part_b:.4g} rad [rad]", ge["per_body+bodies"]["attitude_max_rad"], 1e-3 * part_b)
    change = gt["mujoco_momentum_change_max_kgm2ps"]
    require("MuJoCo momentum change against the integrated gravity-gradient torque [kg m^2/s]",
            gt["momentum_mismatch_max_kgm2ps"], 0.01 * change)
    require("BSM momentum change (uniform gravity) [kg m^2/s]", gt["bsm_momentum_change_max_kgm2ps"], 0.01 * change)
    require("extended regime: MuJoCo inertial vs com_relative within 10 x the inertial floor [rad]",
            cr["extended_inertial_vs_com_relative_attitude_max_rad"], 10.0 * inertial_floor)
    if inertial and is_floor:
        require("com_relative compact floor below the inertial ensemble median [rad]", cr["compact_floor_rad"],
                ens["median"])
        require("com_relative one-ulp sensitivity below 1e-3 x the inertial one [rad]", cr["ulp_sensitivity_rad"]["max"],
                1e-3 * ens["mujoco_ulp_sensitivity_rad"]["median"])
