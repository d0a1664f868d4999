"""The variable-mass section of the validation chapter (:mod:`dyncompare.reference.validation_varmass`).

Three engines from one case: our BSM against Basilisk's BSM (round-off, sample by sample),
our MuJoCo engine against our BSM (identical masses; the attitude difference is per-body
gravity, shown by the uniform-gravity run agreeing to round-off), and the series.md burn
metrics of all of them beside Basilisk's documented figures.

Needs PyPI ``bsk==2.12.1`` (``pip install -e .[basilisk]``); skipped otherwise.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk validation tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare.engines.mujoco import capi  # noqa: E402,F401  (our libmujoco loaded first, RTLD_LOCAL)
from dyncompare.reference import validation as V  # noqa: E402
from dyncompare.reference import validation_varmass as W  # noqa: E402
from dyncompare.runner import run_case  # noqa: E402
from dyncompare.scenarios import compare_variable_mass as vm  # noqa: E402

pytestmark = pytest.mark.basilisk

#: the model difference per-body gravity makes over the 900 s burn (measured 0.0373 rad of
#: attitude, 824 m of semi-major-axis rise): far above the same-model round-off
MODEL_ATTITUDE_MIN_RAD = 1e-2
MODEL_A_RISE_MIN_M = 100.0


@pytest.fixture(scope="module")
def burn():
    """The default 900 s burn on the four runs (Basilisk ~2-4 s, ours < 1 s each, compiled)."""
    return W.run_varmass()


@pytest.fixture(scope="module")
def short():
    """40 s of the burn: not the defaults, so no series.md figure applies."""
    return W.run_varmass(duration_s=40.0)


def test_defaults_pass_sample_by_sample(burn):
    assert not W.check_tolerances(burn), W.check_tolerances(burn)
    assert not W.check_burn(burn), W.check_burn(burn)
    assert burn.n_steps == 18000 and burn.history("bsm").t.size == 18001
    m = burn.metrics()
    b = m["bsm_vs_basilisk"]
    # round-off, within 10x of the measured 1.25e-11 rad, 1.4e-7 m; the masses exactly
    assert b["attitude_rad"] < 1.3e-10 and b["com_position_m"] < 1.4e-6
    assert b["mass_kg"] == 0.0 and b["tank_mass_kg"] == 0.0
    assert m["pendulum_angles_compared"] and "pendulum_rad" in b
    assert all(v < 1 for pair in W.tolerance_margins(burn).values() for v in pair.values())


def test_mujoco_difference_is_the_gravity_model(burn):
    """Per-body gravity parts the attitudes by centiradians; with the BSM's uniform field the
    same MuJoCo model sits on the BSM to round-off, masses identical in both."""
    m = burn.metrics()
    per_body, uniform = m["mujoco_vs_bsm"], m["mujoco_uniform_vs_bsm"]
    assert per_body["mass_kg"] == 0.0 and uniform["mass_kg"] == 0.0
    assert per_body["attitude_rad"] > MODEL_ATTITUDE_MIN_RAD
    assert uniform["attitude_rad"] < vm.SAME_MODEL_ATTITUDE_RAD
    assert per_body["attitude_rad"] > 1e6 * uniform["attitude_rad"]
    b = burn.burn()
    assert abs(b["mujoco"]["semi_major_axis_rise_m"] - b["bsm"]["semi_major_axis_rise_m"]) > MODEL_A_RISE_MIN_M
    for key in W.BURN_REL_KEYS:
        assert abs(b["mujoco_uniform"][key] / b["bsm"][key] - 1) < W.BURN_REL_TOL, key


def test_burn_table_beside_series_md(burn):
    """At the defaults the table carries series.md's figures, and Basilisk's live run and ours
    reproduce each to the digits quoted."""
    header, rows = W.burn_rows(burn)
    assert all(len(r) == len(header) for r in rows)
    by = {r[0]: r for r in rows}
    final = by["final mass [kg]"]
    assert final[1] == 2825.4733 and abs(final[2] - 2825.4733) < 5e-5 and abs(final[3] - 2825.4733) < 5e-5
    assert by["semi-major-axis rise (hub origin) [m]"][1] == 243180.09
    assert by["angle to the velocity frame at the end [rad]"][1] == 0.7268
    assert by["initial mass [kg]"][1] == "-" and by["initial mass [kg]"][2] == 3000.0
    burn_metrics = burn.burn()
    for key, (want, tol) in W.SERIES_FIGURES.items():
        assert abs(burn_metrics["bsm"][key] - want) <= tol, key
    assert all(r[6] < W.BURN_REL_TOL for r in rows)


def test_short_burn_has_no_series_figures(short):
    assert short.n_steps == 800
    assert not W.check_tolerances(short) and not W.check_burn(short)
    assert all(r[1] == "-" for r in W.burn_rows(short)[1])


def test_the_checks_can_fail(short):
    """Basilisk's run replaced by ours without the first-stage zero flow: one RK4 first stage
    of propellant (mdot dt / 6 = 1.6e-3 kg) more, which the mass tolerance and the burn bounds
    catch, sample by sample (the masses, and through them the attitude) and in the burn metrics."""
    now = short.case.replace(first_stage_zero_flow=False)
    swapped = dataclasses.replace(short, trajectories={**short.trajectories,
                                                       "basilisk_bsm": run_case(now, ["bsm"])["bsm"]}, _cache={})
    failures = W.check_tolerances(swapped)
    assert any("bsm_vs_basilisk mass_kg" in f for f in failures)
    assert any("bsm_vs_basilisk tank_mass_kg" in f for f in failures)
    assert any("bsm_vs_basilisk attitude_rad" in f for f in failures)  # measured 1.4e-8 rad by 40 s
    burn_failures = W.check_burn(swapped)
    assert any("mass_final_kg" in f for f in burn_failures)
    d = swapped.metrics()["bsm_vs_basilisk"]["mass_kg"]
    assert d == pytest.approx(short.case.spacecraft.mass_flow * short.case.grid.h / 6.0, rel=1e-6)


def test_tables_and_summary(short):
    header, rows = W.difference_rows(short)
    assert all(len(r) == len(header) for r in rows)
    pairs = {r[0] for r in rows}
    assert len(pairs) == 3
    unbounded = [r for r in rows if r[4] == "-"]
    assert unbounded and all(r[0].startswith("our MuJoCo (per-body") for r in unbounded)
    s = json.loads(json.dumps(W.summary(short)))
    assert s["tolerance_failures"] == [] and set(s["burn"]) == {"bsm", "mujoco", "basilisk_bsm", "mujoco_uniform"}


def test_the_four_engine_chapter_points_here():
    assert W.SCENARIO in V.VALIDATED_ELSEWHERE and V.VALIDATED_ELSEWHERE[W.SCENARIO] == W.__name__
    assert all(s != W.SCENARIO for s, _ in V.CASES)


def test_bad_arguments():
    with pytest.raises(ValueError, match="mujoco_gravity"):
        W.run_varmass(mujoco_gravity="uniform")
    with pytest.raises(ValueError, match="use_thruster"):
        W.run_varmass(use_thruster=False)
    with pytest.raises(ValueError, match="unknown parameter"):
        W.run_varmass(hub_mass=1.0)
    h = W.run_varmass(duration_s=1.0).history("bsm")
    shifted = dataclasses.replace(h, t=h.t + 1.0)
    with pytest.raises(ValueError, match="time grids"):
        W.history_differences(h, shifted)
    assert np.all(W.history_differences(h, h)["attitude_rad"] == 0.0)


def test_table_cells_have_no_pipes(short):
    """The rows go into Markdown pipe tables: a '|' in a cell would split it."""
    for rows in (W.difference_rows(short), W.burn_rows(short)):
        header, body = rows
        assert not any("|" in str(v) for v in header + [x for r in body for x in r])
