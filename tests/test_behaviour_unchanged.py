"""Every scenario's JSON at the defaults is the one saved before the Case redesign, bit for bit.

``tests/data/baseline/`` holds the JSON summaries written by the scenarios at their
defaults before the library was rebuilt around :class:`~dyncompare.case.Case`. Every
number must be identical; the only allowed differences are named here, each with the
commit that introduced it and why, and so are the parameters a scenario is run with when
its defaults changed on purpose (``BASELINE_OVERRIDES``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dyncompare.scenarios.registry import SCENARIOS

BASELINE = Path(__file__).parent / "data" / "baseline"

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


@pytest.mark.parametrize("name", sorted(n for n in SCENARIOS if n not in WITHOUT_BASELINE))
def test_json_at_defaults_is_unchanged(name, tmp_path):
    baseline = BASELINE / f"{name}.json"
    assert baseline.exists(), f"no baseline saved for {name}"
    SCENARIOS[name].load().run(save_json=True, results_dir=tmp_path, **BASELINE_OVERRIDES.get(name, {}))
    new = json.loads((tmp_path / f"{name}.json").read_text())
    changed = [p for p in differences(json.loads(baseline.read_text()), new) if (name, p) not in NAMED_CHANGES]
    assert not changed, f"{name}: values differ from the saved baseline at {changed[:20]}"
