"""The tableau-driven step: bit identity with the former RK4 on the engines' kernels, the
generated and the reference form agree for every scheme, zero coefficients are skipped,
convergence orders, the pre_step input hook."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from dyncompare.integrator import (
    EULER, RK2, RK4, RKF45, RKF78, SCHEMES, ButcherTableau, propagate_fixed_step, rk4_step, rk_step,
    specialised_step,
)
from dyncompare.jit import JIT_ENABLED, jit

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")


# ------------------------------------------------------------------ the oracle
# Today's (before the tableau-driven step) rk4_step, verbatim: the reference the new step
# must reproduce bit for bit.
_B1, _B2, _B3, _B4 = 1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0


@jit(cache=False)
def old_rk4_step(rhs, post_step, t, y, h, args, work):
    n = y.shape[0]
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    ys = work[4]
    rhs(t, y, args, k1)
    for i in range(n):
        ys[i] = y[i] + (k1[i] * 0.5) * h
    rhs(t + 0.5 * h, ys, args, k2)
    for i in range(n):
        ys[i] = y[i] + (k2[i] * 0.5) * h
    rhs(t + 0.5 * h, ys, args, k3)
    for i in range(n):
        ys[i] = y[i] + (k3[i] * 1.0) * h
    rhs(t + h, ys, args, k4)
    for i in range(n):
        y[i] = y[i] + (((k1[i] * _B1 + k2[i] * _B2) + k3[i] * _B3) + k4[i] * _B4) * h
    return post_step(y, args)


# ------------------------------------------------------------------ the engines' kernels


def _scheduled(case):
    """The case with wheel and hinge torques that switch inside steps (the input latch runs)."""
    import dataclasses

    from dyncompare.case.inputs import Inputs

    n_w, n_p = len(case.spacecraft.wheels), len(case.spacecraft.panels)
    inputs = Inputs.build(n_w, n_p, wheel_torque={"t": [0.0, 0.33], "values": [[0.01] * n_w, [-0.02] * n_w]},
                          hinge_torque={"t": [0.0, 0.51], "values": [[0.0] * n_p, [0.5] * n_p]})
    return dataclasses.replace(case, inputs=inputs)


def _engines():
    from dyncompare.runner import build_engine
    from dyncompare.scenarios import compare_orbit_multibody as om
    from dyncompare.scenarios import compare_rw_panels as rw

    def orbit(regime):
        return om.cases(om.validate_parameters(n_orbits=0.001, record_dt=1.0))[regime]

    def free():
        return rw.cases(rw.validate_parameters(tf=1.0))["main"]

    return {
        "bsm-orbit-extended": lambda: build_engine(orbit("extended"), "bsm"),
        "bsm-orbit-compact": lambda: build_engine(orbit("compact"), "bsm"),
        "bsm-rwpanels": lambda: build_engine(free(), "bsm"),
        "bsm-rwpanels-scheduled": lambda: build_engine(_scheduled(free()), "bsm"),
        "mujoco-orbit-extended": lambda: build_engine(orbit("extended"), "mujoco"),
        "mujoco-rwpanels": lambda: build_engine(free(), "mujoco"),
        "mujoco-rwpanels-scheduled": lambda: build_engine(_scheduled(free()), "mujoco"),
    }


ENGINES = _engines()


def _random_states(engine, rng, count):
    """``count`` states near the engine's initial state (relative noise 1e-3, plus an
    absolute 1e-3 so zero entries move) and steps log-uniform in [1e-3, 1] s (plus 0)."""
    rhs, post, args = engine.kernels(True)
    y0 = engine.initial_state()
    post(y0, args)
    for k in range(count):
        y = y0 * (1.0 + 1e-3 * rng.standard_normal(y0.size)) + 1e-3 * rng.standard_normal(y0.size)
        h = 0.0 if k == 0 else float(10.0 ** rng.uniform(-3.0, 0.0))
        yield y, h, float(rng.uniform(0.0, 100.0))


@needs_jit
@pytest.mark.parametrize("name", list(ENGINES))
def test_rk4_is_bit_identical_to_the_former_step_on_the_engine_kernels(name):
    engine = ENGINES[name]()
    rhs, post, args = engine.kernels(True)
    rng = np.random.default_rng(20240611)
    n = engine.initial_state().size
    work_old, work_new = np.empty((5, n)), np.empty((5, n))
    a, c, w = RK4.a_array, RK4.c_array, RK4.weights()
    pre = engine.pre_step_kernel(True)
    for y, h, t in _random_states(engine, rng, 60):
        if pre is not None:
            pre(t, y, args)
        y_old, y_new, y_ref = y.copy(), y.copy(), y.copy()
        r_old = old_rk4_step(rhs, post, t, y_old, h, args, work_old)
        r_new = rk4_step(rhs, post, t, y_new, h, args, work_new)  # the generated step
        rk_step(rhs, t, y_ref, h, args, a, c, w, np.empty((5, n)), y_ref.reshape(1, n))  # the reference
        post(y_ref, args)
        assert np.array_equal(y_old, y_new) and r_old == r_new, (h, t)
        assert np.array_equal(y_old, y_ref), (h, t)
        assert np.array_equal(work_old[:4], work_new[:4])  # the same stage derivatives too


@needs_jit
@pytest.mark.parametrize("name", list(ENGINES))
def test_propagate_fixed_step_is_bit_identical_to_the_former_loop(name):
    """300 steps with records, default scheme (and the engine's input latch when its inputs
    are scheduled, called before the former step), against the former step."""
    engine = ENGINES[name]()
    rhs, post, args = engine.kernels(True)
    y0 = engine.initial_state()
    post(y0, args)
    pre = engine.pre_step_kernel(True)
    h = 0.01  # switches of the scheduled inputs fall inside steps
    t, states, final, total = propagate_fixed_step(rhs, post, y0, h, 300, 7, args, compiled=True, progress=False,
                                                   pre_step=pre)
    y = y0.copy()
    work = np.empty((5, y.size))
    expected, switches = [y.copy()], 0
    for k in range(300):
        if pre is not None:
            pre(k * h, y, args)
        switches += old_rk4_step(rhs, post, k * h, y, h, args, work)
        if (k + 1) % 7 == 0:
            expected.append(y.copy())
    assert np.array_equal(states, np.array(expected))
    assert np.array_equal(final, y) and total == switches


@pytest.mark.parametrize("name", ["bsm-orbit-extended", "mujoco-orbit-extended"])
def test_reference_path_step_is_bit_identical_to_the_former_step(name):
    """Interpreted: ``rk_step.py_func`` with the engines' Python kernels."""
    engine = ENGINES[name]()
    rhs, post, args = engine.kernels(False)
    assert engine.pre_step_kernel(False) is None
    rng = np.random.default_rng(7)
    n = engine.initial_state().size
    for y, h, t in _random_states(engine, rng, 8):
        y_old, y_new = y.copy(), y.copy()
        old_rk4_step.py_func(rhs, post, t, y_old, h, args, np.empty((5, n)))
        rk_step.py_func(rhs, t, y_new, h, args, RK4.a_array, RK4.c_array, RK4.weights(), np.empty((5, n)),
                        y_new.reshape(1, n))
        post(y_new, args)
        assert np.array_equal(y_old, y_new), (h, t)


