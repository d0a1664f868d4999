"""How much faster this machine runs ``n`` compute-bound threads than one: the ceiling of a
study's speedup with ``n`` workers.

Two vCPUs of a shared or hyper-threaded machine are often not two independent cores: two
busy threads each run slower than one alone. A study that re-runs its sweep on one and on
two workers (``compare_workers``) reports its speedup beside this ceiling, measured the
same way the workers run: one compiled loop that releases the GIL (as the integrator loops
do), alone and then ``n`` copies at once in ``n`` threads of this process.
"""

from __future__ import annotations

import statistics
import threading
import time
from typing import Any

from .jit import JIT_ENABLED, jit


@jit(nrt=False, nogil=True)
def _busy_loop(n_iter: int) -> float:
    """A compute-bound floating-point recurrence of ``n_iter`` steps (no memory traffic),
    like a small integrator loop: a damped rotation, its result returned so that nothing
    is optimized away."""
    x, y = 1.0, 0.0
    c, s = 0.99999, 0.004472113
    for _ in range(n_iter):
        x, y = c * x - s * y + 1e-9, s * x + c * y
    return x + y


def _run_together(n_threads: int, n_iter: int) -> float:
    """Wall time [s] of ``n_threads`` copies of the loop started together."""
    barrier = threading.Barrier(n_threads + 1)

    def work() -> None:
        barrier.wait()
        _busy_loop(n_iter)

    threads = [threading.Thread(target=work) for _ in range(n_threads)]
    for t in threads:
        t.start()
    barrier.wait()
    start = time.perf_counter()
    for t in threads:
        t.join()
    return time.perf_counter() - start


def measure(n_threads: int = 2, seconds: float = 0.25, trials: int = 3) -> dict[str, Any]:
    """The speedup ``n_threads`` threads give over one on this machine, now.

    Parameters
    ----------
    n_threads : int
        Threads run at once (a study's largest worker count), >= 2.
    seconds : float
        Target duration [s] of one copy of the loop alone (calibrated once).
    trials : int
        Alternating trials of one copy alone and ``n_threads`` at once; medians reported.

    Returns
    -------
    dict
        ``n_threads``, ``single_s`` (one copy alone), ``together_s`` (all at once, wall),
        ``speedup`` = ``n_threads * single_s / together_s`` (``n_threads`` on a machine of
        independent cores, 1 when nothing runs in parallel), ``measured`` (False, with
        ``reason``, when the loop cannot release the GIL: numba disabled).
    """
    if int(n_threads) != n_threads or n_threads < 2:
        raise ValueError(f"parameter 'n_threads' = {n_threads!r} is invalid: expected an integer >= 2")
    if not seconds > 0.0:
        raise ValueError(f"parameter 'seconds' = {seconds!r} is invalid: expected a duration > 0 s")
    if not JIT_ENABLED:
        return {"n_threads": int(n_threads), "measured": False,
                "reason": "numba is disabled: the loop holds the GIL, threads cannot run it in parallel"}
    _busy_loop(1000)  # compile
    start = time.perf_counter()
    _busy_loop(1_000_000)
    n_iter = max(1_000_000, int(1_000_000 * seconds / max(time.perf_counter() - start, 1e-9)))
    single, together = [], []
    for _ in range(trials):
        single.append(_run_together(1, n_iter))
        together.append(_run_together(int(n_threads), n_iter))
    t1, tn = statistics.median(single), statistics.median(together)
    return {"n_threads": int(n_threads), "measured": True, "single_s": t1, "together_s": tn,
            "speedup": n_threads * t1 / tn, "iterations": n_iter}


def beside_sweep(wall_by_workers: dict[str, float],
                 runs_by_workers: dict[str, float] | None = None) -> dict[str, Any] | None:
    """A sweep timed on one worker and on ``n > 1`` (``{"1": wall_s, "2": wall_s, ...}``,
    each timed with the loops already compiled; other keys, such as ``"in_process"``,
    ignored): its speedup from one to ``n`` workers
    beside the machine's ceiling for ``n`` (:func:`measure`, run now: call it right after
    the sweeps). None without both timings.

    ``runs_by_workers`` (the same keys): the sweep's own runs, each task's median run time
    summed, at each size. Their ratio is what running ``n`` at once cost each run on this
    machine for this work (memory and shared cores, which the compute-bound loop of
    :func:`measure` does not feel), so ``n x runs[1] / runs[n]`` is the speedup the
    propagations alone allow (``runs_slowdown``, ``propagation_ceiling``,
    ``sweep_speedup_of_propagation_ceiling``); the rest is the harness's.
    """
    sizes = sorted(int(k) for k in wall_by_workers if k.isdigit())
    if 1 not in sizes or sizes[-1] < 2:
        return None
    n = sizes[-1]
    out = measure(n)
    out["sweep_speedup"] = wall_by_workers["1"] / wall_by_workers[str(n)]
    if out["measured"]:
        out["sweep_speedup_of_ceiling"] = out["sweep_speedup"] / out["speedup"]
    runs = runs_by_workers or {}
    if runs.get("1", 0.0) > 0.0 and runs.get(str(n), 0.0) > 0.0:
        out["runs_s"] = {"1": runs["1"], str(n): runs[str(n)]}
        out["runs_slowdown"] = runs[str(n)] / runs["1"]
        out["propagation_ceiling"] = n * runs["1"] / runs[str(n)]
        out["sweep_speedup_of_propagation_ceiling"] = out["sweep_speedup"] / out["propagation_ceiling"]
    return out


def describe(c: dict[str, Any] | None) -> str:
    """A sentence for the book: the sweep's speedup beside the ceiling (empty for None)."""
    if c is None:
        return ""
    n = c["n_threads"]
    line = (f"With the loops already compiled (the re-runs), the sweep ran {c['sweep_speedup']:.2f}x as fast on {n} "
            "workers as on one. ")
    if not c["measured"]:
        return line + f"The machine's ceiling was not measured: {c['reason']}."
    line += (f"On this machine, at the time of the study, {n} copies of one compiled loop run at once in {n} "
             f"threads finished {c['speedup']:.2f}x as fast as one alone ({c['single_s']:.3f} s alone, "
             f"{c['together_s']:.3f} s together), and the sweep reached {100 * c['sweep_speedup_of_ceiling']:.0f} % "
             "of that.")
    if "runs_slowdown" in c:
        r1, rn = c["runs_s"]["1"], c["runs_s"][str(n)]
        line += (f" The sweep's own propagations each took {c['runs_slowdown']:.2f}x as long on {n} workers as on one "
                 f"(each task's median run, summed: {r1:.2f} s on one worker, {rn:.2f} s on {n}). So for this work, "
                 f"{n} workers can give at most {c['propagation_ceiling']:.2f}x here, and the sweep reached "
                 f"{100 * c['sweep_speedup_of_propagation_ceiling']:.0f} % of that. The rest is the tasks' Python "
                 "parts (building each case and engine, taking turns for the GIL) and the balance of the workers.")
    return line
