"""The disk-cacheable integrator loops (:mod:`dyncompare.integrator.loop_cache`).

They must give the same states as the first-class-function loops, bit for bit, for the
fixed and the adaptive schemes on both engines, and a second process must load them from
numba's cache instead of compiling.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from dyncompare.integrator import adaptive, fixed, loop_cache
from dyncompare.jit import JIT_ENABLED
from dyncompare.runner import build_engine
from dyncompare.scenarios import compare_rw_panels as rw

pytestmark = pytest.mark.skipif(not JIT_ENABLED, reason="numba JIT disabled: no compiled loops")


@pytest.fixture(scope="module")
def case():
    c = rw.cases(rw.validate_parameters())["main"]
    return c


def _fixed_both(engine, tab, n_steps=300, h=0.05):
    rhs, post, args = engine.kernels(True)
    pre = engine.pre_step_kernel(True) or fixed.no_input
    from dyncompare.integrator.step import step_functions  # noqa: PLC0415

    out = []
    for use_cache in (True, False):
        y = engine.initial_state()
        records = np.empty((n_steps + 1, y.size))
        work = np.empty((tab.stages + 1, y.size))
        rest = (0.0, y, h, 0, n_steps, 1, args, records, 0, work)
        if use_cache:
            run = loop_cache.cached_loop(fixed._fixed_loop, tab, tab.weights()[:1], True, rhs, pre, post)
            assert run is not None
            status, n_rec, _, _ = run(*rest)
        else:
            step = step_functions(tab, tab.weights()[:1], True, in_place=True)
            status, n_rec, _, _ = fixed._fixed_loop(step, rhs, pre, post, *rest)
        assert status == -1
        out.append(records[:n_rec].copy())
    return out


@pytest.mark.parametrize("engine_name", ["bsm", "mujoco"])
@pytest.mark.parametrize("scheme", ["euler", "rk2", "rk4"])
def test_cached_fixed_loop_is_bit_identical(case, engine_name, scheme):
    from dyncompare.integrator.tableau import scheme as tableau  # noqa: PLC0415

    cached, plain = _fixed_both(build_engine(case, engine_name), tableau(scheme))
    np.testing.assert_array_equal(cached, plain)


@pytest.mark.parametrize("engine_name", ["bsm", "mujoco"])
@pytest.mark.parametrize("scheme", ["rkf45", "rkf78"])
def test_cached_adaptive_loop_is_bit_identical(case, engine_name, scheme, monkeypatch):
    engine = build_engine(case, engine_name)
    rhs, post, args = engine.kernels(True)
    runs = []
    for use_cache in (True, False):
        if not use_cache:
            monkeypatch.setattr(adaptive, "cached_loop", lambda *a, **k: None)
        _, states, final, _, counts = adaptive.propagate_adaptive(
            scheme, rhs, engine.pre_step_kernel(True), post, engine.initial_state(), 0.5, 40, 1, args,
            rel_tol=1e-8, abs_tol=1e-8, norm_groups=engine.norm_groups(), compiled=True)
        runs.append((states, counts))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    assert runs[0][1] == runs[1][1] and runs[0][1].rejected >= 0


def test_a_second_process_loads_the_loop_from_the_cache(tmp_path):
    """Two fresh processes with the same cache folders: the first compiles the generated loop,
    the second finds it in numba's cache."""
    script = textwrap.dedent("""
        from dyncompare.integrator import fixed, loop_cache
        from dyncompare.integrator.tableau import RK4
        from dyncompare.runner import build_engine
        from dyncompare.scenarios import compare_orbit as o
        import numpy as np
        case = o.cases(o.validate_parameters())["main"]
        e = build_engine(case, "bsm")
        rhs, post, args = e.kernels(True)
        run = loop_cache.cached_loop(fixed._fixed_loop, RK4, RK4.weights()[:1], True, rhs, fixed.no_input, post)
        y = e.initial_state()
        run(0.0, y, 10.0, 0, 10, 0, args, np.empty((1, y.size)), 0, np.empty((5, y.size)))
        print(sum(run.stats.cache_hits.values()), sum(run.stats.cache_misses.values()))
    """)
    env = dict(os.environ, DYNCOMPARE_LOOP_CACHE=str(tmp_path / "loops"), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    counts = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
              .stdout.split() for _ in range(2)]
    assert counts[0] == ["0", "1"], counts  # compiled
    assert counts[1] == ["1", "0"], counts  # loaded


def test_no_cache_folder_falls_back(monkeypatch):
    monkeypatch.setattr(loop_cache, "cache_dir", lambda: None)
    loop_cache._cached.cache_clear()
    from dyncompare.integrator.tableau import RK4  # noqa: PLC0415
    from dyncompare.engines.bsm import kernel  # noqa: PLC0415

    assert loop_cache.cached_loop(fixed._fixed_loop, RK4, RK4.weights()[:1], True, kernel.rhs, fixed.no_input,
                                  kernel.post_step) is None
    loop_cache._cached.cache_clear()


def test_threads_loading_one_new_loop_at_once_get_the_same_function(monkeypatch, tmp_path):
    """The studies' thread workers may ask for the same generated loop at the same moment:
    each gets the one loaded module's ``run`` (no thread sees a module another is still
    executing)."""
    from concurrent.futures import ThreadPoolExecutor  # noqa: PLC0415

    from dyncompare.engines.bsm import kernel  # noqa: PLC0415
    from dyncompare.integrator.tableau import RK4  # noqa: PLC0415

    monkeypatch.setattr(loop_cache, "cache_dir", lambda: tmp_path)
    loop_cache._cached.cache_clear()
    weights = RK4.weights()[:1] * (1.0 + 2.0**-40)  # a loop no earlier test generated (its own module)
    ask = lambda _: loop_cache.cached_loop(fixed._fixed_loop, RK4, weights, True, kernel.rhs, fixed.no_input,  # noqa: E731
                                           kernel.post_step)
    try:
        with ThreadPoolExecutor(max_workers=8) as pool:
            runs = list(pool.map(ask, range(8)))
    finally:
        loop_cache._cached.cache_clear()
    assert runs[0] is not None and all(r is runs[0] for r in runs)
    assert len(list(tmp_path.glob("dyncompare_loop_*.py"))) == 1


def test_module_text_is_generated_under_the_load_lock(monkeypatch, tmp_path):
    """Generating a loop's module parses source with ``ast``, which CPython 3.11 does not
    allow in two threads at once (``SystemError: AST constructor recursion depth mismatch``
    in a study's thread worker): the generation holds the load lock."""
    from dyncompare.engines.bsm import kernel  # noqa: PLC0415
    from dyncompare.integrator.tableau import RK4  # noqa: PLC0415

    held = []
    original = loop_cache._module_text

    def spy(*args):
        held.append(loop_cache._LOAD_LOCK._is_owned())
        return original(*args)

    monkeypatch.setattr(loop_cache, "_module_text", spy)
    monkeypatch.setattr(loop_cache, "cache_dir", lambda: tmp_path)
    loop_cache._cached.cache_clear()
    try:
        loop_cache.cached_loop(fixed._fixed_loop, RK4, RK4.weights()[:1] * (1.0 + 2.0**-41), True, kernel.rhs,
                               fixed.no_input, kernel.post_step)
    finally:
        loop_cache._cached.cache_clear()
    assert held == [True]
