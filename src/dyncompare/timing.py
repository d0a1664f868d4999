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
import os
import platform
import statistics
import time
from typing import Callable

import numpy as np

from .io import environment_versions


def time_interleaved(runs: dict[str, Callable[[], object]], trials: int) -> dict[str, float]:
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
    """
    if trials < 1:
        raise ValueError(f"parameter 'timing_trials' = {trials!r} is invalid: expected an integer >= 1")
    for fn in runs.values():  # warm-up: JIT compile, caches
        fn()
    samples: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(trials):
        for name, fn in runs.items():
            start = time.perf_counter()
            out = fn()
            wall = time.perf_counter() - start
            reported = out if isinstance(out, float) else getattr(out, "runtime_s", None)
            samples[name].append(float(reported) if reported is not None else wall)
    return {k: statistics.median(v) for k, v in samples.items()}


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
