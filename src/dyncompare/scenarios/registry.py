"""The scenario registry: notebooks, Makefile targets, the CLI and tests iterate this one list."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

from ..paths import NOTEBOOKS_DIR


@dataclass(frozen=True)
class ScenarioInfo:
    """One scenario of the series.

    Attributes
    ----------
    name : str
        The scenario name, also the notebook and file stem (``scenarioCompareOrbit``).
    module : str
        The library module implementing it.
    title : str
        Book title.
    regimes : tuple of str
        Regimes for ``dyncompare bench --regime`` (empty when the scenario has none).
    """

    name: str
    module: str
    title: str
    regimes: tuple[str, ...] = ()

    @property
    def notebook(self):
        """Path of the source notebook."""
        return NOTEBOOKS_DIR / f"{self.name}.ipynb"

    def load(self) -> ModuleType:
        """Import the scenario module (exposes PARAMETERS, validate_parameters, run, bench)."""
        return importlib.import_module(self.module)


#: In series order (the book's order).
SCENARIOS: dict[str, ScenarioInfo] = {
    s.name: s
    for s in (
        ScenarioInfo("scenarioCompareOrbit", "dyncompare.scenarios.compare_orbit", "Two-body orbit"),
        ScenarioInfo(
            "scenarioCompareTorque",
            "dyncompare.scenarios.compare_torque",
            "Torque-driven rigid body, orbiting and at rest",
            regimes=("orbiting", "at_rest"),
        ),
        ScenarioInfo(
            "scenarioCompareRwPanels",
            "dyncompare.scenarios.compare_rw_panels",
            "Reaction wheels and panels, free floating",
        ),
        ScenarioInfo(
            "scenarioCompareFlexPanels",
            "dyncompare.scenarios.compare_flex_panels",
            "Flexible arrays as hinged chains, free floating",
        ),  # one JSON block for all sizes (rows per N); bench takes --regime N=<n> all the same
        ScenarioInfo(
            "scenarioCompareOrbitMultibody",
            "dyncompare.scenarios.compare_orbit_multibody",
            "Multibody spacecraft in orbit",
            regimes=("compact", "extended"),
        ),
        ScenarioInfo(
            "scenarioCompareVariableMass",
            "dyncompare.scenarios.compare_variable_mass",
            "Variable-mass orbit raising, a depleting, sloshing tank",
        ),
    )
}


#: Studies across many cases of the scenarios (book chapters after the scenarios). Each
#: module exposes PARAMETERS, validate_parameters and run, like a scenario, but has no
#: BSM/MuJoCo pair of its own.
STUDIES: dict[str, ScenarioInfo] = {
    s.name: s
    for s in (
        ScenarioInfo("validationBasilisk", "dyncompare.reference.validation", "Validation against Basilisk"),
        ScenarioInfo("sweepOrbitDt", "dyncompare.studies.sweep_dt", "Work-precision: error against step and cost"),
        ScenarioInfo("benchmarkScaling", "dyncompare.studies.scaling", "Cost per step against the number of panels"),
        ScenarioInfo("scenarioCompareParetoRwPanels", "dyncompare.studies.pareto_rw_panels",
                     "Work-precision of the integrator family: wheels and panels"),
        ScenarioInfo("scenarioCompareParetoFlexPanels", "dyncompare.studies.pareto_flex_panels",
                     "Work-precision near the stability limit: flexible arrays"),
    )
}


def notebooks() -> dict[str, ScenarioInfo]:
    """Every notebook of the book, in order: the scenarios, then the studies."""
    return {**SCENARIOS, **STUDIES}


def get(name: str) -> ScenarioInfo:
    """The registered scenario or study ``name``, or ``ValueError`` listing the known ones."""
    known = notebooks()
    try:
        return known[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r}; known: {', '.join(known)}") from None