# ------------------------------------------------------------------ generated == reference


@jit
def _pendulum_forced(t, y, args, ydot):
    """A nonlinear, non-autonomous test system (forced damped pendulum + a coupled decay)."""
    ydot[0] = y[1]
    ydot[1] = -math.sin(y[0]) - 0.1 * y[1] + 0.5 * math.cos(0.7 * t)
    ydot[2] = -y[2] + y[0] * y[1]


def _pairs():
    for tab in SCHEMES.values():
        yield pytest.param(tab, tab.weights(), id=f"{tab.name}")
        if tab.adaptive:
            yield pytest.param(tab, tab.weights(extrapolate=True), id=f"{tab.name}-extrapolate")


@pytest.mark.parametrize("tab, weights", list(_pairs()))
def test_generated_step_equals_the_reference_step_for_every_scheme(tab, weights):
    gen = specialised_step(tab.a_array, tab.c_array, weights, tab.name)
    rng = np.random.default_rng(3)
    s, n, m = tab.stages, 3, weights.shape[0]
    for _ in range(30):
        y = rng.uniform(-1.0, 1.0, n)
        t, h = float(rng.uniform(0, 10)), float(10.0 ** rng.uniform(-3, 0))
        out_ref, out_gen, out_py = np.empty((m, n)), np.empty((m, n)), np.empty((m, n))
        w_ref, w_gen = np.empty((s + 1, n)), np.empty((s + 1, n))
        rk_step(_pendulum_forced, t, y, h, (), tab.a_array, tab.c_array, weights, w_ref, out_ref)
        gen(_pendulum_forced, t, y, h, (), w_gen, out_gen)
        rk_step.py_func(_pendulum_forced.py_func, t, y, h, (), tab.a_array, tab.c_array, weights,
                        np.empty((s + 1, n)), out_py)
        assert np.array_equal(out_ref, out_gen) and np.array_equal(out_ref, out_py)
        assert np.array_equal(w_ref[:s], w_gen[:s])


