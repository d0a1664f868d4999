"""Side-by-side runtime of our engines and Basilisk's C++ engines on the same work.

Every timed case of every registered scenario (``TIMED`` of the scenario module: the
cases of its runtime table), at the given parameters: our BSM, Basilisk ``spacecraft``,
our MuJoCo engine, Basilisk ``MJScene``, all built from the one case by the runner, on RK4
with the same step and horizon, recorders off, setup excluded, one warm-up, interleaved
trials, median (the :ref:`runtime protocol <conventions-runtime>`). Written to
``results/basilisk_runtime.csv`` with the machine description beside it.
"""

from __future__ import annotations

import csv
import io as _io
from typing import Any

from ..io import ResultSet, json_text
from ..paths import resolve_results_dir
from ..runner import plan
from ..scenarios.registry import SCENARIOS
from ..timing import machine_description, time_interleaved

HEADER = ["Case", "BSM (ours) [s]", "Basilisk spacecraft [s]", "MuJoCo (ours) [s]", "Basilisk MJScene [s]",
          "Speedup BSM (Basilisk/ours)", "Speedup MuJoCo (MJScene/ours)"]
ENGINES = ("bsm", "basilisk_bsm", "mujoco", "basilisk_mjscene")


def timed_cases(params: dict[str, dict[str, Any]] | None = None) -> list[tuple[str, Any]]:
    """``[(name, case)]``: every scenario's timed cases, in series order (``params``:
    scenario name -> parameter overrides). A scenario with one timed case is named by
    itself, otherwise ``"<scenario> <case label>"``."""
    params = params or {}
    out = []
    for name, info in SCENARIOS.items():
        module = info.load()
        cases = module.cases(module.validate_parameters(**params.get(name, {})))
        for label in module.TIMED:
            out.append((name if len(module.TIMED) == 1 else f"{name} {label}", cases[label]))
    return out


def run_benchmark(trials: int = 5, results_dir=None, params: dict[str, dict[str, Any]] | None = None) -> dict[str, Any]:
    """Time every case of :func:`timed_cases` and write ``basilisk_runtime.csv`` and
    ``basilisk_runtime.json``.

    Returns the JSON dict (cases with medians and ratios, machine, trials).
    """
    rows = []
    out = {"trials": trials, "machine": machine_description(), "cases": {}}
    for name, case in timed_cases(params):
        runs = {e: plan(case, e, record=False) for e in ENGINES}
        med = time_interleaved({e: r.execute for e, r in runs.items()}, trials)
        ratio_bsm = med["basilisk_bsm"] / med["bsm"]
        ratio_mj = med["basilisk_mjscene"] / med["mujoco"]
        out["cases"][name] = {**{f"{k}_s": v for k, v in med.items()}, "speedup_bsm": ratio_bsm, "speedup_mujoco": ratio_mj}
        rows.append([name, f"{med['bsm']:.4f}", f"{med['basilisk_bsm']:.4f}", f"{med['mujoco']:.4f}",
                     f"{med['basilisk_mjscene']:.4f}", f"{ratio_bsm:.2f}", f"{ratio_mj:.2f}"])
    buf = _io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(HEADER)
    writer.writerows(rows)
    rs = ResultSet(resolve_results_dir(results_dir))
    rs.add_text("basilisk_runtime.csv", buf.getvalue())
    rs.add_text("basilisk_runtime.json", json_text(out))
    rs.commit()
    return out
