"""Shared fixtures: the reference spacecraft of the multibody scenarios, the default orbit,
and cases built from them (the description, initial state and inputs come from the
library's own builders in :mod:`dyncompare.scenarios.spacecraft_models`); and the test
categories: one marker per test, and a summary line per category."""

from __future__ import annotations

import re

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


# ---------------------------------------------------------------- test categories
#
# Every collected test gets exactly one category marker, so the counts say what they test
# (most tests by number are bad-input cases of the parameter validators). Select with
# ``pytest -m physics``, ``pytest -m "not input_validation"``, ...; the terminal summary
# prints one line per category. Rules, first match wins:
#
# 1. an nbval cell of a notebook                                  -> notebook
# 2. a test already marked browser / basilisk (needs Chromium / bsk) -> that marker
# 3. a bad-input test of a validator (by its name, :data:`INPUT_VALIDATION`) -> input_validation
# 4. by test module (:data:`BY_MODULE`)                           -> engine / physics
# 5. anything else (CLI, files, determinism, notebooks in sync)   -> no marker, "other"

#: the category markers, in the order of the summary (registered in pyproject.toml)
CATEGORIES = ("physics", "engine", "input_validation", "notebook", "basilisk", "browser")
OTHER = "other"

#: tests of the validators' bad inputs: every parameter of every scenario, each bad value
INPUT_VALIDATION = re.compile(r"bad_(value|input|parameter|argument)|inconsistent_parameters|usage_errors|refuse|reject"
                              r"|value_error")

#: test module -> category of its tests (rules 1-3 first)
BY_MODULE = {
    "test_bsm_engine": "engine",
    "test_mujoco_engine": "engine",
    "test_integrator": "engine",
    "test_chain_bsm": "engine",
    "test_chain_description": "engine",
    "test_chain_engines": "physics",
    "test_chain_physics": "physics",
    "test_case": "physics",
    "test_orbits": "physics",
    "test_cross_engine": "physics",
    "test_invariants": "physics",
    "test_torque_rwpanels": "physics",
    "test_sweep": "physics",
    "test_flex_panels": "physics",
    "test_gravity_options": "physics",
    "test_floors": "physics",
    "test_integrator_step": "engine",
    "test_integrator_tableaus": "engine",
    "test_integrator_adaptive": "physics",
    "test_kernel_codegen": "engine",
    "test_loop_cache": "engine",
    "test_workspace": "engine",
    "test_parallel_capacity": "engine",
    "test_clock": "engine",
    "test_varmass_bsm": "physics",
    "test_varmass_mujoco": "physics",
    "test_pareto": "physics",
    "test_timing": "engine",
}

_CATEGORY = pytest.StashKey[dict]()  # nodeid -> category

#: terminal-reporter statistics -> the outcome counted; later rows win (an error in teardown
#: after a passed call counts as failed)
_OUTCOMES = (("passed", "passed"), ("xpassed", "passed"), ("skipped", "skipped"), ("xfailed", "skipped"),
             ("failed", "failed"), ("error", "failed"))


def category(item: pytest.Item) -> str:
    """The one category of ``item`` (rules above)."""
    if item.path.suffix == ".ipynb":
        return "notebook"
    for name in ("browser", "basilisk"):
        if item.get_closest_marker(name) is not None:
            return name
    if INPUT_VALIDATION.search(getattr(item, "originalname", item.name)):
        return "input_validation"
    return BY_MODULE.get(item.path.stem, OTHER)


@pytest.hookimpl(tryfirst=True)  # before -m deselects by these markers
def pytest_collection_modifyitems(config, items):
    categories = config.stash.setdefault(_CATEGORY, {})
    for item in items:
        categories[item.nodeid] = name = category(item)
        if name != OTHER:
            item.add_marker(getattr(pytest.mark, name))


def outcomes(stats: dict) -> dict[str, str]:
    """nodeid -> "passed" | "failed" | "skipped" | "deselected", from the terminal reporter's
    statistics (a test missing from it was not run: ``-x`` stopped the session first)."""
    out = {}
    for key, outcome in _OUTCOMES:
        for report in stats.get(key, []):
            nodeid = getattr(report, "nodeid", "")
            if nodeid:
                out[nodeid] = outcome
    for item in stats.get("deselected", []):
        out[item.nodeid] = "deselected"
    return out


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """One line per category: collected, passed, failed (errors too), skipped (xfailed too),
    and deselected (``-m``/``-k``) or not run (``-x``) where there are any."""
    categories = config.stash.get(_CATEGORY, {})
    if not categories:
        return
    seen = outcomes(terminalreporter.stats)
    terminalreporter.section("tests by category")
    for name in CATEGORIES + (OTHER,):
        ids = [nodeid for nodeid, c in categories.items() if c == name]
        if not ids:
            continue
        if config.option.collectonly:
            terminalreporter.write_line(f"{name:<17}{len(ids):>6} collected")
            continue
        counts = {k: sum(seen.get(i) == k for i in ids) for k in ("passed", "failed", "skipped", "deselected")}
        not_run = len(ids) - sum(counts.values())
        terminalreporter.write_line(
            f"{name:<17}{len(ids):>6} collected {counts['passed']:>6} passed {counts['failed']:>6} failed "
            f"{counts['skipped']:>6} skipped" + (f" {counts['deselected']:>6} deselected" if counts["deselected"] else "")
            + (f" {not_run:>6} not run" if not_run else "")
        )


def pytest_sessionstart(session):
    """With ``DYNCOMPARE_REQUIRE_BASILISK=1`` (``make test`` with the basilisk extra), a
    missing Basilisk is an error, not a set of skipped tests."""
    import os

    if os.environ.get("DYNCOMPARE_REQUIRE_BASILISK") == "1":
        try:
            import Basilisk  # noqa: F401
        except ImportError as exc:
            raise pytest.UsageError(f"DYNCOMPARE_REQUIRE_BASILISK=1 but Basilisk cannot be imported: {exc}") from None