@needs_jit
@pytest.mark.parametrize("tab", [RKF78, RKF45, RK2], ids=lambda t: t.name)
def test_generated_step_equals_the_reference_on_the_bsm_kernel(tab):
    engine = ENGINES["bsm-orbit-extended"]()
    rhs, post, args = engine.kernels(True)
    weights = tab.weights()
    gen = specialised_step(tab.a_array, tab.c_array, weights, tab.name)
    rng = np.random.default_rng(11)
    n, m = engine.initial_state().size, weights.shape[0]
    for y, h, t in _random_states(engine, rng, 20):
        out_ref, out_gen = np.empty((m, n)), np.empty((m, n))
        rk_step(rhs, t, y, h, args, tab.a_array, tab.c_array, weights, np.empty((tab.stages + 1, n)), out_ref)
        gen(rhs, t, y, h, args, np.empty((tab.stages + 1, n)), out_gen)
        assert np.array_equal(out_ref, out_gen)


# ------------------------------------------------------------------ zero coefficients


def _last_stage_nan(tab):
    """A rhs that returns nan exactly at the last stage of ``tab`` (node c_last, detected
    by the time), 1 otherwise; y' = 1 -> y(h) = h for every consistent scheme."""
    c_last = tab.c[-1]

    def rhs(t, y, args, ydot):
        ydot[0] = math.nan if t == args[0] + c_last * args[1] else 1.0

    return rhs


def test_a_zero_weight_is_skipped_not_multiplied():
    """RKF45's 4th-order weights have b_6 = 0 and no stage reads k_6: a nan k_6 must not
    reach the propagated solution (0 * nan would), only the 5th-order one."""
    assert RKF45.b[5] == 0.0 and RKF45.b_hat[5] != 0.0 and RKF45.c[5] not in RKF45.c[:5]
    t0, h = 2.0, 0.5
    rhs = _last_stage_nan(RKF45)
    out = np.empty((2, 1))
    rk_step.py_func(rhs, t0, np.array([1.0]), h, (t0, h), RKF45.a_array, RKF45.c_array, RKF45.weights(),
                    np.empty((7, 1)), out)
    assert out[0, 0] == pytest.approx(1.5, abs=1e-15) and math.isnan(out[1, 0])
    gen = specialised_step(RKF45.a_array, RKF45.c_array, RKF45.weights(), "rkf45").py_func
    out2 = np.empty((2, 1))
    gen(rhs, t0, np.array([1.0]), h, (t0, h), np.empty((7, 1)), out2)
    assert out2[0, 0] == out[0, 0] and math.isnan(out2[1, 0])


def test_a_stage_without_coefficients_sees_y_itself_including_negative_zero():
    """y + (0 * k) h would turn -0.0 into +0.0; the first stage must see y unchanged."""
    seen = []

    def rhs(t, y, args, ydot):
        seen.append((t, math.copysign(1.0, y[0])))
        ydot[0] = 0.0

    rk_step.py_func(rhs, -0.0, np.array([-0.0]), 0.25, (), RK4.a_array, RK4.c_array, RK4.weights(),
                    np.empty((5, 1)), np.empty((1, 1)))
    assert seen[0] == (-0.0, -1.0) and math.copysign(1.0, seen[0][0]) == -1.0  # t itself, too


# ------------------------------------------------------------------ convergence orders


@jit
def _kepler(t, y, args, ydot):
    """Planar two-body problem, mu = 1: a nonlinear system with an exact solution."""
    r2 = y[0] * y[0] + y[1] * y[1]
    f = -1.0 / (r2 * math.sqrt(r2))
    ydot[0] = y[2]
    ydot[1] = y[3]
    ydot[2] = f * y[0]
    ydot[3] = f * y[1]


def _kepler_exact(t, e=0.5):
    E = t
    for _ in range(60):
        E -= (E - e * math.sin(E) - t) / (1.0 - e * math.cos(E))
    dE = 1.0 / (1.0 - e * math.cos(E))
    b = math.sqrt(1.0 - e * e)
    return np.array([math.cos(E) - e, b * math.sin(E), -math.sin(E) * dE, b * math.cos(E) * dE])


