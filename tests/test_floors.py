"""Round-off floors as ensembles: the one-ulp draws, their statistics, and the checks built on them.

Truths used: IEEE-754 spacing (``numpy.nextafter`` / ``numpy.spacing``); the median, minimum
and maximum of known numbers; the laws a floor can follow under refinement of the step
(``dt^4`` for RK4 truncation, ``dt^(1/2)`` for a random walk of per-step rounding errors);
and reproducibility (no random numbers anywhere: the same ensemble twice is the same,
bit for bit).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from dyncompare.scenarios import compare_orbit_multibody as mb, compare_torque as tq
from dyncompare.scenarios import compare_orbit_multibody_floor as mbf
from dyncompare.scenarios import compare_torque_experiments as tqx
from dyncompare.scenarios.common import CheckFailed
from dyncompare.scenarios.floors import MAX_DRAWS, ULP_DIRECTIONS, dt_exponent, ensemble_stats, log_median_standard_error
from dyncompare.scenarios.floors import spread_factor, step_ulps, ulp_ensemble
from dyncompare.runner import run_case


def test_ulp_directions_are_every_nonzero_unit_step_once():
    assert len(ULP_DIRECTIONS) == MAX_DRAWS == 26 == len(set(ULP_DIRECTIONS))
    assert all(any(d) and set(d) <= {-1, 0, 1} for d in ULP_DIRECTIONS)
    assert ULP_DIRECTIONS[:6] == ((-1, 0, 0), (0, -1, 0), (0, 0, -1), (0, 0, 1), (0, 1, 0), (1, 0, 0))


def test_ulp_ensemble_moves_each_component_by_exactly_one_ulp():
    omega = [0.010, -0.020, 0.015]  # [rad/s]
    draws = ulp_ensemble(omega, 16)
    assert len(draws) == 16 and len({tuple(d) for d in draws}) == 16
    for d, direction in zip(draws, ULP_DIRECTIONS):
        for x, x0, s in zip(d, omega, direction):
            if s == 0:
                assert x == x0
            else:
                assert x == np.nextafter(x0, math.copysign(math.inf, s)) and x != x0
    again = ulp_ensemble(np.array(omega), 16)
    assert all(np.array_equal(a, b) for a, b in zip(draws, again))  # deterministic
    assert step_ulps(1.0, 2) == np.nextafter(np.nextafter(1.0, 2.0), 2.0) and step_ulps(1.0, -1) == np.nextafter(1.0, 0.0)
    for bad in (0, 27, 2.5):
        with pytest.raises(ValueError, match="ensemble size"):
            ulp_ensemble(omega, bad)


def test_ensemble_stats():
    s = ensemble_stats([3.0, 1.0, 2.0, 8.0])
    assert (s["median"], s["min"], s["max"], s["n"]) == (2.5, 1.0, 8.0, 4)
    assert s["values"] == [3.0, 1.0, 2.0, 8.0] and spread_factor(s) == 8.0
    assert ensemble_stats([5.0, 1.0, 3.0])["median"] == 3.0
    with pytest.raises(ValueError):
        ensemble_stats([])


# ---------------------------------------------------------------------- the Torque check
def _synthetic(law, spread=0.3, n=16, dt=0.1, k=(1, 2, 4, 8)) -> dict:
    """A summary with ensembles whose median follows ``law(k)``; the draws scatter by
    ``10^(+-spread)`` (log-uniform, fixed)."""
    scatter = 10.0 ** np.linspace(-spread, spread, n)
    by_dt = {f"{dt / kk:g}": ensemble_stats(1e-6 * law(kk) * scatter) for kk in k}
    return {"mujoco_motion_floor_ensemble_by_dt": by_dt, "mujoco_com_relative_motion_attitude_max_rad": 0.0}


def test_floor_check_accepts_round_off_and_rejects_truncation():
    tq.check_floor_ensemble(_synthetic(lambda k: 1.0))  # no change with the step
    tq.check_floor_ensemble(_synthetic(lambda k: k**-0.5))  # the random-walk law
    tq.check_floor_ensemble(_synthetic(lambda k: 1.4 * k**-0.5 if k > 1 else 1.0))  # noise above the law
    with pytest.raises(CheckFailed, match="median ratio dt/2"):
        tq.check_floor_ensemble(_synthetic(lambda k: k**-4.0))  # RK4 truncation
    with pytest.raises(CheckFailed, match="median ratio dt/[48]"):
        tq.check_floor_ensemble(_synthetic(lambda k: k**-1.5))  # faster than any round-off
    with pytest.raises(CheckFailed, match="median ratio"):
        tq.check_floor_ensemble(_synthetic(lambda k: float(k) ** 2))  # growing with refinement
    tight = _synthetic(lambda k: 1.0, spread=0.01)
    assert log_median_standard_error(tight["mujoco_motion_floor_ensemble_by_dt"]["0.1"]) < 0.01
    bad = _synthetic(lambda k: 1.0)
    bad["mujoco_com_relative_motion_attitude_max_rad"] = 1e-7
    with pytest.raises(CheckFailed, match="com_relative"):
        tq.check_floor_ensemble(bad)


def test_dt_exponent_and_standard_error():
    assert dt_exponent(_synthetic(lambda k: k**-0.5)["mujoco_motion_floor_ensemble_by_dt"]) == pytest.approx(0.5)
    assert dt_exponent(_synthetic(lambda k: k**-4.0)["mujoco_motion_floor_ensemble_by_dt"]) == pytest.approx(4.0)
    s = ensemble_stats(10.0 ** np.array([-6.0, -5.0] * 8))  # log10 std 0.5164 (ddof 1), n 16
    assert log_median_standard_error(s) == pytest.approx(1.2533 * np.std([-6.0, -5.0] * 8, ddof=1) / 4.0)


def test_torque_ensemble_is_reproducible(monkeypatch):
    """Two separate runs of the ensemble give the same floors, bit for bit, and the draws
    differ from each other (each ulp is a different rounding history)."""
    monkeypatch.setattr(tqx, "FLOOR_ENSEMBLE_DRAWS", 4)
    p = tq.validate_parameters(tf=5.0)
    cases = tq.cases(p)
    runs = []
    for _ in range(2):
        extra = tq.experiment_cases(p, cases)
        assert len(extra) == 4 * 2 * 4 + 1
        runs.append(tqx.floor_ensemble_by_dt(p, {k: run_case(c) for k, c in extra.items()}))
    assert runs[0] == runs[1]
    assert list(runs[0]) == ["0.1", "0.05", "0.025", "0.0125"]
    assert all(b["n"] == 4 and b["min"] > 0 for b in runs[0].values())


def test_torque_ensemble_horizon_is_on_the_sampling_grid():
    assert tqx.ensemble_horizon(tq.validate_parameters()) == tqx.FLOOR_ENSEMBLE_TF_S
    assert tqx.ensemble_horizon(tq.validate_parameters(tf=20.0)) == 20.0  # at most tf
    assert tqx.ensemble_horizon(tq.validate_parameters(record_dt=7.0, tf=700.0)) == 147.0  # whole record_dt steps
    assert tqx.ensemble_horizon(tq.validate_parameters(record_dt=200.0, tf=600.0)) == 200.0  # at least one
    assert tqx.FLOOR_ENSEMBLE_DRAWS >= 16


# ---------------------------------------------------------------------- the multibody ensemble
@pytest.fixture(scope="module")
def short_multibody():
    """The multibody scenario with its experiments on a short horizon (0.02 orbit)."""
    return mb.run(n_orbits=0.02, floor_ensemble_draws=4, record_dt=10.0)


def test_multibody_ensemble_is_reproducible(short_multibody):
    p = short_multibody.params
    again = mb.run(**{k: v for k, v in p.items() if k != "results_dir"})
    a, b = short_multibody.summary, again.summary
    for key in ("compact_floor_ensemble", "gravity_experiment", "gravity_gradient_along_trajectory"):
        assert a[key] == b[key], key
    ens = a["compact_floor_ensemble"]
    assert ens["n"] == 4 and len(set(ens["values"])) == 4
    assert ens["horizon_s"] == pytest.approx(mbf.ensemble_horizon(p) + 0.0)
    assert ens["bsm_ulp_sensitivity_rad"]["max"] < 1e-12  # the BSM is well conditioned


def test_multibody_experiment_checks_can_fail(short_multibody):
    s = short_multibody.summary
    mb.check_experiments(s, short_multibody.params)  # holds on a short horizon too
    for path, value, match in [
        (("gravity_experiment", "uniform+none", "attitude_max_rad"), 0.5, "uniform, none"),
        (("gravity_experiment", "per_body+bodies", "attitude_max_rad"), 1e-3, "per_body, bodies"),
        (("gravity_experiment", "per_body+none", "attitude_max_rad"), 1e-6, "per_body, none"),
        (("gravity_gradient_along_trajectory", "momentum_mismatch_max_kgm2ps"), 1.0, "momentum change"),
        (("gravity_experiment", "com_relative", "compact_floor_rad"), 1.0, "com_relative compact floor"),
        (("compact_floor_ensemble", "max"), 0.01, "largest draw"),
    ]:
        bad = copy.deepcopy(s)
        block = bad
        for key in path[:-1]:
            block = block[key]
        block[path[-1]] = value
        with pytest.raises(CheckFailed, match=match):
            mb.check_experiments(bad, short_multibody.params)
