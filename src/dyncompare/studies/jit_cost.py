"""What the just-in-time compilation costs: first call in a fresh process with an empty
numba cache, then in a second process that loads the cached machine code.

Each measurement is a separate Python process (``NUMBA_CACHE_DIR`` pointing at a fresh
folder for the pair), timing the first short propagation of each engine of the extended
multibody spacecraft (kernel compile or cache load, plus the per-process compile of the
shared RK4 loop) and, for reference, the second one (pure run time).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

_PROBE = r"""
import json, time
t0 = time.perf_counter()
from dyncompare.runner import build_engine
from dyncompare.scenarios import compare_orbit_multibody as mb
out = {"import_s": time.perf_counter() - t0}
case = mb.cases(mb.validate_parameters())["extended"]
grid = case.grid.with_steps(10)
for name in ("bsm", "mujoco"):
    engine = build_engine(case, name)
    t = time.perf_counter(); engine.propagate(grid); first = time.perf_counter() - t
    t = time.perf_counter(); engine.propagate(grid); second = time.perf_counter() - t
    out[name] = {"first_call_s": first, "warm_call_s": second}
print(json.dumps(out))
"""


def _probe(cache_dir: str) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    env.pop("DYNCOMPARE_DISABLE_JIT", None)
    done = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"JIT probe failed: {done.stderr.strip()[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure_jit_cost() -> dict:
    """``{"cold": {...}, "cached": {...}}``: per engine the first-call and warm-call
    times [s] of a 10-step propagation in a fresh process, with an empty numba cache and
    then with the cache the first process wrote."""
    with tempfile.TemporaryDirectory(prefix="dyncompare-numba-cache-") as cache:
        cold = _probe(cache)
        cached = _probe(cache)
    return {"cold": cold, "cached": cached}