@jit
def _decay(t, y, args, ydot):
    ydot[0] = -y[0]  # linear: y = exp(-t)


@jit
def _no_hook(y, args):
    return 0


def _fitted_order(tab, rhs, exact, T, steps):
    errors = []
    for n in steps:
        _, _, y, _ = propagate_fixed_step(rhs, _no_hook, exact(0.0), T / n, n, 0, (), compiled=JIT_ENABLED,
                                          scheme=tab, progress=False)
        errors.append(np.max(np.abs(y - exact(T))))
    errors = np.array(errors)
    assert np.all(errors > 1e-12), errors  # above round-off, or the fit means nothing
    return -np.polyfit(np.log(np.asarray(steps, float)), np.log(errors), 1)[0], errors


PROBLEMS = {
    "kepler": (_kepler, _kepler_exact, 1.5),  # e = 0.5, from periapsis: nonlinear
    "decay": (_decay, lambda t: np.array([math.exp(-t)]), 2.0),  # linear
}


@pytest.mark.parametrize("tab, steps", [(EULER, [200, 400, 800, 1600]), (RK2, [40, 80, 160, 320]),
                                        (RK4, [16, 32, 64, 128])], ids=["euler", "rk2", "rk4"])
@pytest.mark.parametrize("problem", list(PROBLEMS))
def test_fixed_schemes_converge_at_their_order(tab, steps, problem):
    """Global error at the end against the exact solution; fitted slope within 0.2."""
    slope, errors = _fitted_order(tab, *PROBLEMS[problem], steps)
    assert abs(slope - tab.order) < 0.2, (slope, errors)


def _exact_fraction(x: float) -> Fraction:
    f = Fraction(x).limit_denominator(10**6)
    assert float(f) == x
    return f


def _cubic(t, y, args, ydot):
    """y'' = 2 y^3 as a system; y = 1/(1 - t), y' = 1/(1 - t)^2: nonlinear, rational."""
    ydot[0] = y[1]
    ydot[1] = 2 * y[0] ** 3


def _cubic_exact(t):
    return np.array([1 / (1 - t), 1 / (1 - t) ** 2], dtype=object)


def _rational(t, y, args, ydot):
    """y' = -2 t y / (1 + t^2); y = 1/(1 + t^2): linear, non-autonomous, rational."""
    ydot[0] = -2 * t * y[0] / (1 + t * t)


def _rational_exact(t):
    return np.array([1 / (1 + t * t)], dtype=object)


EXACT_PROBLEMS = {"nonlinear": (_cubic, _cubic_exact, 2), "linear": (_rational, _rational_exact, 1)}


def _solutions():
    for tab in SCHEMES.values():
        yield pytest.param(tab, "b", tab.order, id=f"{tab.name}-b")
        if tab.adaptive:
            yield pytest.param(tab, "b_hat", tab.error_order, id=f"{tab.name}-b_hat")


@pytest.mark.parametrize("problem", list(EXACT_PROBLEMS))
@pytest.mark.parametrize("tab, which, order", list(_solutions()))
def test_every_solution_has_its_local_order_numerically(tab, which, order, problem):
    """One step from the exact solution, h = 1/64 ... 1/256: the local error falls as
    h^(order+1). Orders 7 and 8 are out of reach of doubles (the error meets round-off),
    so the step's interpreted source runs on Fraction arrays with the coefficients' exact
    rationals: no round-off at all; slope within 0.15 (measured within 0.1)."""
    rhs, exact, n = EXACT_PROBLEMS[problem]
    a = np.array([[_exact_fraction(v) for v in row] for row in tab.a], dtype=object)
    c = np.array([_exact_fraction(v) for v in tab.c], dtype=object)
    w = np.array([[_exact_fraction(v) for v in (tab.b if which == "b" else tab.b_hat)]], dtype=object)
    t0 = Fraction(1, 5)
    hs = [Fraction(1, 2**k) for k in (6, 7, 8)]
    errors = []
    for h in hs:
        out = np.empty((1, n), dtype=object)
        rk_step.py_func(rhs, t0, exact(t0), h, (), a, c, w, np.empty((tab.stages + 1, n), dtype=object), out)
        errors.append(float(max(abs(out[0, i] - exact(t0 + h)[i]) for i in range(n))))
    slope = np.polyfit(np.log([float(h) for h in hs]), np.log(errors), 1)[0]
    assert abs(slope - (order + 1)) < 0.15, (slope, errors)


