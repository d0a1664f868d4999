"""Reproduce the [Basilisk] reference figures of Basilisk's scenario documentation with Basilisk's own engines.

Each registered scenario's cases (its ``cases``, the very cases our engines run) are run
on Basilisk's ``spacecraft`` and ``MJScene`` through the runner, and summarized by the
scenario's own ``summarize``: the same metrics, computed the same way, on Basilisk's
trajectories. Run ``python -m dyncompare.reference.basilisk_scenarios`` for a table of
measured values next to the documented figures.
"""

from __future__ import annotations

from typing import Any

from ..runner import run_case
from ..scenarios.registry import get
from . import basilisk as bsk_ref

__all__ = ["BASILISK_REFERENCE_FIGURES", "BASILISK_ENGINE", "basilisk_summary", "scenario_orbit",
           "scenario_orbit_multibody", "main"]

#: our engine -> the Basilisk engine of the same formulation
BASILISK_ENGINE = {"bsm": "basilisk_bsm", "mujoco": "basilisk_mjscene"}

#: The figures Basilisk's scenario documentation states (bsk 2.12.1, 2-core machine; runtimes in s).
BASILISK_REFERENCE_FIGURES = {
    "scenarioCompareOrbit": {
        "n_samples": 195,
        "tf_s": 11640.0,
        "bsm_vs_kepler_max_m": 3.0468e-2,
        "mujoco_vs_kepler_max_m": 3.0468e-2,
        "cross_engine_position_max_m": 5.2e-8,
        "bsm_energy_drift": 5.08e-11,
        "mujoco_energy_drift": 5.08e-11,
        "runtime_bsm_s": 0.0120,
        "runtime_mujoco_s": 0.0163,
    },
    # Basilisk's series documentation: nHingedRigidBodyStateEffector vs MJScene over the 8 s window, per N (case label) and the
    # largest over N = 1 ... 32 (at N = 1); NDOF vs nHinged <= 3.6e-14 at every N
    "scenarioCompareFlexPanels": {
        "cross_engine_attitude_max_rad": 4.15e-13,
        "N=1": {"cross_engine_attitude_max_rad": 4.15e-13},
        "N=2": {"cross_engine_attitude_max_rad": 5.04e-14},
        "N=4": {"cross_engine_attitude_max_rad": 1.51e-15},
        "N=8": {"cross_engine_attitude_max_rad": 3.28e-15},
        "N=16": {"cross_engine_attitude_max_rad": 1.24e-14},
        "N=32": {"cross_engine_attitude_max_rad": 3.72e-14},
    },
    # Basilisk's series documentation, its BSM (its MuJoCo side is a scaffold): the 900 s burn
    "scenarioCompareVariableMass": {
        "angle_to_velocity_frame_rad": 0.7268,
        "mass_final_kg": 2825.4733,
        "semi_major_axis_rise_m": 243180.09,
    },
    "scenarioCompareOrbitMultibody": {
        "compact": {
            "n_samples": 98,
            "bsm_vs_kepler_max_m": 9.78e-8,
            "mujoco_vs_kepler_max_m": 1.10e-7,
            "cross_engine_orbit_max_m": 3.9e-8,
            "cross_engine_attitude_max_rad": 3.1e-5,
            "cross_engine_wheel_speed_max_radps": 5.3e-8,
            "runtime_bsm_s": 1.14,
            "runtime_mujoco_s": 1.91,
        },
        "extended": {
            "n_samples": 98,
            "bsm_vs_kepler_max_m": 1.66e-6,
            "mujoco_vs_kepler_max_m": 5.36e-7,
            "cross_engine_orbit_max_m": 1.29e-6,
            "cross_engine_attitude_max_rad": 0.7944,
            "cross_engine_wheel_speed_max_radps": 4.1e-4,
            "runtime_bsm_s": 1.76,
            "runtime_mujoco_s": 1.98,
        },
    },
}


def basilisk_summary(scenario: str, **overrides: Any) -> dict[str, Any]:
    """The scenario's summary (its ``summarize``) computed on Basilisk's engines: every case
    of ``module.cases(params)`` run on ``basilisk_bsm`` / ``basilisk_mjscene`` in place of
    our ``bsm`` / ``mujoco``. Adds ``runtime_bsm_s`` / ``runtime_mujoco_s`` (propagation
    alone) to each block of a timed case."""
    module = get(scenario).load()
    p = module.validate_parameters(**overrides)
    cases = module.cases(p)
    trajectories = {}
    for label, case in cases.items():
        ran = run_case(case, [BASILISK_ENGINE[e] for e in case.engines])
        trajectories[label] = {e: ran[BASILISK_ENGINE[e]] for e in case.engines}
    summary = module.summarize(p, cases, trajectories)
    for label in module.TIMED:
        block = summary if len(module.TIMED) == 1 else summary[label]
        block["runtime_bsm_s"] = trajectories[label]["bsm"].runtime_s
        block["runtime_mujoco_s"] = trajectories[label]["mujoco"].runtime_s
    return summary


def scenario_orbit(**overrides: Any) -> dict[str, Any]:
    """scenarioCompareOrbit on Basilisk's engines (:func:`basilisk_summary`)."""
    return basilisk_summary("scenarioCompareOrbit", **overrides)


def scenario_orbit_multibody(regime: str, **overrides: Any) -> dict[str, Any]:
    """One regime's block of scenarioCompareOrbitMultibody on Basilisk's engines."""
    return basilisk_summary("scenarioCompareOrbitMultibody", **overrides)[regime]


def main() -> None:  # pragma: no cover - a report script
    """Print measured values next to the figures Basilisk's documentation states."""
    print(f"Basilisk {bsk_ref.BASILISK_VERSION} (reference figures: {bsk_ref.EXPECTED_BASILISK_VERSION})")
    ref = BASILISK_REFERENCE_FIGURES["scenarioCompareOrbit"]
    got = scenario_orbit()
    print("scenarioCompareOrbit")
    for key, value in ref.items():
        print(f"  {key:40s} measured {got[key]:<12.5g} [Basilisk] {value:.5g}")
    for regime in ("compact", "extended"):
        ref = BASILISK_REFERENCE_FIGURES["scenarioCompareOrbitMultibody"][regime]
        got = scenario_orbit_multibody(regime)
        print(f"scenarioCompareOrbitMultibody {regime}")
        for key, value in ref.items():
            print(f"  {key:40s} measured {got[key]:<12.5g} [Basilisk] {value:.5g}")


if __name__ == "__main__":  # pragma: no cover
    main()
