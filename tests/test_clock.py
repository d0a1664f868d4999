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
def run_10ms():
    p = compare_rw_panels.validate_parameters()
    case = list(compare_rw_panels.cases(p).values())[0].with_grid(n_steps=2000, record_every=0)
    run = plan(case, "bsm", record=False)
    run.execute()
    return run


SWITCH_S = 0.02  # the switch interval of the test [s]: a wait of this size is unmistakable


@needs_clock
def test_a_run_beside_a_python_thread_is_charged_only_its_own_time(run_10ms):
    """Beside a thread that runs Python, the return from the nogil loop waits for the switch
    interval; that wait is measured and subtracted, and an uncontended run has (almost) none."""
    alone = [run_10ms.execute() for _ in range(5)]
    assert statistics.median(t.extras["return_wait_s"] for t in alone) < 1e-4  # inside the allowance
    interval = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_S)
    stop, running = threading.Event(), threading.Event()

    def busy():
        x = 0
        while not stop.is_set():
            x += 1
            running.set()

    thread = threading.Thread(target=busy)
    thread.start()
    try:
        assert running.wait(5.0)
        beside = []
        for _ in range(5):
            start = time.perf_counter()
            tr = run_10ms.execute()
            beside.append((time.perf_counter() - start, tr))
    finally:
        stop.set()
        thread.join()
        sys.setswitchinterval(interval)
    waits = [tr.extras["return_wait_s"] for _, tr in beside]
    assert 0.25 * SWITCH_S < statistics.median(waits) < 5 * SWITCH_S  # the switch interval, seen
    for span, tr in beside:
        assert 0.0 < tr.runtime_s <= span - tr.extras["return_wait_s"]
    # what is left is the run (two threads on a shared machine: up to twice as slow), not the wait
    t_alone = statistics.median(t.runtime_s for t in alone)
    assert statistics.median(t.runtime_s for _, t in beside) < 2 * t_alone + 0.25 * SWITCH_S
