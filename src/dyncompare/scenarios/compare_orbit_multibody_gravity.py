"""The gravity experiment of scenarioCompareOrbitMultibody: the cause of Part B.

Part B's attitude difference (extended regime) is attributed to the gravity-gradient
torque that MuJoCo's per-body forces produce and the BSM's uniform field lacks. Four
BSM-vs-MuJoCo combinations test it from both sides: ``(per_body, none)`` (the scenario),
``(uniform, none)`` (MuJoCo given the BSM's gravity), ``(per_body, bodies)`` (the BSM given
the torque of the bodies' CoMs) and ``(per_body, system_inertia)`` (the BSM given
Basilisk's ``GravityGradientEffector``, which also resolves the gradient within each body).
MuJoCo in the other frame (``com_relative``) is run beside them, on both regimes.

The notebook parameters ``mujoco_gravity``, ``bsm_gravity_gradient`` and ``mujoco_frame``
(:data:`OPTION_PARAMETERS`) set the engine options of the scenario's own cases
(:func:`options`); a run of the experiment whose options agree with them (in what matters
to its engine) is the scenario's own run (:func:`trajectory`).
"""

from __future__ import annotations

from typing import Any

from .. import metrics
from ..case import Case
from ..case.options import CHOICES, EngineOptions, check_choice
from ..sampling import on_samples
from .parameters import Param

#: the notebook parameters of the engine options (defaults: the scenario as Basilisk runs it)
OPTION_PARAMETERS: list[Param] = [
    Param("mujoco_gravity", "per_body", kind="str", doc="MuJoCo gravity: 'per_body' (each body CoM) or 'uniform' "
          "(one field at the system CoM)"),
    Param("bsm_gravity_gradient", "none", kind="str", doc="BSM gravity-gradient torque: 'none', 'bodies' (from the "
          "bodies' CoMs) or 'system_inertia' (Basilisk's GravityGradientEffector)"),
    Param("mujoco_frame", "inertial", kind="str", doc="MuJoCo's world: 'inertial' or 'com_relative' (the "
          "non-rotating frame translating with the system CoM)"),
]
#: the four (mujoco_gravity, bsm_gravity_gradient) combinations of the gravity experiment
COMBINATIONS = (("per_body", "none"), ("uniform", "none"), ("per_body", "bodies"), ("per_body", "system_inertia"))
#: label of the finely recorded extended BSM run with the ``bodies`` torque (its (per_body,
#: bodies) combination, and the trajectory of :mod:`.compare_orbit_multibody_gradient`)
FINE_LABEL = "extended/bsm/bodies/fine"
#: samples per main sampling period in that finely recorded run
FINE_SAMPLES_PER_RECORD = 60


def check_options(p: dict[str, Any]) -> None:
    """The engine options are accepted values (``ValueError`` naming the parameter)."""
    for name in CHOICES:
        try:
            check_choice(name, p[name])
        except ValueError:
            raise ValueError(f"parameter {name!r} = {p[name]!r} is invalid: expected one of "
                             f"{', '.join(map(repr, CHOICES[name]))}") from None


def options(p: dict[str, Any]) -> EngineOptions:
    """The engine options of the scenario's own cases (its notebook parameters)."""
    return EngineOptions(p["mujoco_gravity"], p["mujoco_frame"], p["bsm_gravity_gradient"])


def _relevant(engine: str, o: EngineOptions) -> tuple[str, ...]:
    return (o.mujoco_gravity, o.mujoco_frame) if engine == "mujoco" else (o.bsm_gravity_gradient,)


def label(regime: str, engine: str, o: EngineOptions) -> str:
    """Case label of one engine's run of ``regime`` with options ``o``: ``"extended/mujoco/uniform,inertial"``."""
    return f"{regime}/{engine}/{','.join(_relevant(engine, o))}"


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


