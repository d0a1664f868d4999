"""The shared RK4: tableau, order of accuracy, hook, failure reporting, both paths."""

import math

import numpy as np
import pytest

from dyncompare.integrator import RK4, PropagationError, propagate_fixed_step
from dyncompare.jit import jit


def test_tableau_is_consistent():
    assert sum(RK4.b) == pytest.approx(1.0, abs=2e-16)
    for c, row in zip(RK4.c, RK4.a):
        assert sum(row) == pytest.approx(c)
    assert RK4.order == 4


@jit
def _oscillator(t, y, args, ydot):
    ydot[0] = y[1]
    ydot[1] = -args[0][0] * y[0]


@jit
def _no_hook(y, args):
    return 0


def _py_oscillator(t, y, args, ydot):
    ydot[0] = y[1]
    ydot[1] = -args[0][0] * y[0]


def _error(h, compiled=True):
    w2 = np.array([1.0])
    n = int(round(10.0 / h))
    if compiled:
        _, _, y, _ = propagate_fixed_step(_oscillator, _no_hook, np.array([1.0, 0.0]), h, n, 0, (w2,), compiled=True)
    else:
        _, _, y, _ = propagate_fixed_step(_py_oscillator, lambda y, a: 0, np.array([1.0, 0.0]), h, n, 0, (w2,), compiled=False)
    return abs(y[0] - math.cos(10.0))


def test_fourth_order_convergence():
    errors = [_error(h) for h in (0.1, 0.05, 0.025, 0.0125)]
    ratios = [a / b for a, b in zip(errors, errors[1:])]
    # halving dt divides the error by 2^4 = 16 (asymptotically)
    for r in ratios:
        assert 14.0 < r < 18.0, ratios


def test_compiled_and_interpreted_loops_are_identical():
    assert _error(0.1, compiled=True) == _error(0.1, compiled=False)


def test_exact_for_cubic_polynomial():
    # RK4 integrates y' = 3 t^2 ... via autonomous form y=(t, x): x' = 3 t^2 exactly
    def rhs(t, y, args, ydot):
        ydot[0] = 1.0
        ydot[1] = 3.0 * y[0] ** 2

    _, _, y, _ = propagate_fixed_step(rhs, lambda y, a: 0, np.array([0.0, 0.0]), 0.5, 4, 0, None, compiled=False)
    assert y[1] == pytest.approx(8.0, abs=1e-14)


def test_records_and_hook_count():
    calls = []

    def hook(y, args):
        calls.append(1)
        return 1

    def rhs(t, y, args, ydot):
        ydot[:] = 1.0

    t, states, final, total = propagate_fixed_step(rhs, hook, np.zeros(2), 0.5, 10, 4, None, compiled=False)
    np.testing.assert_allclose(t, [0.0, 2.0, 4.0])
    np.testing.assert_allclose(states[:, 0], t)
    assert final[0] == pytest.approx(5.0)
    assert total == 10 and len(calls) == 10


def test_non_finite_state_stops_loudly():
    def rhs(t, y, args, ydot):
        ydot[0] = 1.0
        ydot[1] = 1.0 / (3.0 - y[0]) if y[0] < 2.9 else float("nan")

    with pytest.raises(PropagationError, match=r"demo: non-finite state at step \d+ \(t = .* s\): x\[1\]"):
        propagate_fixed_step(rhs, lambda y, a: 0, np.zeros(2), 0.1, 100, 0, None, compiled=False,
                             state_names=["x[0]", "x[1]"], engine="demo")


def test_progress_chunking_changes_nothing(monkeypatch):
    """The chunked loop behind the progress bar gives the same records, bit for bit."""
    import dyncompare.integrator.driver as driver

    monkeypatch.setattr(driver, "PROGRESS_AFTER_S", 0.0)  # force the bar on
    y0 = np.array([1.0, 0.0])
    plain = propagate_fixed_step(_oscillator, _no_hook, y0, 0.01, 5003, 7, (np.array([1.0]),), compiled=True,
                                 progress=False)
    chunked = propagate_fixed_step(_oscillator, _no_hook, y0, 0.01, 5003, 7, (np.array([1.0]),), compiled=True,
                                   progress=True)
    for a, b in zip(plain[:3], chunked[:3]):
        assert np.array_equal(a, b)
