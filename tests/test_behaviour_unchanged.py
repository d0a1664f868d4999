"""Every scenario's JSON at the defaults is the one saved before the Case redesign.

``tests/data/baseline/`` holds the JSON summaries written by the scenarios at their
defaults before the library was rebuilt around :class:`~dyncompare.case.Case`. The only
allowed differences are named here, each with the commit that introduced it and why, and so
are the parameters a scenario is run with when its defaults changed on purpose
(``BASELINE_OVERRIDES``).

Two tests per scenario, from one run:

- ``test_json_at_defaults_is_unchanged``: every number within the round-off that separates
  two machines (:func:`within_round_off`), every other value equal; this holds on any x86-64
  machine and fails on any change of behaviour beyond round-off;
- ``test_json_at_defaults_is_bit_for_bit``: every number identical to one baseline set. The
  baseline was written on one kind of CPU; another kind rounds some operations differently,
  and the metrics that sit at the round-off floor amplify that (seen on 2026-12-17: an AMD
  EPYC without AVX-512, where numpy dispatches to its X86_V3 kernels, gave
  scenarioCompareTorque's MuJoCo momentum error 8.625699451774539e-10 against the baseline's
  8.625698515228628e-10, the same at f33058f as at the current commit). The same old code run
  on that machine is ``tests/data/baseline_epyc_zen3/`` (its README), so both kinds are
  checked bit for bit. On a machine that matches neither, where the numbers differ only
  within the round-off, the test is *skipped* with the count and the largest difference, so
  the summary says the bit-for-bit comparison could not be made there; a larger difference
  fails.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from dyncompare.scenarios.registry import SCENARIOS

BASELINE = Path(__file__).parent / "data" / "baseline"
#: the same old code's JSON on other kinds of CPU, for the bit-for-bit test (a scenario
#: absent from a set is the main baseline's there too)
OTHER_CPU_BASELINES = (Path(__file__).parent / "data" / "baseline_epyc_zen3",)

#: (scenario, JSON path) -> why it may differ from the baseline
NAMED_CHANGES = {
    ("scenarioCompareRwPanels", "/panel_theta_amplitude_rad"): (
        "new key: the hinge amplitude the physics check needs (check takes the summary, not the trajectories)"
    ),
    ("scenarioCompareRwPanels", "/panel_angle_error_max_rad"): (
        "new key: Basilisk's panelAngleErrorMax (norm over both panels), the metric its documentation quotes"
    ),
    ("scenarioCompareRwPanels", "/near_massless_wheels/panel_angle_error_max_rad"): (
        "new key: the same for the near-massless-wheel diagnostic"
    ),
    ("scenarioCompareRwPanels", "/parameters/panel_layout"): (
        "new parameter (issue 13): the layout of the panels; the baseline's geometry is 'outboard', passed here"
    ),
    ("scenarioCompareOrbitMultibody", "/parameters/panel_layout"): (
        "new parameter (issue 13): the layout of the panels, default 'outboard', the baseline's geometry"
    ),
    # issue 12 items 5-6 (experiments branch): new keys only, every existing value unchanged
    **{("scenarioCompareOrbitMultibody", f"/parameters/{k}"): "new notebook parameter (engine options, floor ensemble)"
       for k in ("mujoco_gravity", "bsm_gravity_gradient", "mujoco_frame", "floor_ensemble_draws",
                 "floor_ensemble_orbits")},
    **{("scenarioCompareOrbitMultibody", f"/{k}"): "new block: the gravity experiment and the floor ensemble"
       for k in ("compact_floor_ensemble", "gravity_experiment", "gravity_gradient_along_trajectory")},
    **{("scenarioCompareTorque", f"/{k}"): "new key: the floor ensemble per dt and MuJoCo in the com_relative frame"
       for k in ("mujoco_motion_floor_ensemble_by_dt", "mujoco_motion_floor_ensemble_horizon_s",
                 "mujoco_motion_floor_dt_exponent", "mujoco_com_relative_motion_attitude_max_rad")},
}
#: scenario -> parameters passed so that the run reproduces the baseline's model, each a
#: NAMED change of that scenario's defaults
BASELINE_OVERRIDES = {
    # issue 13 (series.md, "Conventions that differ"): the default panel_layout of RwPanels
    # moved from 'outboard' (the baseline's) to 'toward_minus_x', the geometry of Basilisk's
    # script of the same name, so that its JSON at the defaults stands beside Basilisk's
    # figures; the JSON at the defaults changes with it (hub rate, hinge angles, every
    # cross-engine difference). With 'outboard' passed, the baseline is reproduced bit for bit.
    "scenarioCompareRwPanels": {"panel_layout": "outboard"},
}
#: scenarios that joined the registry after the baseline was saved (nothing to compare with)
WITHOUT_BASELINE = {
    "scenarioCompareFlexPanels": "added by issue 13, after the Case redesign",
}
IGNORED = {"provenance", "results_dir"}  # the run's environment and output folder


def differences(old, new, path: str = "") -> list[str]:
    """Paths where two JSON values differ (numbers compared exactly)."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new)):
            if key in IGNORED:
                continue
            if key not in old or key not in new:
                out.append(f"{path}/{key}")
            else:
                out += differences(old[key], new[key], f"{path}/{key}")
        return out
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        return [d for i, (a, b) in enumerate(zip(old, new)) for d in differences(a, b, f"{path}[{i}]")]
    return [] if old == new and type(old) is type(new) else [path]


