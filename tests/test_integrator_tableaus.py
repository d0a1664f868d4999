"""The integrator family as data: exact coefficients, Basilisk's numbers, order conditions.

The order conditions are checked in exact rational arithmetic: every coefficient is
first shown to be the correctly rounded double of a small rational, then the conditions
``b . Psi(t) = 1 / gamma(t)`` are evaluated for every rooted tree ``t`` up to the
scheme's order (generated here; 200 trees up to order 8), and shown to FAIL for at least
one tree of the next order (so each stated order is exact, not a lower bound).
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache

import numpy as np
import pytest

from dyncompare.integrator import EULER, RK2, RK4, RKF45, RKF78, SCHEMES, ButcherTableau, scheme

ALL = [EULER, RK2, RK4, RKF45, RKF78]

# ------------------------------------------------------------------ exact rationals


def exact(x: float) -> Fraction:
    """The rational with denominator <= 10^6 whose correctly rounded double is ``x``.

    Unique: two distinct such rationals differ by >= 1e-12 * |...|, the rounding by
    <= 2^-53 |x|.
    """
    f = Fraction(x).limit_denominator(10**6)
    assert float(f) == x, (x, f)
    return f


def rational_tableau(t: ButcherTableau):
    a = [[exact(v) for v in row] for row in t.a]
    c = [exact(v) for v in t.c]
    b = [exact(v) for v in t.b]
    b_hat = [exact(v) for v in t.b_hat] if t.b_hat is not None else None
    return a, c, b, b_hat


@pytest.mark.parametrize("tab", ALL, ids=lambda t: t.name)
def test_every_coefficient_is_the_rounded_double_of_a_small_rational(tab):
    a, c, b, b_hat = rational_tableau(tab)  # asserts inside
    assert len(a) == len(c) == len(b) == tab.stages


# Basilisk 2.x svIntegratorRKF45.cpp / svIntegratorRKF78.cpp, transcribed as rationals
# (Basilisk's bStarArray -> our b, its bArray -> our b_hat). Independent of tableau.py's
# text: a typo in either shows up here.
BASILISK_RKF45 = {
    "a": {(1, 0): "1/4", (2, 0): "3/32", (2, 1): "9/32", (3, 0): "1932/2197", (3, 1): "-7200/2197",
          (3, 2): "7296/2197", (4, 0): "439/216", (4, 1): "-8", (4, 2): "3680/513", (4, 3): "-845/4104",
          (5, 0): "-8/27", (5, 1): "2", (5, 2): "-3544/2565", (5, 3): "1859/4104", (5, 4): "-11/40"},
    "c": ["0", "1/4", "3/8", "12/13", "1", "1/2"],
    "bStar": {0: "25/216", 2: "1408/2565", 3: "2197/4104", 4: "-1/5"},
    "b": {0: "16/135", 2: "6656/12825", 3: "28561/56430", 4: "-9/50", 5: "2/55"},
}
BASILISK_RKF78 = {
    "a": {(1, 0): "2/27", (2, 0): "1/36", (2, 1): "1/12", (3, 0): "1/24", (3, 2): "1/8", (4, 0): "5/12",
          (4, 2): "-25/16", (4, 3): "25/16", (5, 0): "1/20", (5, 3): "1/4", (5, 4): "1/5", (6, 0): "-25/108",
          (6, 3): "125/108", (6, 4): "-65/27", (6, 5): "125/54", (7, 0): "31/300", (7, 4): "61/225",
          (7, 5): "-2/9", (7, 6): "13/900", (8, 0): "2", (8, 3): "-53/6", (8, 4): "704/45", (8, 5): "-107/9",
          (8, 6): "67/90", (8, 7): "3", (9, 0): "-91/108", (9, 3): "23/108", (9, 4): "-976/135",
          (9, 5): "311/54", (9, 6): "-19/60", (9, 7): "17/6", (9, 8): "-1/12", (10, 0): "2383/4100",
          (10, 3): "-341/164", (10, 4): "4496/1025", (10, 5): "-301/82", (10, 6): "2133/4100",
          (10, 7): "45/82", (10, 8): "45/164", (10, 9): "18/41", (11, 0): "3/205", (11, 5): "-6/41",
          (11, 6): "-3/205", (11, 7): "-3/41", (11, 8): "3/41", (11, 9): "6/41", (12, 0): "-1777/4100",
          (12, 3): "-341/164", (12, 4): "4496/1025", (12, 5): "-289/82", (12, 6): "2193/4100",
          (12, 7): "51/82", (12, 8): "33/164", (12, 9): "12/41", (12, 11): "1"},
    "c": ["0", "2/27", "1/9", "1/6", "5/12", "1/2", "5/6", "1/6", "2/3", "1/3", "1", "0", "1"],
    "bStar": {0: "41/840", 5: "34/105", 6: "9/35", 7: "9/35", 8: "9/280", 9: "9/280", 10: "41/840"},
    "b": {5: "34/105", 6: "9/35", 7: "9/35", 8: "9/280", 9: "9/280", 11: "41/840", 12: "41/840"},
}


@pytest.mark.parametrize("tab, ref", [(RKF45, BASILISK_RKF45), (RKF78, BASILISK_RKF78)], ids=["rkf45", "rkf78"])
def test_fehlberg_pairs_are_basilisks_numbers(tab, ref):
    s = tab.stages
    a = np.zeros((s, s))
    for (i, j), v in ref["a"].items():
        a[i, j] = float(Fraction(v))
    assert np.array_equal(tab.a_array, a)
    assert tab.c == tuple(float(Fraction(v)) for v in ref["c"])
    b_star = [float(Fraction(ref["bStar"].get(j, "0"))) for j in range(s)]
    b = [float(Fraction(ref["b"].get(j, "0"))) for j in range(s)]
    assert list(tab.b) == b_star  # the propagated (lower-order) solution = Basilisk's bStarArray
    assert list(tab.b_hat) == b  # the error-estimate (higher-order) solution = Basilisk's bArray


def test_heun_and_rk4_are_basilisks_numbers():
    assert RK2.c == (0.0, 1.0) and RK2.a_array[1, 0] == 1.0 and RK2.b == (0.5, 0.5)
    assert RK4.b == (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0) and RK4.c == (0.0, 0.5, 0.5, 1.0)


@pytest.mark.parametrize("tab", ALL, ids=lambda t: t.name)
def test_row_sums_of_a_are_c_exactly(tab):
    a, c, _, _ = rational_tableau(tab)
    for i in range(tab.stages):
        assert sum(a[i]) == c[i], i
        assert all(v == 0 for v in a[i][i:]), "strictly lower triangular"


# ------------------------------------------------------------------ rooted trees


@lru_cache(maxsize=None)
def trees(order: int) -> tuple:
    """All rooted trees with ``order`` nodes; a tree is the sorted tuple of its subtrees."""
    if order == 1:
        return ((),)
    return tuple(sorted(set(forests(order - 1)), key=repr))


@lru_cache(maxsize=None)
def forests(total: int) -> tuple:
    """All multisets of trees with ``total`` nodes in all, each as a sorted tuple."""
    if total == 0:
        return ((),)
    out = set()
    for first in range(1, total + 1):
        for t in trees(first):
            for rest in forests(total - first):
                out.add(tuple(sorted((t,) + rest, key=repr)))
    return tuple(out)


def size(t) -> int:
    return 1 + sum(size(u) for u in t)


def density(t) -> int:
    g = size(t)
    for u in t:
        g *= density(u)
    return g


def psi(t, a):
    """The stage vector of tree ``t``: ones for a leaf, prod_k (A psi(t_k)) otherwise."""
    s = len(a)
    v = [Fraction(1)] * s
    for u in t:
        w = psi(u, a)
        au = [sum(a[i][j] * w[j] for j in range(s)) for i in range(s)]
        v = [v[i] * au[i] for i in range(s)]
    return v


def failed_conditions(b, a, order):
    """Trees of exactly ``order`` nodes whose condition ``b . psi = 1/gamma`` fails."""
    bad = []
    for t in trees(order):
        phi = sum(bi * pi for bi, pi in zip(b, psi(t, a)))
        if phi != Fraction(1, density(t)):
            bad.append(t)
    return bad


def test_tree_counts_are_the_known_sequence():
    # OEIS A000081: the number of order conditions of each order
    assert [len(trees(n)) for n in range(1, 9)] == [1, 1, 2, 4, 9, 20, 48, 115]
    assert sum(len(trees(n)) for n in range(1, 9)) == 200


def _solutions():
    for tab in ALL:
        yield pytest.param(tab, "b", tab.order, id=f"{tab.name}-b")
        if tab.adaptive:
            yield pytest.param(tab, "b_hat", tab.error_order, id=f"{tab.name}-b_hat")


@pytest.mark.parametrize("tab, which, order", list(_solutions()))
def test_order_conditions_hold_up_to_the_order_and_fail_beyond(tab, which, order):
    a, _, b, b_hat = rational_tableau(tab)
    weights = b if which == "b" else b_hat
    for q in range(1, order + 1):
        assert failed_conditions(weights, a, q) == [], f"{tab.name} {which}: order-{q} conditions fail"
    assert failed_conditions(weights, a, order + 1), f"{tab.name} {which} is of order > {order}"


def _written_out_conditions(a, b, c):
    """The order conditions up to order 5, written out (independent of the tree code)."""
    s = len(b)

    def A(v):
        return [sum(a[i][j] * v[j] for j in range(s)) for i in range(s)]

    def dot(u, v):
        return sum(x * y for x, y in zip(u, v))

    def mul(*vs):
        out = [Fraction(1)] * s
        for v in vs:
            out = [x * y for x, y in zip(out, v)]
        return out

    one = [Fraction(1)] * s
    c2, c3, c4 = mul(c, c), mul(c, c, c), mul(c, c, c, c)
    Ac, Ac2, Ac3 = A(c), A(c2), A(c3)
    AAc = A(Ac)
    return {
        1: [(dot(b, one), Fraction(1))],
        2: [(dot(b, c), Fraction(1, 2))],
        3: [(dot(b, c2), Fraction(1, 3)), (dot(b, Ac), Fraction(1, 6))],
        4: [(dot(b, c3), Fraction(1, 4)), (dot(b, mul(c, Ac)), Fraction(1, 8)), (dot(b, Ac2), Fraction(1, 12)),
            (dot(b, AAc), Fraction(1, 24))],
        5: [(dot(b, c4), Fraction(1, 5)), (dot(b, mul(c2, Ac)), Fraction(1, 10)),
            (dot(b, mul(c, Ac2)), Fraction(1, 15)), (dot(b, mul(c, AAc)), Fraction(1, 30)),
            (dot(b, mul(Ac, Ac)), Fraction(1, 20)), (dot(b, Ac3), Fraction(1, 20)),
            (dot(b, A(mul(c, Ac))), Fraction(1, 40)), (dot(b, A(Ac2)), Fraction(1, 60)),
            (dot(b, A(AAc)), Fraction(1, 120))],
    }


@pytest.mark.parametrize("tab, which, order", list(_solutions()))
def test_written_out_conditions_up_to_order_five(tab, which, order):
    a, c, b, b_hat = rational_tableau(tab)
    weights = b if which == "b" else b_hat
    conditions = _written_out_conditions(a, weights, c)
    for q in range(1, min(order, 5) + 1):
        for k, (lhs, rhs) in enumerate(conditions[q]):
            assert lhs == rhs, f"{tab.name} {which}: order-{q} condition #{k}: {lhs} != {rhs}"
    if order < 5:  # and the next order fails (these use c = A 1, true for every scheme here)
        assert any(lhs != rhs for lhs, rhs in conditions[order + 1])
    assert len(conditions[4]) == len(trees(4)) and len(conditions[5]) == len(trees(5))


# ------------------------------------------------------------------ registry


def test_registry_names_and_kinds():
    assert list(SCHEMES) == ["euler", "rk2", "rk4", "rkf45", "rkf78"]
    assert [SCHEMES[k].adaptive for k in SCHEMES] == [False, False, False, True, True]
    assert [SCHEMES[k].stages for k in SCHEMES] == [1, 2, 4, 6, 13]
    assert (RKF45.order, RKF45.error_order, RKF78.order, RKF78.error_order) == (4, 5, 7, 8)
    for name, tab in SCHEMES.items():
        assert scheme(name) is tab and scheme(tab) is tab and tab.name == name


@pytest.mark.parametrize("bad", ["RK4", "rk45", "", None, 4])
def test_unknown_scheme_is_a_value_error_naming_integrator(bad):
    with pytest.raises(ValueError, match=r"integrator must be one of 'euler', 'rk2', 'rk4', 'rkf45', 'rkf78', got"):
        scheme(bad)


def test_malformed_tableaus_are_refused():
    with pytest.raises(ValueError, match="strictly lower triangular"):
        ButcherTableau(c=(0.0, 1.0), a=((0.0, 1.0), (1.0, 0.0)), b=(0.5, 0.5), order=2)
    with pytest.raises(ValueError, match="b_hat and error_order"):
        ButcherTableau(c=(0.0,), a=((),), b=(1.0,), order=1, b_hat=(1.0,))
    with pytest.raises(ValueError, match="s >= 1"):
        ButcherTableau(c=(0.0, 1.0), a=((), (1.0,)), b=(1.0,), order=1)


def test_ragged_rows_are_still_accepted_and_padded():
    t = ButcherTableau(c=(0.0, 0.5), a=((), (0.5,)), b=(0.0, 1.0), order=2)
    assert t.a == ((0.0, 0.0), (0.5, 0.0))
    assert t.a_array.shape == (2, 2) and not t.a_array.flags.writeable


def test_weights_rows_follow_extrapolate():
    assert np.array_equal(RKF45.weights(), [RKF45.b, RKF45.b_hat])
    assert np.array_equal(RKF45.weights(extrapolate=True), [RKF45.b_hat, RKF45.b])
    assert np.array_equal(RK4.weights(), [RK4.b])
