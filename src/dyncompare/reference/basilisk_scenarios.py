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
from .documented import BASILISK_REFERENCE_FIGURES
from ..scenarios.registry import get
from . import basilisk as bsk_ref

__all__ = ["BASILISK_REFERENCE_FIGURES", "BASILISK_ENGINE", "basilisk_summary", "scenario_orbit",
           "scenario_orbit_multibody", "main"]

#: our engine -> the Basilisk engine of the same formulation
BASILISK_ENGINE = {"bsm": "basilisk_bsm", "mujoco": "basilisk_mjscene"}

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
