"""The clock read inside compiled loops, and the GIL wait it takes out of a run's time."""

from __future__ import annotations

import statistics
import sys
import threading
import time

import pytest

from dyncompare.integrator import clock
from dyncompare.jit import JIT_ENABLED, jit
from dyncompare.runner import plan
from dyncompare.scenarios import compare_rw_panels

needs_clock = pytest.mark.skipif(not (JIT_ENABLED and clock.SAME_CLOCK),
                                 reason="NOT TESTED: needs numba and perf_counter on CLOCK_MONOTONIC (Linux)")


@jit(nogil=True, cache=False)
def _stamp():
    return clock.monotonic_ns()


@needs_clock
def test_compiled_clock_is_perf_counters_clock():
    _stamp()
    for _ in range(100):
        before = time.perf_counter_ns()
        inside = _stamp()
        after = time.perf_counter_ns()
        assert before <= inside <= after


def test_interpreted_clock_is_perf_counter():
    before = time.perf_counter_ns()
    inside = _stamp.py_func()
    assert before <= inside <= time.perf_counter_ns()


def test_return_wait_keeps_the_allowance():
    now = time.perf_counter_ns()
    assert clock.return_wait_ns(now) == 0  # a return just now: inside the allowance
    wait = clock.return_wait_ns(now - 10 * clock.RETURN_ALLOWANCE_NS)
    if clock.SAME_CLOCK:
        assert wait >= 9 * clock.RETURN_ALLOWANCE_NS
    else:
        assert wait == 0


@pytest.fixture(scope="module")
def short_run():
    p = compare_rw_panels.validate_parameters()
    case = list(compare_rw_panels.cases(p).values())[0].with_grid(n_steps=200, record_every=0)
    run = plan(case, "bsm", record=False)
    run.execute()
    return run


@needs_clock
def test_a_run_beside_a_python_thread_is_charged_only_its_own_time(short_run):
    """Beside a thread that runs Python, the return from the nogil loop waits for the switch
    interval; that wait is measured and subtracted, and an uncontended run has none."""
    alone = [short_run.execute() for _ in range(7)]
    assert statistics.median(t.extras["return_wait_s"] for t in alone) == 0.0
    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.005)
    stop = threading.Event()

    def busy():
        x = 0
        while not stop.is_set():
            x += 1

    thread = threading.Thread(target=busy)
    thread.start()
    try:
        beside = []
        for _ in range(7):
            start = time.perf_counter()
            tr = short_run.execute()
            beside.append((time.perf_counter() - start, tr))
    finally:
        stop.set()
        thread.join()
        sys.setswitchinterval(interval)
    waits = [tr.extras["return_wait_s"] for _, tr in beside]
    assert statistics.median(waits) > 1e-3  # the 5 ms switch interval, seen
    for span, tr in beside:
        assert 0.0 < tr.runtime_s < span - tr.extras["return_wait_s"] + 1e-9
    # what is left is the run: within a few times the uncontended run, not the 5 ms wait
    assert statistics.median(t.runtime_s for _, t in beside) < statistics.median(t.runtime_s for t in alone) + 2e-3
