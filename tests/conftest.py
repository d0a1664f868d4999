"""Shared fixtures: the reference spacecraft of the multibody scenarios, the default orbit,
and cases built from them (the description, initial state and inputs come from the
library's own builders in :mod:`dyncompare.scenarios.spacecraft_models`)."""

from __future__ import annotations

import numpy as np
import pytest

from dyncompare.case import Case, TimeGrid, as_gravity
from dyncompare.orbits import MU_EARTH
from dyncompare.scenarios import compare_orbit_multibody as mb
from dyncompare.scenarios.common import DEFAULT_ORBIT, initial_orbit_state


@pytest.fixture(scope="session")
def default_params():
    return mb.validate_parameters()


@pytest.fixture(scope="session")
def orbit_rv():
    return initial_orbit_state(MU_EARTH, DEFAULT_ORBIT)


def make_spacecraft(with_panels=True, damping=True, **overrides):
    """The scenario spacecraft (optionally without hinge damping)."""
    from dyncompare.scenarios.spacecraft_models import build_spacecraft

    return build_spacecraft(mb.validate_parameters(**overrides), with_panels, panel_damping=damping)


def make_case(with_panels=True, damping=True, torques=True, mu=0.0, r_CN_N=(0.0, 0.0, 0.0), v_CN_N=(0.0, 0.0, 0.0),
              grid: TimeGrid | None = None, **overrides) -> Case:
    """A case of the scenario spacecraft: hub + wheels (+ panels), optionally without hinge
    damping / motor torques, its system CoM at ``r_CN_N``, ``v_CN_N`` in the field ``mu``
    (0: free space), attitude identity, rate ``omega0_B``, panels at ``panel_theta0_deg``.
    ``grid`` defaults to 120 s at dt = 0.02 s sampled every 0.5 s (scenarioCompareRwPanels)."""
    from dyncompare.scenarios.spacecraft_models import build_spacecraft, initial_state, inputs

    p = mb.validate_parameters(**overrides)
    sc = build_spacecraft(p, with_panels, panel_damping=damping)
    grid = TimeGrid(0.02, 6000, 25) if grid is None else grid
    return Case(sc, initial_state(p, sc, np.asarray(r_CN_N, float), np.asarray(v_CN_N, float)), grid, as_gravity(mu),
                inputs(p, sc, wheel_torques=torques))


def omega0(**overrides):
    return np.array(mb.validate_parameters(**overrides)["omega0_B"])