def test_differences_finds_a_changed_number():
    assert differences({"a": [1.0, 2.0]}, {"a": [1.0, 2.0000000000000004]}) == ["/a[1]"]
    assert differences({"a": 1}, {"a": 1, "b": 2}) == ["/b"]


def test_every_scenario_has_a_baseline_or_a_reason():
    missing = {n for n in SCENARIOS if not (BASELINE / f"{n}.json").exists()}
    assert missing == set(WITHOUT_BASELINE) & set(SCENARIOS), f"no baseline and no reason for {sorted(missing)}"


#: the round-off between two machines' runs of the same code: relative, and absolute in the
#: value's own unit (rad, m, m/s, ...) for the round-off-level metrics (a cross-engine
#: difference of 2.89e-14 rad read 2.91e-14 on another CPU)
RTOL, ATOL = 1e-9, 1e-12


def value_at(data, path: str):
    """The value at a path of :func:`differences` (``/a/b[0]``)."""
    for key, index in re.findall(r"/([^/\[]+)|\[(\d+)\]", path):
        data = data[key] if key else data[int(index)]
    return data


def within_round_off(old, new) -> bool:
    """Two numbers (not bools) within ``RTOL`` relative plus ``ATOL`` absolute of each other."""
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (old, new))
    if not numbers or not (math.isfinite(old) and math.isfinite(new)):
        return False
    return abs(old - new) <= RTOL * max(abs(old), abs(new)) + ATOL


def test_within_round_off_tells_round_off_from_a_change():
    assert within_round_off(8.625698515228628e-10, 8.625699451774539e-10)  # 9e-17 apart
    assert within_round_off(242355.88372397423, 242355.88372398075)  # 3e-14 relative
    assert not within_round_off(0.0373, 0.0374)  # a change of behaviour
    assert not within_round_off(1.0, True) and not within_round_off(1.0, "1.0")
    assert not within_round_off(math.nan, math.nan)


def test_other_cpu_baselines_differ_from_the_main_one_by_round_off_only():
    """A second CPU's baseline set can only accept what round-off explains: each of its files
    belongs to a baselined scenario and differs from the main baseline's within round-off."""
    for other in OTHER_CPU_BASELINES:
        files = sorted(other.glob("*.json"))
        assert files, f"{other} holds no baseline"
        for path in files:
            main = BASELINE / path.name
            assert main.exists(), f"{path.name} has no main baseline"
            old, new = json.loads(main.read_text()), json.loads(path.read_text())
            changed = differences(old, new)
            assert changed, f"{path} repeats the main baseline"
            assert not _beyond_round_off(old, new, changed), path


_RUNS: dict[str, tuple[dict, dict, list[str]]] = {}


def _run_against_baseline(name: str, tmp_path_factory) -> tuple[dict, dict, list[str]]:
    """(baseline, new JSON, changed paths less the named ones) of one run per scenario."""
    if name not in _RUNS:
        baseline = BASELINE / f"{name}.json"
        assert baseline.exists(), f"no baseline saved for {name}"
        out = tmp_path_factory.mktemp(name)
        SCENARIOS[name].load().run(save_json=True, results_dir=out, **BASELINE_OVERRIDES.get(name, {}))
        old, new = json.loads(baseline.read_text()), json.loads((out / f"{name}.json").read_text())
        _RUNS[name] = (old, new, [p for p in differences(old, new) if (name, p) not in NAMED_CHANGES])
    return _RUNS[name]


def _beyond_round_off(old, new, changed: list[str]) -> list[str]:
    beyond = []
    for p in changed:
        try:
            a, b = value_at(old, p), value_at(new, p)
        except (KeyError, IndexError, TypeError):  # a key only one side has
            beyond.append(p)
            continue
        if not within_round_off(a, b):
            beyond.append(f"{p}: {a!r} -> {b!r}")
    return beyond


SCENARIOS_WITH_BASELINE = sorted(n for n in SCENARIOS if n not in WITHOUT_BASELINE)


@pytest.mark.parametrize("name", SCENARIOS_WITH_BASELINE)
def test_json_at_defaults_is_unchanged(name, tmp_path_factory):
    old, new, changed = _run_against_baseline(name, tmp_path_factory)
    beyond = _beyond_round_off(old, new, changed)
    assert not beyond, f"{name}: values differ from the saved baseline beyond round-off at {beyond[:20]}"


@pytest.mark.parametrize("name", SCENARIOS_WITH_BASELINE)
def test_json_at_defaults_is_bit_for_bit(name, tmp_path_factory):
    old, new, changed = _run_against_baseline(name, tmp_path_factory)
    if not changed:
        return
    for other in OTHER_CPU_BASELINES:
        path = other / f"{name}.json"
        if path.exists() and not [p for p in differences(json.loads(path.read_text()), new)
                                  if (name, p) not in NAMED_CHANGES]:
            return  # bit for bit the old code's JSON on this kind of CPU
    beyond = _beyond_round_off(old, new, changed)
    assert not beyond, f"{name}: values differ from the saved baseline beyond round-off at {beyond[:20]}"
    worst = max(abs(value_at(old, p) - value_at(new, p)) / max(abs(value_at(old, p)), abs(value_at(new, p)))
                for p in changed)
    pytest.skip(f"NOT CHECKED bit for bit on this machine: {len(changed)} numbers of {name} differ from the "
                f"baseline by round-off only (within {RTOL:g} relative + {ATOL:g} absolute; largest relative "
                f"difference {worst:.1e}, e.g. {changed[0]}), and from no baseline set of another CPU; bit for "
                "bit is checked on the kinds of CPU the baselines were written on")