@pytest.mark.parametrize("name, which, steps", [("rkf45", "b", [16, 32, 64, 128]),
                                                ("rkf45", "b_hat", [16, 32, 64, 128])],
                         ids=["rkf45-b", "rkf45-b_hat"])
def test_fehlberg45_solutions_converge_globally_in_doubles(name, which, steps):
    tab = SCHEMES[name]
    fixed = ButcherTableau(c=tab.c, a=tab.a, b=tab.b if which == "b" else tab.b_hat, order=1)
    order = tab.order if which == "b" else tab.error_order
    slope, errors = _fitted_order(fixed, *PROBLEMS["kepler"], steps)
    assert abs(slope - order) < 0.2, (slope, errors)


# ------------------------------------------------------------------ compiled == interpreted


@needs_jit
@pytest.mark.parametrize("tab", list(SCHEMES.values()), ids=lambda t: t.name)
def test_compiled_and_interpreted_fixed_loops_agree_bit_for_bit(tab):
    y0 = np.array([0.3, -0.2, 0.1])
    fast = propagate_fixed_step(_pendulum_forced, _no_hook, y0, 0.05, 97, 5, (), compiled=True, scheme=tab,
                                progress=False)
    slow = propagate_fixed_step(_pendulum_forced.py_func, _no_hook.py_func, y0, 0.05, 97, 5, (), compiled=False,
                                scheme=tab, progress=False)
    for a, b in zip(fast, slow):
        assert np.array_equal(a, b)


# ------------------------------------------------------------------ the input hook

SWITCH_T = np.array([0.0, 0.3, 0.55, 1.1])  # [s]; 0.3, 0.55 and 1.1 fall inside steps of 0.25 s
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
    """pre_step: the input of the schedule at the step's start, held; log the call."""
    held, times, values, log = args
    held[0] = _schedule(t, times, values)
    n = int(log[0]) + 1
    log[0] = n
    log[n] = t


@jit
def _held_input(t, y, args, ydot):
    ydot[0] = args[0][0]


@jit
def _live_input(t, y, args, ydot):
    ydot[0] = _schedule(t, args[1], args[2])


def _hold_args(n_steps):
    return (np.zeros(1), SWITCH_T, SWITCH_U, np.zeros(n_steps + 1))


@pytest.mark.parametrize("tab", [RK4, RK2, EULER], ids=lambda t: t.name)
@pytest.mark.parametrize("compiled", [pytest.param(True, marks=needs_jit), False])
def test_pre_step_latches_the_input_for_the_whole_step(tab, compiled):
    h, n = 0.25, 8
    args = _hold_args(n)
    kw = dict(compiled=compiled, scheme=tab, progress=False, t0=0.0)
    if compiled:
        out = propagate_fixed_step(_held_input, _no_hook, np.zeros(1), h, n, 1, args, pre_step=_latch, **kw)
    else:
        out = propagate_fixed_step(_held_input.py_func, _no_hook.py_func, np.zeros(1), h, n, 1, args,
                                   pre_step=_latch.py_func, **kw)
    starts = np.arange(n) * h
    u_held = np.array([_schedule.py_func(t, SWITCH_T, SWITCH_U) for t in starts])
    exact = np.concatenate([[0.0], np.cumsum(u_held * h)])
    # the held input is constant over each step: every consistent scheme integrates it
    # exactly, up to the rounding of sum(b) = 1 (a few ulp)
    np.testing.assert_allclose(out[1][:, 0], exact, rtol=0, atol=1e-14)
    assert int(args[3][0]) == n and np.array_equal(args[3][1:], starts)  # once per step, at its start
    # control: reading the schedule at the stage times instead integrates something else
    live = propagate_fixed_step(_live_input.py_func, _no_hook.py_func, np.zeros(1), h, n, 0, args, compiled=False,
                                scheme=tab, progress=False)
    if tab is not EULER:  # Euler only samples the start of the step: live = held for it
        assert abs(live[2][0] - exact[-1]) > 0.05


def test_default_pre_step_changes_nothing():
    y0 = np.array([0.3, -0.2, 0.1])
    plain = propagate_fixed_step(_pendulum_forced.py_func, _no_hook.py_func, y0, 0.05, 20, 1, (), compiled=False)
    calls = []
    hooked = propagate_fixed_step(_pendulum_forced.py_func, _no_hook.py_func, y0, 0.05, 20, 1, (), compiled=False,
                                  pre_step=lambda t, y, a: calls.append(t))
    assert np.array_equal(plain[1], hooked[1]) and len(calls) == 20
