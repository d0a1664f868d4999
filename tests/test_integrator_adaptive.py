"""Adaptive macro steps with Basilisk's semantics: the loop against an independent
transcription of ``svIntegratorAdaptiveRungeKutta::integrate``, the error estimate against
the true local error, rkf78 against scipy's DOP853, hooks, degenerate cases, bad input."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dyncompare.integrator import (
    RK4, RKF45, RKF78, SCHEMES, ButcherTableau, PropagationError, propagate_adaptive, propagate_fixed_step,
    rk_step,
)
from dyncompare.integrator.adaptive import max_relative_error, max_relative_error_groups, next_step, squared_norm
from dyncompare.jit import JIT_ENABLED, jit

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")
PAIRS = [RKF45, RKF78]

# ------------------------------------------------------------------ test problems


@jit
def kepler(t, y, args, ydot):
    """Planar two-body problem, mu = 1: y = (x, y, vx, vy)."""
    r2 = y[0] * y[0] + y[1] * y[1]
    f = -1.0 / (r2 * math.sqrt(r2))
    ydot[0] = y[2]
    ydot[1] = y[3]
    ydot[2] = f * y[0]
    ydot[3] = f * y[1]


@jit
def no_hook(y, args):
    return 0


def kepler_exact(t: float, e: float) -> np.ndarray:
    """The orbit of eccentricity ``e``, a = 1, periapsis at t = 0 on +x (Kepler's equation)."""
    E = t
    for _ in range(60):
        E -= (E - e * math.sin(E) - t) / (1.0 - e * math.cos(E))
    dE = 1.0 / (1.0 - e * math.cos(E))
    b = math.sqrt(1.0 - e * e)
    return np.array([math.cos(E) - e, b * math.sin(E), -math.sin(E) * dE, b * math.cos(E) * dE])


KEPLER_GROUPS = np.array([0, 2, 4])  # position, velocity: one norm each, as Basilisk's r and v states


def run_kepler(tab, tol, e=0.5, n_macro=20, macro_h=None, compiled=True, **kw):
    macro_h = 2.0 * math.pi / n_macro if macro_h is None else macro_h
    rhs, post = (kepler, no_hook) if compiled else (kepler.py_func, no_hook.py_func)
    return propagate_adaptive(tab, rhs, None, post, kepler_exact(0.0, e), macro_h, n_macro, 1, (), rel_tol=tol,
                              abs_tol=tol, norm_groups=KEPLER_GROUPS, compiled=compiled, progress=False, **kw)


# ------------------------------------------------------------------ Basilisk's loop, transcribed


def basilisk_integrate(tab, rhs, y, t_start, dt, rel_tol, abs_tol, bounds, log):
    """``svIntegratorAdaptiveRungeKutta::integrate`` written out plainly: the state norm
    of the kept (bStar = our b) solution, error = kept - other, std::min/max clamps."""
    s, n = tab.stages, y.size
    w = tab.weights()
    p = float(tab.error_order)
    time, h = t_start, dt
    while time < t_start + dt:
        out = np.empty((2, n))
        rk_step.py_func(rhs, time, y, h, (), tab.a_array, tab.c_array, w, np.empty((s + 1, n)), out)
        err = out[0] - out[1]
        worst = 0.0
        for g in range(len(bounds) - 1):
            lo, hi = bounds[g], bounds[g + 1]
            e_norm = math.sqrt(sum(float(v) * float(v) for v in err[lo:hi]))  # left to right (<= 3 entries)
            y_norm = math.sqrt(sum(float(v) * float(v) for v in out[0][lo:hi]))
            worst = max(worst, e_norm / (y_norm * rel_tol + abs_tol))
        log.append((time, h, worst <= 1.0))
        if worst <= 1.0:
            time += h
            y = out[0].copy()
        inv = math.inf if worst == 0.0 else 1.0 / worst  # C++: 1.0 / 0.0 = inf
        new = 0.9 * h * math.pow(inv, 1.0 / p)
        new = min(new, h * 4.0)
        new = max(new, h * 0.1)
        new = min(new, t_start + dt - time)
        h = new
    return y


@pytest.mark.parametrize("tab", PAIRS, ids=lambda t: t.name)
@pytest.mark.parametrize("tol", [1e-6, 1e-9])
def test_loop_is_basilisks_integrate_step_for_step(tab, tol):
    e, n_macro = 0.5, 8
    macro_h = 2.0 * math.pi / n_macro
    y = kepler_exact(0.0, e)
    log = []
    expected = [y]
    for k in range(n_macro):
        y = basilisk_integrate(tab, kepler.py_func, y, k * macro_h, macro_h, tol, tol, KEPLER_GROUPS, log)
        expected.append(y)
    t, states, final, _, counts = run_kepler(tab, tol, e=e, n_macro=n_macro, compiled=False)
    assert np.array_equal(states, np.array(expected))
    assert counts.accepted == sum(ok for _, _, ok in log) and counts.rejected == sum(not ok for _, _, ok in log)
    assert counts.rhs_evaluations == tab.stages * len(log)
    assert counts.rejected > 0  # the comparison covers rejections, too
    # every macro step starts with a trial of the full macro step
    starts = [h for (time, h, _) in log if any(abs(time - k * macro_h) < 1e-12 for k in range(n_macro))]
    assert starts[:1] == [macro_h] and starts.count(macro_h) >= n_macro


@pytest.mark.parametrize("tab", PAIRS, ids=lambda t: t.name)
def test_a_loose_tolerance_is_one_fixed_step_of_the_lower_order_per_macro_step(tab):
    """Every first trial accepted: the propagation is the fixed-step method with ``b``
    (bit for bit), or with ``b_hat`` under ``extrapolate``."""
    macro_h, n = 0.05, 40
    for extrapolate, weights in ((False, tab.b), (True, tab.b_hat)):
        _, _, final, _, counts = run_kepler(tab, 1e3, n_macro=n, macro_h=macro_h, compiled=JIT_ENABLED,
                                            extrapolate=extrapolate)
        fixed = ButcherTableau(c=tab.c, a=tab.a, b=weights, order=1)
        _, _, y, _ = propagate_fixed_step(kepler, no_hook, kepler_exact(0.0, 0.5), macro_h, n, 0, (),
                                          compiled=JIT_ENABLED, scheme=fixed, progress=False)
        assert np.array_equal(final, y)
        assert counts.rejected == 0 and counts.accepted == n and counts.rhs_evaluations == n * tab.stages


# ------------------------------------------------------------------ the pieces


def test_squared_norm_follows_eigens_reduction_order():
    # values where the order of the additions shows in the last bits
    x = np.array([1.0, 3e-9, 1e-8, 7e-9, 2e-8, 1.1e-8, 5e-9])
    sq = x * x
    assert squared_norm(x, 0, 1) == sq[0]
    assert squared_norm(x, 0, 3) == (sq[0] + sq[1]) + sq[2]  # <= 3: left to right
    assert squared_norm(x, 0, 4) == (sq[0] + sq[2]) + (sq[1] + sq[3])  # two packets of two
    assert squared_norm(x, 0, 5) == ((sq[0] + sq[2]) + (sq[1] + sq[3])) + sq[4]
    assert squared_norm(x, 0, 6) == ((sq[0] + sq[2]) + sq[4]) + ((sq[1] + sq[3]) + sq[5])
    assert squared_norm(x, 1, 4) == (sq[1] + sq[2]) + sq[3]  # a group inside the state
    if JIT_ENABLED:
        for lo, hi in [(0, 4), (0, 7), (2, 7)]:
            assert squared_norm(x, lo, hi) == squared_norm.py_func(x, lo, hi)
    rng = np.random.default_rng(0)
    for size in range(1, 40):  # and it is a sum of squares
        v = rng.standard_normal(size)
        assert squared_norm(v, 0, size) == pytest.approx(float(np.sum(v * v)), rel=1e-14)


def test_max_relative_error_uses_the_new_kept_state_and_groups():
    y_new = np.array([3.0, 4.0, 0.5, -2.0])
    y_other = np.array([3.0 + 3e-6, 4.0 - 4e-6, 0.5, -2.0 + 1e-7])
    bounds = np.array([0, 2, 3, 4])
    diff = np.empty(4)
    got = max_relative_error(y_new, y_other, bounds, 1e-6, 1e-8, diff)
    # group 0: |err| = 5e-6, |y| = 5 -> 5e-6 / (5e-6 + 1e-8); group 1: 0; group 2 (one entry): 1e-7/(2e-6+1e-8)
    assert got == pytest.approx(max(5e-6 / (5e-6 + 1e-8), 1e-7 / (2e-6 + 1e-8)), rel=1e-9)
    assert np.array_equal(diff, y_new - y_other)
    y_other[2] = math.nan
    assert math.isnan(max_relative_error(y_new, y_other, bounds, 1e-6, 1e-8, diff))  # nan is not skipped
    assert max_relative_error(y_new, y_new, bounds, 1e-6, 1e-8, diff) == 0.0


def test_a_group_without_relative_tolerance_uses_abs_tol_alone():
    """MJScene's qpos/qvel with a free body: relTol 0, so a group's tolerance is abs_tol."""
    y_new = np.array([3.0, 4.0, 0.5, -2.0])
    y_other = np.array([3.0 + 3e-6, 4.0 - 4e-6, 0.5, -2.0 + 1e-7])
    bounds, diff = np.array([0, 2, 3, 4]), np.empty(4)
    got = max_relative_error_groups(y_new, y_other, bounds, np.array([1e-6, 1e-6, 0.0]), 1e-8, diff)
    assert got == pytest.approx(1e-7 / 1e-8, rel=1e-9)  # group 2: |err| / abs_tol
    same = max_relative_error_groups(y_new, y_other, bounds, np.full(3, 1e-6), 1e-8, diff)
    assert same == max_relative_error(y_new, y_other, bounds, 1e-6, 1e-8, diff) < got


@jit
def _decay(t, y, args, ydot):
    ydot[0] = -y[0]
    ydot[1] = -y[1] * y[1]


@jit
def _count_and_pin(y, args):
    """Counts its calls and pins y[1] to 1 (a projection, as the quaternion normalization)."""
    args[0][0] += 1.0
    y[1] = 1.0
    return 0


@pytest.mark.parametrize("compiled", [pytest.param(True, marks=needs_jit), False])
def test_relative_off_and_trial_projection(compiled):
    """``relative_off`` all False is the default bit for bit, all True tightens the steps
    (more work); ``project_trials`` applies post_step to both trial solutions of every step
    (2 calls per trial step, besides once per macro step), so the projected component has
    no error and every accepted sub-step is projected."""
    base = run_kepler(RKF45, 1e-6, compiled=compiled)
    same = run_kepler(RKF45, 1e-6, compiled=compiled, relative_off=np.array([False, False]))
    np.testing.assert_array_equal(base[2], same[2])
    assert base[4] == same[4]
    tight = run_kepler(RKF45, 1e-6, compiled=compiled, relative_off=np.array([True, True]))
    assert tight[4].rhs_evaluations > base[4].rhs_evaluations
    with pytest.raises(ValueError, match="relative_off must be 2 booleans"):
        run_kepler(RKF45, 1e-6, compiled=compiled, relative_off=np.array([True]))
    rhs, post = (_decay, _count_and_pin) if compiled else (_decay.py_func, _count_and_pin.py_func)
    n, y0 = 4, np.array([1.0, 1.0])
    runs = {}
    for project in (False, True):
        args = (np.zeros(1),)
        _, _, final, _, counts = propagate_adaptive(
            RKF45, rhs, None, post, y0, 0.5, n, 0, args, rel_tol=1e-9, abs_tol=1e-9,
            norm_groups=np.array([0, 1, 2]), project_trials=project, compiled=compiled, progress=False)
        trials = counts.accepted + counts.rejected
        assert args[0][0] == (2 * trials + n if project else n)
        runs[project] = (final, counts)
    # pinned trial solutions: y[1] stays 1 within each macro step, its error is 0, and y[0]
    # (exp decay, unaffected by y[1]) needs fewer steps than with y[1] decaying freely
    assert runs[True][1].rhs_evaluations < runs[False][1].rhs_evaluations
    # (global error of the propagated 4th-order solution: ~ steps x tol, measured 6.6e-8)
    np.testing.assert_allclose(runs[True][0][0], math.exp(-2.0), rtol=1e-6)
    assert runs[True][0][1] == runs[False][0][1] == 1.0


@pytest.mark.parametrize("fn", [next_step, getattr(next_step, "py_func", next_step)], ids=["compiled", "py"])
def test_next_step_is_basilisks_update_and_handles_degenerate_errors(fn):
    h, inv_p, left = 0.5, 1.0 / 5.0, 10.0
    assert fn(h, 0.0, inv_p, left) == h * 4.0  # exactly zero error: the growth clamp
    assert fn(h, 1e-300, inv_p, left) == h * 4.0
    assert fn(h, math.inf, inv_p, left) == h * 0.1
    assert fn(h, math.nan, inv_p, left) == h * 0.1
    assert fn(h, 1e12, inv_p, left) == h * 0.1  # shrink clamp
    assert fn(h, 2.0, inv_p, left) == 0.9 * h * (1.0 / 2.0) ** 0.2
    assert fn(h, 2.0, inv_p, 0.1) == 0.1  # the time left wins
    assert fn(h, 0.0, inv_p, 0.0) == 0.0


# ------------------------------------------------------------------ the estimate


def _exact(x: float) -> Fraction:
    f = Fraction(x).limit_denominator(10**6)
    assert float(f) == x
    return f


def _cubic(t, y, args, ydot):
    """y'' = 2 y^3 as a system; y = 1/(1 - t), y' = 1/(1 - t)^2 (rational: exact arithmetic)."""
    ydot[0] = y[1]
    ydot[1] = 2 * y[0] ** 3


def _cubic_exact(t):
    return np.array([1 / (1 - t), 1 / (1 - t) ** 2], dtype=object)


@pytest.mark.parametrize("tab", PAIRS, ids=lambda t: t.name)
def test_error_estimate_tracks_the_true_local_error_exact_arithmetic(tab):
    """``||y1 - y1_hat|| / ||y1 - y(t+h)||`` -> 1 as h -> 0 (the difference is the
    higher-order solution's own error, O(h) relative). Run in exact rational arithmetic
    (the step's interpreted source on Fraction arrays) so that no round-off interferes."""
    a = np.array([[_exact(v) for v in row] for row in tab.a], dtype=object)
    c = np.array([_exact(v) for v in tab.c], dtype=object)
    w = np.array([[_exact(v) for v in tab.b], [_exact(v) for v in tab.b_hat]], dtype=object)
    t0 = Fraction(1, 5)
    deviations = []
    for k in (6, 7, 8):
        h = Fraction(1, 2**k)
        out = np.empty((2, 2), dtype=object)
        rk_step.py_func(_cubic, t0, _cubic_exact(t0), h, (), a, c, w, np.empty((tab.stages + 1, 2), dtype=object), out)
        est = math.hypot(*(float(out[0, i] - out[1, i]) for i in range(2)))
        true = math.hypot(*(float(out[0, i] - _cubic_exact(t0 + h)[i]) for i in range(2)))
        deviations.append(abs(est / true - 1.0))
    # bound: 6 % at h = 1/64 (measured 5.2 % rkf45, 0.9 % rkf78), then O(h)
    assert deviations[0] < 0.06 and deviations[2] < 0.015, deviations
    assert deviations[1] < 0.6 * deviations[0] and deviations[2] < 0.6 * deviations[1], deviations


@pytest.mark.parametrize("tab, h, bound", [(RKF45, 0.0125, 0.03), (RKF78, 0.1, 0.2)], ids=["rkf45", "rkf78"])
def test_error_estimate_tracks_the_true_local_error_in_doubles(tab, h, bound):
    """The same with the compiled step in doubles on the Kepler problem, at a step whose
    true local error (1e-12 rkf45, 4e-13 rkf78) is well above round-off."""
    y0 = kepler_exact(1.0, 0.3)
    out = np.empty((2, 4))
    rk_step(kepler, 1.0, y0, h, (), tab.a_array, tab.c_array, tab.weights(), np.empty((tab.stages + 1, 4)), out)
    est = np.linalg.norm(out[0] - out[1])
    true = np.linalg.norm(out[0] - kepler_exact(1.0 + h, 0.3))
    assert abs(est / true - 1.0) < bound, est / true


# ------------------------------------------------------------------ accuracy against DOP853


def test_rkf78_at_1e_12_agrees_with_dop853():
    """One orbit, e = 0.5, 20 macro steps. Bound: each accepted step's estimated error of
    the kept solution is <= tol (|y_g| + 1) per group, and the estimate is the true local
    error to a few % (above); over N accepted steps the errors add up to at most
    N tol (|y| + 1) ~ 5e-10, and Kepler's along-track drift can amplify them by a small
    factor (the period error), so 10 N tol (max|y| + 1). DOP853 at 1e-13 is itself within
    1e-11 of the exact orbit (asserted), far inside that bound."""
    e, tol = 0.5, 1e-12
    period = 2.0 * math.pi
    _, _, final, _, counts = run_kepler(RKF78, tol, e=e, n_macro=20)
    ref = solve_ivp(lambda t, y: _kepler_np(y), (0.0, period), kepler_exact(0.0, e), method="DOP853",
                    rtol=1e-13, atol=1e-13)
    exact = kepler_exact(period, e)
    assert np.max(np.abs(ref.y[:, -1] - exact)) < 1e-11
    y_max = np.max(np.abs(ref.y))
    bound = 10.0 * counts.accepted * tol * (y_max + 1.0)
    assert np.max(np.abs(final - ref.y[:, -1])) < bound, (final - ref.y[:, -1], bound)
    assert np.max(np.abs(final - exact)) < bound
    # and the tolerance did something: rkf78 at 1e-6 is much worse
    _, _, loose, _, _ = run_kepler(RKF78, 1e-6, e=e, n_macro=20)
    assert np.max(np.abs(loose - exact)) > 30.0 * np.max(np.abs(final - exact))


def _kepler_np(y):
    r = math.hypot(y[0], y[1])
    return np.array([y[2], y[3], -y[0] / r**3, -y[1] / r**3])


@pytest.mark.parametrize("tab", PAIRS, ids=lambda t: t.name)
def test_tighter_tolerance_smaller_error_and_extrapolation_helps(tab):
    exact = kepler_exact(2.0 * math.pi, 0.5)
    errors = []
    for tol in (1e-6, 1e-8, 1e-10):
        final = run_kepler(tab, tol)[2]
        errors.append(np.max(np.abs(final - exact)))
    assert errors[0] > errors[1] > errors[2], errors
    extrapolated = run_kepler(tab, 1e-8, extrapolate=True)[2]
    assert np.max(np.abs(extrapolated - exact)) < errors[1]


# ------------------------------------------------------------------ compiled == interpreted


@needs_jit
@pytest.mark.parametrize("tab", PAIRS, ids=lambda t: t.name)
@pytest.mark.parametrize("extrapolate", [False, True])
def test_compiled_and_interpreted_adaptive_loops_agree_bit_for_bit(tab, extrapolate):
    fast = run_kepler(tab, 1e-9, n_macro=15, compiled=True, extrapolate=extrapolate)
    slow = run_kepler(tab, 1e-9, n_macro=15, compiled=False, extrapolate=extrapolate)
    for a, b in zip(fast[:3], slow[:3]):
        assert np.array_equal(a, b)
    assert fast[3:] == slow[3:] and fast[4].rejected > 0


@needs_jit
def test_progress_chunking_changes_nothing(monkeypatch):
    import dyncompare.integrator.driver as driver

    monkeypatch.setattr(driver, "PROGRESS_AFTER_S", 0.0)
    kw = dict(n_macro=1003, macro_h=0.01)
    plain = run_kepler(RKF45, 1e-9, **kw)
    chunked = propagate_adaptive(RKF45, kepler, None, no_hook, kepler_exact(0.0, 0.5), 0.01, 1003, 1, (),
                                 rel_tol=1e-9, abs_tol=1e-9, norm_groups=KEPLER_GROUPS, compiled=True, progress=True)
    for a, b in zip(plain[:3], chunked[:3]):
        assert np.array_equal(a, b)
    assert plain[4] == chunked[4]


# ------------------------------------------------------------------ hooks


SWITCH_T = np.array([0.0, 0.3, 0.55, 1.1])
SWITCH_U = np.array([1.0, -2.0, 0.5, 3.0])


@jit
def _schedule(t, times, values):
    u = values[0]
    for i in range(times.shape[0]):
        if t >= times[i]:
            u = values[i]
    return u


@jit
def _latch(t, y, args):
    held, times, values, log, posts = args
    held[0] = _schedule(t, times, values)
    n = int(log[0]) + 1
    log[0] = n
    log[n] = t


@jit
def _input_rhs(t, y, args, ydot):
    ydot[0] = args[0][0]
    ydot[1] = -y[1] * y[1]  # something nonlinear for the step control to work on


@jit
def _count_posts(y, args):
    args[4][0] += 1.0
    return 1


@pytest.mark.parametrize("compiled", [pytest.param(True, marks=needs_jit), False])
def test_pre_step_once_per_macro_step_holds_the_input_and_post_step_once(compiled):
    macro_h, n = 0.25, 8
    args = (np.zeros(1), SWITCH_T, SWITCH_U, np.zeros(n + 1), np.zeros(1))
    fns = (_input_rhs, _latch, _count_posts) if compiled else (_input_rhs.py_func, _latch.py_func,
                                                             _count_posts.py_func)
    t, states, final, total, counts = propagate_adaptive(
        RKF45, fns[0], fns[1], fns[2], np.array([0.0, 1.0]), macro_h, n, 1, args, rel_tol=1e-10, abs_tol=1e-10,
        norm_groups=np.array([0, 1, 2]), compiled=compiled, progress=False)
    starts = np.arange(n) * macro_h
    u_held = np.array([_schedule.py_func(s, SWITCH_T, SWITCH_U) for s in starts])
    np.testing.assert_allclose(states[:, 0], np.concatenate([[0.0], np.cumsum(u_held * macro_h)]), rtol=0,
                               atol=1e-14)
    assert int(args[3][0]) == n and np.array_equal(args[3][1:], starts)
    assert args[4][0] == n and total == n  # post_step once per macro step, its returns summed
    assert counts.accepted > n  # several sub-steps per macro step, one pre_step for all of them
    np.testing.assert_allclose(states[:, 1], 1.0 / (1.0 + t), rtol=1e-8)


def test_every_macro_step_starts_with_a_full_trial_step():
    """Interpreted, logging the stage times: after each pre_step, the second stage is at
    t_k + c_2 macro_h (no step size carried over), even after sub-steps."""
    macro_h, n = 0.5, 6
    events = []

    def rhs(t, y, args, ydot):
        events.append(("rhs", t))
        kepler.py_func(t, y, args, ydot)

    def pre(t, y, args):
        events.append(("pre", t))

    _, _, _, _, counts = propagate_adaptive(RKF45, rhs, pre, no_hook.py_func, kepler_exact(0.0, 0.5), macro_h, n, 0,
                                            (), rel_tol=1e-9, abs_tol=1e-9, norm_groups=KEPLER_GROUPS,
                                            compiled=False)
    assert counts.accepted > n
    pres = [i for i, ev in enumerate(events) if ev[0] == "pre"]
    assert len(pres) == n
    for k, i in enumerate(pres):
        assert events[i + 1] == ("rhs", k * macro_h) and events[i + 2] == ("rhs", k * macro_h + 0.25 * macro_h)


# ------------------------------------------------------------------ degenerate cases


def test_zero_error_grows_to_the_macro_step():
    def rhs(t, y, args, ydot):
        ydot[:] = 0.0

    _, _, final, _, counts = propagate_adaptive(RKF78, rhs, None, lambda y, a: 0, np.ones(3), 1.0, 5, 0, (),
                                                rel_tol=1e-12, abs_tol=1e-12, norm_groups=[0, 3], compiled=False)
    assert counts.accepted == 5 and counts.rejected == 0 and np.array_equal(final, np.ones(3))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_non_finite_trial_steps_are_rejected_and_shrunk():
    """A stiff decay whose explicit stage states overshoot beyond |y| > 10 for steps above
    ~0.1 s, where the derivative is not a number: the loop rejects and shrinks (0.1x), then
    completes with the right answer."""
    lam = 50.0

    def rhs(t, y, args, ydot):
        ydot[0] = math.nan if abs(y[0]) > 10.0 else -lam * y[0]

    _, _, final, _, counts = propagate_adaptive(RKF45, rhs, None, lambda y, a: 0, np.array([1.0]), 1.0, 2, 0, (),
                                                rel_tol=1e-8, abs_tol=1e-12, norm_groups=[0, 1], compiled=False)
    assert counts.rejected >= 2
    assert final[0] == pytest.approx(math.exp(-2.0 * lam), abs=1e-12)


@pytest.mark.parametrize("compiled", [pytest.param(True, marks=needs_jit), False])
def test_a_step_size_that_collapses_is_a_propagation_error_naming_engine_and_time(compiled):
    @jit
    def wall(t, y, args, ydot):  # no finite derivative beyond t = 0.7 s
        ydot[0] = math.nan if t > 0.7 else 1.0

    rhs = wall if compiled else wall.py_func
    post = no_hook if compiled else no_hook.py_func
    with pytest.raises(PropagationError, match=r"demo: adaptive step size fell to .* s \(minimum 5e-16 s\) at "
                                               r"t = 0\.7\d* s in macro step 2 \(rkf45, error ratio nan\)"):
        propagate_adaptive(RKF45, rhs, None, post, np.zeros(1), 0.5, 4, 0, (), rel_tol=1e-9, abs_tol=1e-9,
                           norm_groups=[0, 1], compiled=compiled, engine="demo")


def test_a_non_finite_state_after_post_step_is_a_propagation_error():
    def post(y, args):
        if y[0] > 1.2:
            y[0] = math.inf
        return 0

    def rhs(t, y, args, ydot):
        ydot[0] = 1.0

    with pytest.raises(PropagationError, match=r"demo: non-finite state at step 3 \(t = 1.5 s\): x = inf"):
        propagate_adaptive(RKF45, rhs, None, post, np.zeros(1), 0.5, 5, 0, (), rel_tol=1e-9, abs_tol=1e-9,
                           norm_groups=[0, 1], compiled=False, engine="demo", state_names=["x"])


# ------------------------------------------------------------------ bad input


def _call(**over):
    kw = dict(scheme="rkf45", rhs=kepler.py_func, pre_step=None, post_step=no_hook.py_func,
              y0=kepler_exact(0.0, 0.5), macro_h=0.5, n_macro=3, record_every=1, args=(), rel_tol=1e-9,
              abs_tol=1e-9, norm_groups=KEPLER_GROUPS, compiled=False)
    kw.update(over)
    return propagate_adaptive(**kw)


@pytest.mark.parametrize("over, match", [
    (dict(scheme="rk45"), r"integrator must be one of 'euler', 'rk2', 'rk4', 'rkf45', 'rkf78', got 'rk45'"),
    (dict(scheme="rk4"), r"scheme must be an embedded pair .* got 'rk4'"),
    (dict(rel_tol=0.0), r"rel_tol must be a finite number > 0, got 0.0"),
    (dict(rel_tol=-1e-9), r"rel_tol must be a finite number > 0"),
    (dict(rel_tol=math.nan), r"rel_tol must be a finite number > 0, got nan"),
    (dict(abs_tol=math.inf), r"abs_tol must be a finite number > 0, got inf"),
    (dict(abs_tol="1e-9"), r"abs_tol must be a finite number > 0"),
    (dict(n_macro=3.0), r"n_macro must be an integer >= 0, got 3.0"),
    (dict(n_macro=True), r"n_macro must be an integer >= 0, got True"),
    (dict(n_macro=-1), r"n_macro must be an integer >= 0, got -1"),
    (dict(record_every=0.5), r"record_every must be an integer >= 0"),
    (dict(macro_h=0.0), r"macro_h must be a finite number > 0 \[s\], got 0.0"),
    (dict(macro_h=math.nan), r"macro_h must be a finite number > 0 \[s\]"),
    (dict(norm_groups=[]), r"norm_groups must be increasing integer group boundaries \[0, ..., n\] .*n = 4"),
    (dict(norm_groups=[0]), r"norm_groups must be"),
    (dict(norm_groups=[0, 2, 2, 4]), r"norm_groups must be"),
    (dict(norm_groups=[0, 3]), r"norm_groups must be"),
    (dict(norm_groups=[1, 4]), r"norm_groups must be"),
    (dict(norm_groups=[0.0, 4.0]), r"norm_groups must be"),
    (dict(y0=np.zeros((2, 2))), r"y0 must be a non-empty 1-D state vector"),
])
def test_bad_input_is_a_value_error_naming_the_parameter(over, match):
    with pytest.raises(ValueError, match=match):
        _call(**over)


def test_numpy_integers_are_integers():
    _call(n_macro=np.int64(2), record_every=np.int32(1), norm_groups=np.array([0, 2, 4], dtype=np.int32))


# ------------------------------------------------------------------ the engines' kernels


def _bsm_groups(names):
    """Basilisk's BSM state vectors: hub r, v, sigma, omega (3 each), all wheel speeds in one
    vector, each panel's theta and theta_dot on their own."""
    bounds, i = [0], 0
    while i < len(names):
        n = names[i]
        if n.startswith(("r_BN_N", "v_BN_N", "sigma_BN", "omega_BN_B")):
            i += 3
        elif n.startswith("Omega_"):
            while i < len(names) and names[i].startswith("Omega_"):
                i += 1
        else:
            i += 1
        bounds.append(i)
    return np.array(bounds)


@needs_jit
@pytest.mark.parametrize("engine_name", ["bsm", "mujoco"])
def test_engine_kernels_rkf78_agree_with_fine_rk4(engine_name):
    """The wheel-and-panel spacecraft in orbit, 20 s, rkf78 (macro 0.5 s, tol 1e-11) against
    RK4 at 2 ms. Bound (relative to max(|y_i|, 1)): the adaptive accumulation as in the
    Kepler test, 10 N_accepted tol, plus RK4's own error, bounded by its difference to
    RK4 at 4 ms (measured: BSM 3e-10 against 1.2e-8, MuJoCo 2.4e-9 against 6e-8)."""
    from dyncompare.runner import build_engine
    from dyncompare.scenarios import compare_orbit_multibody as om

    case = om.cases(om.validate_parameters(n_orbits=0.004, record_dt=1.0))["extended"]
    engine = build_engine(case, engine_name)
    rhs, post, args = engine.kernels(True)
    y0 = engine.initial_state()
    post(y0, args)
    names = engine.state_names()
    groups = _bsm_groups(names) if engine_name == "bsm" else np.arange(len(names) + 1)  # MJScene: per component
    fine = propagate_fixed_step(rhs, post, y0, 0.002, 10_000, 0, args, compiled=True, progress=False)[2]
    coarse = propagate_fixed_step(rhs, post, y0, 0.004, 5_000, 0, args, compiled=True, progress=False)[2]
    tol = 1e-11
    _, _, ada, _, counts = propagate_adaptive("rkf78", rhs, None, post, y0, 0.5, 40, 0, args, rel_tol=tol,
                                              abs_tol=tol, norm_groups=groups, compiled=True, progress=False)
    scale = np.maximum(np.abs(fine), 1.0)
    bound = 10.0 * counts.accepted * tol + np.max(np.abs(coarse - fine) / scale)
    deviation = np.abs(ada - fine) / scale
    assert np.max(deviation) < bound, (names[int(np.argmax(deviation))], np.max(deviation), bound)
    assert counts.accepted >= 40
