"""One explicit Runge-Kutta step driven by a Butcher tableau, Basilisk's arithmetic.

The arithmetic is ``svIntegratorRungeKutta::propagateStateWithKVectors`` (:ref:`RK4
arithmetic <equations-rk4>`): for a stage ``i`` (or a solution with weights ``w``) the increment is
``(((k_j1 a_ij1 + k_j2 a_ij2) + k_j3 a_ij3) + ...)``, summed left to right over the
**nonzero** coefficients only (an exact zero is skipped, not multiplied: ``0 * k + x``
is not ``x`` when ``k`` is inf/nan or ``x`` is -0.0), and only then multiplied by ``h``
and added to the state: ``y_i = y + increment * h``. A stage with no nonzero
coefficient is evaluated at ``y`` itself, a node ``c_i = 0`` at ``t`` itself.

Two forms of that one step, bit-identical (tests assert it for every scheme):

* :func:`rk_step` reads ``a``, ``c`` and the weight rows as arrays at run time: the
  reference, written once for every scheme, compilable and runnable as plain Python
  (``rk_step.py_func``; the interpreted path of the loops uses it);
* :func:`specialised_step` generates, from the same tableau, the step with its nonzero
  coefficients as constants and its sums unrolled (the shape of the former hand-written
  RK4, of which it is, for RK4, the same operations), and compiles it: the compiled loops
  use it. It exists for speed only: the run-time loops over coefficients cost more than
  10 % of a step on a cheap right-hand side (the multibody BSM kernel), the generated one
  nothing measurable.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..jit import jit


@jit(cache=False, nrt=False)
def rk_step(rhs, t, y, h, args, a, c, weights, work, out):
    """One explicit Runge-Kutta step of ``h`` from ``(t, y)``: stages and solutions.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y, args, ydot)`` writes ``dy/dt`` into ``ydot``.
    t : float
        Time at the start of the step [s].
    y : ndarray, shape (n,)
        State at ``t`` (read only, unless ``out[0]`` is a view of it).
    h : float
        Step [s].
    args : object
        Passed unchanged to ``rhs``.
    a : ndarray, shape (s, s)
        Stage matrix, strictly lower triangular.
    c : ndarray, shape (s,)
        Nodes.
    weights : ndarray, shape (m, s)
        One row of weights per solution wanted (``b``; or ``b`` and ``b_hat``).
    work : ndarray, shape (s + 1, n)
        Scratch: the stage derivatives ``k_0 .. k_{s-1}`` (left there for the caller)
        and the stage state.
    out : ndarray, shape (m, n)
        The solutions ``y + (sum_j w_rj k_j) h``, one row per weight row. With
        ``m == 1``, ``out[0]`` may be ``y`` itself (the state advanced in place);
        with ``m >= 2`` no row may be ``y``.
    """
    s = c.shape[0]
    n = y.shape[0]
    ys = work[s]
    for st in range(s):
        ci = c[st]
        ti = t if ci == 0.0 else t + ci * h
        first = True
        for j in range(st):
            aj = a[st, j]
            if aj != 0.0:
                if first:
                    for i in range(n):
                        ys[i] = work[j, i] * aj
                    first = False
                else:
                    for i in range(n):
                        ys[i] = ys[i] + work[j, i] * aj
        if first:  # no nonzero coefficient: the stage state is y itself
            rhs(ti, y, args, work[st])
        else:
            for i in range(n):
                ys[i] = y[i] + ys[i] * h
            rhs(ti, ys, args, work[st])
    for r in range(weights.shape[0]):
        first = True
        for j in range(s):
            wj = weights[r, j]
            if wj != 0.0:
                if first:
                    for i in range(n):
                        ys[i] = work[j, i] * wj
                    first = False
                else:
                    for i in range(n):
                        ys[i] = ys[i] + work[j, i] * wj
        for i in range(n):
            out[r, i] = y[i] + ys[i] * h


# ------------------------------------------------------------------ generated form


def _literal(x: float) -> str:
    """A float as source text that reads back as the same double."""
    if not math.isfinite(x):
        raise ValueError(f"tableau coefficients must be finite, got {x!r}")
    return f"({x!r})" if x < 0.0 else repr(x)


def _sum(terms: list[tuple[int, float]]) -> str:
    """``((k_j0[i] * w0) + k_j1[i] * w1) + ...``: left to right, as :func:`rk_step`."""
    expr = f"k{terms[0][0]}[i] * {_literal(terms[0][1])}"
    for j, w in terms[1:]:
        expr = f"({expr}) + k{j}[i] * {_literal(w)}"
    return f"({expr})"


def step_source(a: np.ndarray, c: np.ndarray, weights: np.ndarray, name: str = "step", in_place: bool = False) -> str:
    """Python source of the step of tableau ``(a, c)`` producing the solutions ``weights``.

    The generated function has the signature ``name(rhs, t, y, h, args, work, out)``
    (``work`` and ``out`` as in :func:`rk_step`) and performs the same floating-point
    operations as :func:`rk_step` with these arrays. With ``in_place`` (one weight row
    only) the solution overwrites ``y`` and ``out`` is not used (a view of ``y`` passed
    as ``out`` would cost a reference count per step).
    """
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    weights = np.asarray(weights, dtype=float)
    s = c.shape[0]
    if in_place and weights.shape[0] != 1:
        raise ValueError(f"an in-place step produces one solution, got {weights.shape[0]} weight rows")
    lines = [f"def {name}(rhs, t, y, h, args, work, out):", "    n = y.shape[0]"]
    lines += [f"    k{j} = work[{j}]" for j in range(s)]
    lines.append(f"    ys = work[{s}]")
    lines += ["    o0 = y"] if in_place else [f"    o{r} = out[{r}]" for r in range(weights.shape[0])]
    for st in range(s):
        ti = "t" if c[st] == 0.0 else f"t + {_literal(float(c[st]))} * h"
        terms = [(j, float(a[st, j])) for j in range(st) if a[st, j] != 0.0]
        if not terms:
            lines.append(f"    rhs({ti}, y, args, k{st})")
            continue
        lines += ["    for i in range(n):", f"        ys[i] = y[i] + {_sum(terms)} * h", f"    rhs({ti}, ys, args, k{st})"]
    lines.append("    for i in range(n):")
    for r in range(weights.shape[0]):
        terms = [(j, float(weights[r, j])) for j in range(s) if weights[r, j] != 0.0]
        if not terms:
            raise ValueError(f"weight row {r} has no nonzero coefficient")
        lines.append(f"        o{r}[i] = y[i] + {_sum(terms)} * h")
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=None)
def _compile(source: str, name: str):
    namespace: dict = {}
    exec(compile(source, f"<dyncompare.integrator step {name}>", "exec"), namespace)  # noqa: S102 - our own text
    py = namespace[name]
    # exec'd code has no file for numba's disk cache: compiled once per process
    return jit(py, cache=False, nrt=False)


def specialised_step(a: np.ndarray, c: np.ndarray, weights: np.ndarray, name: str = "step", in_place: bool = False):
    """The compiled step generated by :func:`step_source` (cached per tableau and weights).

    Returns a function ``step(rhs, t, y, h, args, work, out)``, a numba dispatcher when
    numba is enabled (``.py_func`` is the generated Python).
    """
    a = np.ascontiguousarray(a, dtype=float)
    c = np.ascontiguousarray(c, dtype=float)
    weights = np.ascontiguousarray(weights, dtype=float)
    return _specialised(a.tobytes(), a.shape, c.tobytes(), weights.tobytes(), weights.shape, name, in_place)


@lru_cache(maxsize=None)
def _specialised(a: bytes, a_shape: tuple, c: bytes, weights: bytes, w_shape: tuple, name: str, in_place: bool):
    """:func:`specialised_step` keyed by the coefficients' bytes: the source is generated once
    per tableau and process, not at every propagation (0.1 ms, the cost of a short run)."""
    ident = "".join(ch if ch.isalnum() else "_" for ch in name) or "step"
    arrays = (np.frombuffer(a).reshape(a_shape), np.frombuffer(c), np.frombuffer(weights).reshape(w_shape))
    return _compile(step_source(*arrays, ident, in_place), ident)


def step_functions(tableau, weights: np.ndarray, compiled: bool, in_place: bool = False):
    """The step ``step(rhs, t, y, h, args, work, out)`` the loops call.

    ``compiled``: the generated, compiled :func:`specialised_step`; otherwise the
    reference :func:`rk_step` (interpreted) with the tableau's arrays bound. With
    ``in_place`` the (single) solution overwrites ``y`` and ``out`` is ignored.
    """
    a, c = tableau.a_array, tableau.c_array
    if compiled:
        return specialised_step(a, c, weights, tableau.name or "step", in_place)
    reference = rk_step.py_func

    if in_place:
        def step(rhs, t, y, h, args, work, out):
            reference(rhs, t, y, h, args, a, c, weights, work, y.reshape((1, y.shape[0])))
    else:
        def step(rhs, t, y, h, args, work, out):
            reference(rhs, t, y, h, args, a, c, weights, work, out)

    return step
