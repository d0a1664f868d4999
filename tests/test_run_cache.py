"""Basilisk's validation trajectories kept on disk (:mod:`dyncompare.reference.run_cache`):
a second run of the same case reads the very trajectory the first run wrote, says so, and
any change of case, engine, Basilisk version or dyncompare sources runs Basilisk again.

Needs PyPI ``bsk==2.12.1`` (``pip install -e .[basilisk]``); skipped otherwise.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="the Basilisk run cache needs bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare.engines.mujoco import capi  # noqa: E402,F401  (our libmujoco loaded first, RTLD_LOCAL)
from dyncompare.reference import run_cache  # noqa: E402
from dyncompare.reference import validation as V  # noqa: E402
from dyncompare.scenarios import compare_torque  # noqa: E402

pytestmark = pytest.mark.basilisk

ENGINE = "basilisk_bsm"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(run_cache.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture
def case():
    p = compare_torque.validate_parameters(tf=6.0)
    return compare_torque.cases(p)["orbiting"]


def _count_runs(monkeypatch):
    runs = []
    real = run_cache.plan

    def counting(case, engine):
        runs.append(engine)
        return real(case, engine)

    monkeypatch.setattr(run_cache, "plan", counting)
    return runs


def _same(a, b):
    for name in ("t_s", "r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.runtime_s == b.runtime_s


def test_second_run_reads_the_first_runs_trajectory(cache, case, monkeypatch):
    runs = _count_runs(monkeypatch)
    first = run_cache.cached_execute(case, ENGINE)
    assert runs == [ENGINE] and "cache_written_utc" not in first.extras
    assert len(list(cache.glob("*/*.pkl"))) == 1 and not list(cache.glob("*/*.tmp"))
    second = run_cache.cached_execute(case, ENGINE)
    assert runs == [ENGINE]  # not run again
    _same(first, second)
    assert second.extras["cache_file"] == str(next(cache.glob("*/*.pkl")))
    assert second.extras["cache_written_utc"].endswith("Z")
    fresh = V.plan(case, ENGINE).execute()  # and it is what Basilisk gives now
    np.testing.assert_array_equal(fresh.sigma_BN, second.sigma_BN)


def test_another_case_engine_version_or_source_is_another_file(cache, case, monkeypatch):
    from dyncompare.reference import basilisk as B

    key = run_cache.cache_key(case, ENGINE)
    assert run_cache.cache_key(case, ENGINE) == key
    assert run_cache.cache_key(case, "basilisk_mjscene") != key
    assert run_cache.cache_key(case.with_grid(n_steps=case.grid.n_steps - 1), ENGINE) != key
    monkeypatch.setattr(B, "BASILISK_VERSION", B.BASILISK_VERSION + "-other")
    assert run_cache.cache_key(case, ENGINE) != key
    monkeypatch.undo()
    monkeypatch.setenv(run_cache.CACHE_ENV, str(cache))
    monkeypatch.setattr(run_cache, "package_digest", lambda: "another source tree")
    assert run_cache.cache_key(case, ENGINE) != key


def test_a_damaged_file_is_run_again_and_replaced(cache, case, monkeypatch):
    first = run_cache.cached_execute(case, ENGINE)
    path = next(cache.glob("*/*.pkl"))
    path.write_bytes(b"not a pickle")
    runs = _count_runs(monkeypatch)
    again = run_cache.cached_execute(case, ENGINE)
    assert runs == [ENGINE] and "cache_written_utc" not in again.extras
    np.testing.assert_array_equal(again.sigma_BN, first.sigma_BN)
    assert pickle.loads(path.read_bytes())["format"] == run_cache.FORMAT


def test_off_runs_every_time_and_writes_nothing(tmp_path, case, monkeypatch):
    monkeypatch.setenv(run_cache.CACHE_ENV, "off")
    assert run_cache.cache_dir() is None
    runs = _count_runs(monkeypatch)
    run_cache.cached_execute(case, ENGINE)
    run_cache.cached_execute(case, ENGINE)
    assert runs == [ENGINE, ENGINE]


def test_validation_reports_the_cases_read_from_the_cache(cache):
    first = V.run_case("scenarioCompareTorque", "orbiting", horizon_s=6.0, measure_floor=False)
    assert first.basilisk_cached == {} and V.cache_note([first]) is None
    second = V.run_case("scenarioCompareTorque", "orbiting", horizon_s=6.0, measure_floor=False)
    assert set(second.basilisk_cached) == {"basilisk_bsm", "basilisk_mjscene"}
    assert second.metrics()["basilisk_read_from_cache"] == second.basilisk_cached
    note = V.cache_note([second, first])
    assert "2 of this table's Basilisk runs" in note and "1 of 2 cases" in note and run_cache.CACHE_ENV in note
    assert V.summary([second])["basilisk_trajectories_read_from_cache"] == 2
    m1, m2 = first.metrics(), second.metrics()
    for pair in ("bsm_vs_basilisk", "mujoco_vs_mjscene"):
        assert m1[pair] == m2[pair]  # the same comparison, number for number


def test_only_the_latest_source_trees_are_kept(cache, case, monkeypatch):
    import os
    import time

    for i in range(run_cache.KEEP_TREES + 2):
        monkeypatch.setattr(run_cache, "package_digest", lambda i=i: f"{i:016d}" + "0" * 24)
        run_cache.cached_execute(case.with_grid(n_steps=10), ENGINE)
        os.utime(cache / f"{i:016d}", (time.time() - 100 + i, time.time() - 100 + i))  # written in this order
    kept = sorted(d.name for d in cache.iterdir())
    assert kept == [f"{i:016d}" for i in range(2, run_cache.KEEP_TREES + 2)]
