"""The machine's parallel ceiling beside a study's speedup (dyncompare.parallel_capacity)."""

from __future__ import annotations

import threading
import time

import pytest

from dyncompare import parallel_capacity as pc
from dyncompare.jit import JIT_ENABLED

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled (DYNCOMPARE_DISABLE_JIT=1): the loop holds the GIL")


@needs_jit
def test_loop_releases_the_gil():
    """While a thread runs the loop, this thread keeps running: no gap in its progress near
    the loop's duration (a loop that held the GIL would stop this one for all of it)."""
    pc._busy_loop(1000)
    start = time.perf_counter()
    pc._busy_loop(2_000_000)
    n_iter = int(2_000_000 * 0.3 / (time.perf_counter() - start))
    worker = threading.Thread(target=pc._busy_loop, args=(n_iter,))
    t_start = last = time.perf_counter()  # a loop holding the GIL may stall start() itself
    gap = 0.0
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
    duration = time.perf_counter() - t_start
    assert duration > 0.1
    assert gap < 0.5 * duration, f"main thread stalled {gap:.3f} s of {duration:.3f} s: the loop holds the GIL"


@needs_jit
def test_measure_reports_a_speedup_within_what_threads_can_give():
    c = pc.measure(2, seconds=0.05, trials=1)
    assert c["measured"] and c["n_threads"] == 2
    assert c["single_s"] > 0.0 and c["together_s"] > 0.0
    assert c["speedup"] == pytest.approx(2 * c["single_s"] / c["together_s"])
    assert 0.4 < c["speedup"] < 2.3


@pytest.mark.parametrize("kw, name", [({"n_threads": 1}, "n_threads"), ({"n_threads": 2.5}, "n_threads"),
                                      ({"seconds": 0.0}, "seconds"), ({"seconds": float("nan")}, "seconds")])
def test_measure_refuses_bad_input(kw, name):
    with pytest.raises(ValueError, match=f"'{name}'"):
        pc.measure(**kw)


def test_sweep_capacity_needs_a_one_worker_rerun(monkeypatch):
    monkeypatch.setattr(pc, "measure", lambda n: {"n_threads": n, "measured": True, "single_s": 1.0,
                                                  "together_s": 1.6, "speedup": 1.25})
    assert pc.beside_sweep({"2": 10.0}) is None
    assert pc.beside_sweep({"in_process": 10.0, "1": 10.0}) is None
    c = pc.beside_sweep({"2": 8.0, "1": 10.0})
    assert c["sweep_speedup"] == pytest.approx(1.25)
    assert c["sweep_speedup_of_ceiling"] == pytest.approx(1.0)
    note = pc.describe(c)
    assert "1.25x as fast on 2 workers" in note and "already compiled" in note and "100 %" in note
    assert pc.describe(None) == ""
    unmeasured = {"n_threads": 2, "measured": False, "reason": "numba is disabled", "sweep_speedup": 1.0}
    assert "not measured: numba is disabled" in pc.describe(unmeasured)


def test_sweep_capacity_from_the_sweeps_own_runs(monkeypatch):
    """The runs' slowdown on n workers bounds the speedup: 10 s of runs on one worker that
    take 12.5 s (summed) on two allow at most 1.6x; a sweep at 1.44x reached 90 % of it."""
    monkeypatch.setattr(pc, "measure", lambda n: {"n_threads": n, "measured": True, "single_s": 1.0,
                                                 "together_s": 1.0, "speedup": 2.0})
    c = pc.beside_sweep({"1": 14.4, "2": 10.0}, {"1": 10.0, "2": 12.5, "in_process": 3.0})
    assert c["runs_slowdown"] == pytest.approx(1.25)
    assert c["propagation_ceiling"] == pytest.approx(1.6)
    assert c["sweep_speedup_of_propagation_ceiling"] == pytest.approx(0.9)
    note = pc.describe(c)
    assert "1.25x as long on 2 workers" in note and "at most 1.60x" in note and "90 %" in note
    assert "runs_slowdown" not in pc.beside_sweep({"1": 14.4, "2": 10.0})  # without the runs: no claim
    assert "runs_slowdown" not in pc.beside_sweep({"1": 14.4, "2": 10.0}, {"2": 12.5})