def gravity_cases(p: dict[str, Any], cases: dict[str, Case]) -> dict[str, Case]:
    """The experiment's cases beyond ``cases`` (the scenario's own, whose runs are reused
    where the options agree): one engine each, labelled by :func:`label`; then the finely
    recorded BSM run with the ``bodies`` torque (:data:`FINE_LABEL`)."""
    main = options(p)
    out: dict[str, Case] = {}
    for regime, engine, o in _needed(p):
        key = label(regime, engine, o)
        if _relevant(engine, o) != _relevant(engine, main) and key not in out:
            out[key] = cases[regime].replace(options=o, engines=(engine,), name=key)
    ext = cases["extended"]
    out[FINE_LABEL] = ext.replace(options=EngineOptions(bsm_gravity_gradient="bodies"), engines=("bsm",),
                                  grid=ext.grid.finer(FINE_SAMPLES_PER_RECORD), name=FINE_LABEL)
    return out


def trajectory(p: dict[str, Any], trajectories: dict, regime: str, engine: str, o: EngineOptions):
    """One engine's run of ``regime`` with options ``o``: the scenario's own when the options
    that matter to that engine agree, else the experiment's."""
    if _relevant(engine, o) == _relevant(engine, options(p)):
        return trajectories[regime][engine]
    return trajectories[label(regime, engine, o)][engine]


def combination_runs(p: dict[str, Any], trajectories: dict) -> dict[str, tuple]:
    """``{"<gravity>+<gradient>": (bsm, mujoco)}`` trajectories of the four combinations (extended)."""
    frame = p["mujoco_frame"]
    out = {}
    for g, b in COMBINATIONS:
        o = EngineOptions(g, frame, b)
        mj = trajectory(p, trajectories, "extended", "mujoco", o)
        if b == "bodies":
            bsm = on_samples(trajectories[FINE_LABEL]["bsm"], mj)
        else:
            bsm = trajectory(p, trajectories, "extended", "bsm", o)
        out[f"{g}+{b}"] = (bsm, mj)
    return out


def gravity_experiment(p: dict[str, Any], trajectories: dict, floor: dict[str, Any]) -> dict[str, Any]:
    """The ``gravity_experiment`` block: per combination the extended-regime attitude difference
    (max, final) [rad]; MuJoCo's two frames; the compact floor in the com_relative frame (with
    the ``floor`` ensemble's one-ulp sensitivity in that frame)."""
    block: dict[str, Any] = {"regime": "extended", "mujoco_frame": p["mujoco_frame"]}
    for name, (bsm, mj) in combination_runs(p, trajectories).items():
        att = metrics.attitude_difference(bsm.sigma_BN, mj.sigma_BN)
        g, b = name.split("+")
        # after the last step (the end of the horizon)
        final = metrics.attitude_difference(bsm.final.sigma_BN, mj.final.sigma_BN)[-1]
        block[name] = {"mujoco_gravity": g, "bsm_gravity_gradient": b, "attitude_max_rad": float(att.max()),
                       "attitude_final_rad": float(final)}
    frames = {}
    for regime in ("compact", "extended"):
        inertial, com_rel = (trajectory(p, trajectories, regime, "mujoco", EngineOptions("per_body", f, "none"))
                             for f in CHOICES["mujoco_frame"])
        bsm = trajectory(p, trajectories, regime, "bsm", EngineOptions())
        frames[regime] = {
            "bsm_vs_com_relative_attitude_max_rad": metrics.max_difference(bsm, com_rel, "attitude"),
            "bsm_vs_inertial_attitude_max_rad": metrics.max_difference(bsm, inertial, "attitude"),
            "inertial_vs_com_relative_attitude_max_rad": metrics.max_difference(inertial, com_rel, "attitude"),
            "com_relative_orbit_vs_bsm_max_m": metrics.max_difference(bsm, com_rel, "position"),
        }
    block["com_relative"] = {
        "compact_floor_rad": frames["compact"]["bsm_vs_com_relative_attitude_max_rad"],
        **{f"{regime}_{k}": v for regime, d in frames.items() for k, v in d.items()},
        "ulp_sensitivity_rad": floor.get("com_relative_ulp_sensitivity_rad"),
    }
    return block
