"""Basilisk's variable-mass BSM as an engine of the runner (:mod:`dyncompare.reference.basilisk_varmass`).

Needs PyPI ``bsk==2.12.1``; skipped otherwise (loudly, with the reason).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="variable-mass Basilisk tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare import metrics  # noqa: E402
from dyncompare.reference import basilisk_benchmark  # noqa: E402
from dyncompare.runner import plan, run_case  # noqa: E402
from dyncompare.scenarios import compare_variable_mass as vm  # noqa: E402

pytestmark = pytest.mark.basilisk

#: the same equations in the same order (docs/design/variable_mass.md): over 40 s of the burn
#: the attitudes agree to ~1e-14 rad and the masses exactly; 1e-11 rad leaves margin for the
#: CoM position at 7000 km (1e-9 m measured)
TOL_ATTITUDE_RAD = 1e-11
TOL_POSITION_M = 1e-6


def _case(**params):
    p = vm.validate_parameters(duration_s=40.0, record_dt=0.05, **params)
    return vm.cases(p)["main"]


@pytest.mark.parametrize("lag", [True, False], ids=["first-stage-zero-flow", "flow-now"])
def test_runner_basilisk_bsm_matches_ours(lag):
    """Through the runner, Basilisk's BSM and ours agree to round-off over 40 s of the burn,
    with and without the first-stage lag (the case option sets Basilisk's thruster order)."""
    case = _case(first_stage_zero_flow=lag)
    t = run_case(case, ["bsm", "basilisk_bsm"])
    ours, bsk = t["bsm"], t["basilisk_bsm"]
    np.testing.assert_allclose(bsk.t_s, ours.t_s, rtol=0, atol=1e-9)
    assert metrics.attitude_difference(ours.sigma_BN, bsk.sigma_BN).max() < TOL_ATTITUDE_RAD
    assert np.abs(ours.r_CN_N - bsk.r_CN_N).max() < TOL_POSITION_M
    ho, hb = ours.extras["history"], bsk.extras["history"]
    np.testing.assert_allclose(hb.m_total, ho.m_total, rtol=1e-14, atol=0)
    np.testing.assert_allclose(hb.m_tank, ho.m_tank, rtol=1e-14, atol=0)


def test_lag_changes_basilisk_by_one_first_stage_of_flow():
    """Basilisk's two thruster orderings differ by mdot dt / 6 of propellant (series.md)."""
    used = {}
    for lag in (True, False):
        h = run_case(_case(first_stage_zero_flow=lag), ["basilisk_bsm"])["basilisk_bsm"].extras["history"]
        used[lag] = h.m_total[0] - h.m_total[-1]
    sc = _case().spacecraft
    assert used[False] - used[True] == pytest.approx(sc.mass_flow * 0.05 / 6.0, rel=1e-9)


def test_basilisk_has_no_mjscene_variable_mass_model():
    with pytest.raises(ValueError, match="BSM only"):
        plan(_case(), "basilisk_mjscene")


def test_benchmark_row_of_a_variable_mass_case(monkeypatch, tmp_path):
    """bench-basilisk times our two engines and Basilisk's BSM; the MJScene cells are '-'."""
    monkeypatch.setattr(basilisk_benchmark, "timed_cases", lambda params=None: [("VariableMass", _case())])
    out = basilisk_benchmark.run_benchmark(trials=1, results_dir=tmp_path)
    entry = out["cases"]["VariableMass"]
    assert entry["speedup_bsm"] > 0 and "speedup_mujoco" not in entry
    row = (tmp_path / "basilisk_runtime.csv").read_text().splitlines()[1].split(",")
    assert row[0] == "VariableMass" and row[4] == "-" and row[6] == "-"
