"""The runtime protocol (:ref:`conventions <conventions-runtime>`), used by every scenario and the benchmarks.

For each case the models are built first (setup, not timed); then one discarded warm-up
run per engine, then ``trials`` measured runs interleaved (B, M, B, M, ...) so that drift
of the machine hits both engines alike, timed with ``time.perf_counter`` around the
propagation alone with recorders off; the median is reported. How the cost grows with the
size of the model is summarized by an affine fit (:func:`fit_affine`).
"""

from __future__ import annotations

import csv
import io
import math
import os
import platform
import statistics
import time
from typing import Callable

import numpy as np

from .io import environment_versions


#: shortest trial [s] of the side-by-side benchmark with Basilisk (``dyncompare bench-basilisk``)
SIDE_BY_SIDE_MIN_TRIAL_S = 0.2


def time_interleaved(runs: dict[str, Callable[[], object]], trials: int, min_trial_s: float = 0.0,
                     report: dict | None = None) -> dict[str, float]:
    """Median propagation time [s] of each callable under the interleaved protocol.

    Parameters
    ----------
    runs : dict
        Engine name -> callable running one propagation (setup already done). A callable
        that returns a :class:`~dyncompare.engines.base.Trajectory` (or a float) is timed by
        the propagation time it reports (``runtime_s``: the RK4 loop alone, outputs and
        any process start-up excluded); otherwise by the wall time of the call.
    trials : int
        Measured trials per engine (after one warm-up each).
    min_trial_s : float
        Shortest trial [s] of wall time. ``0`` (the default): a trial is one propagation.
        Otherwise, after the warm-up, one more discarded run of each engine sets its repeat
        count ``ceil(min_trial_s / wall time)``, and each trial is that many propagations
        back to back, timed as their mean. On a machine whose speed drifts over fractions of
        a second, a 5 ms propagation samples one moment while a 200 ms one beside it spans
        many; with trials of comparable length the two engines of a ratio see the same machine.
    report : dict, optional
        Receives ``"repeats"``: engine name -> propagations per trial, and ``"samples"``:
        engine name -> each trial's time [s], in trial order (trial ``i`` of every engine
        ran within the same pass, so two engines' ``i``-th samples form a pair; see
        :func:`paired_ratios`).
    """
    if trials < 1:
        raise ValueError(f"parameter 'timing_trials' = {trials!r} is invalid: expected an integer >= 1")
    check_min_trial_s(min_trial_s)
    for fn in runs.values():  # warm-up: JIT compile, caches
        fn()
    repeats = {k: 1 for k in runs}
    if min_trial_s > 0.0:
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            wall = time.perf_counter() - start
            repeats[name] = max(1, math.ceil(min_trial_s / max(wall, 1e-9)))
    samples: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(trials):
        for name, fn in runs.items():
            total = 0.0
            for _ in range(repeats[name]):
                total += _one_run(fn)
            samples[name].append(total / repeats[name])
    if report is not None:
        report["repeats"] = repeats
        report["samples"] = samples
    return {k: statistics.median(v) for k, v in samples.items()}


def paired_ratios(numerator: list[float], denominator: list[float]) -> list[float]:
    """``numerator[i] / denominator[i]`` for each trial ``i`` of :func:`time_interleaved`'s
    samples: the ratio within one pass of the interleaved trials, where both engines saw the
    machine at nearly the same moment. Their spread shows how far one reading of a ratio
    can move on this machine; the reported ratio stays the ratio of the medians.

    Raises
    ------
    ValueError
        If the lists differ in length or are empty, or a denominator is not > 0.
    """
    if len(numerator) != len(denominator) or not numerator:
        raise ValueError(f"paired_ratios needs two non-empty lists of equal length, got {len(numerator)} "
                         f"and {len(denominator)} samples")
    if not all(d > 0.0 for d in denominator):
        raise ValueError(f"paired_ratios: every denominator sample must be > 0, got {denominator!r}")
    return [n / d for n, d in zip(numerator, denominator)]


def timed_trial(fn: Callable[[], object], min_trial_s: float = 0.0) -> tuple[float, list[object]]:
    """One trial of the side-by-side protocol: ``fn`` run back to back until ``min_trial_s``
    [s] of wall time has passed (at least once).

    Returns
    -------
    tuple
        The mean propagation time [s] of the runs (each timed as :func:`time_interleaved`
        times one: the ``runtime_s`` it reports, else its wall time) and the outputs of the
        runs, in order (their count is the trial's repeat count).
    """
    outputs: list[object] = []
    total = 0.0
    start = time.perf_counter()
    while not outputs or time.perf_counter() - start < min_trial_s:
        seconds, out = _timed_call(fn)
        total += seconds
        outputs.append(out)
    return total / len(outputs), outputs


def check_min_trial_s(min_trial_s: float) -> float:
    """``min_trial_s`` [s] if it is a finite number >= 0, else a ``ValueError`` naming it."""
    if isinstance(min_trial_s, bool) or not isinstance(min_trial_s, (int, float)) or not (
            math.isfinite(min_trial_s) and min_trial_s >= 0.0):
        raise ValueError(f"parameter 'min_trial_s' = {min_trial_s!r} is invalid: expected a finite number >= 0 [s]")
    return float(min_trial_s)


def _one_run(fn: Callable[[], object]) -> float:
    """Propagation time [s] of one call: the time it reports, else its wall time."""
    return _timed_call(fn)[0]


def _timed_call(fn: Callable[[], object]) -> tuple[float, object]:
    """``(propagation time [s], output)`` of one call: the time it reports, else its wall time."""
    start = time.perf_counter()
    out = fn()
    wall = time.perf_counter() - start
    reported = out if isinstance(out, float) else getattr(out, "runtime_s", None)
    return (float(reported) if reported is not None else wall), out


def runtime_csv(first_header: str, rows: list[tuple[str, float, float]]) -> str:
    """The runtime CSV: ``<first_header>,BSM [s],MuJoCo [s],Speedup (BSM/MuJoCo)``.

    Seconds with 4 decimals, speedup = BSM / MuJoCo with 2 decimals; fields quoted where
    needed (a case name may hold a comma).
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([first_header, "BSM [s]", "MuJoCo [s]", "Speedup (BSM/MuJoCo)"])
    for case, bsm_s, mj_s in rows:
        writer.writerow([case, f"{bsm_s:.4f}", f"{mj_s:.4f}", f"{bsm_s / mj_s:.2f}"])
    return buf.getvalue()


def fit_affine(n, cost, per: str = "per_panel_s") -> dict[str, float]:
    """Least-squares ``cost = a + b n`` over every point: ``{"fixed_s": a, per: b, "r2":
    coefficient of determination}`` (costs per step [s]; ``n`` the number of panels, segments, ...)."""
    n = np.asarray(n, float)
    cost = np.asarray(cost, float)
    b, a = np.polyfit(n, cost, 1)
    resid = cost - (a + b * n)
    total = float(np.sum((cost - cost.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / total if total > 0 else 1.0
    return {"fixed_s": float(a), per: float(b), "r2": r2}


def fit_affine_over_sizes(n, cost, per: str) -> dict[str, float] | None:
    """:func:`fit_affine` of ``cost`` over the sizes ``n``; None with fewer than two distinct
    sizes (no line through a single size)."""
    return fit_affine(n, cost, per=per) if len(set(n)) >= 2 else None


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (or platform.processor())."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_description() -> dict:
    """The machine a runtime table was measured on."""
    return {
        "cpu_model": cpu_model(),
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()} {platform.machine()}",
        **environment_versions(),
    }
