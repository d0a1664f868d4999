"""Adaptive propagation with an embedded pair, Basilisk's semantics.

This reproduces ``svIntegratorAdaptiveRungeKutta::integrate`` (the integrator family of
Basilisk's series), one call per macro step (the task period ``macro_h``):

1. ``pre_step(t_k, y, args)`` once (inputs latched for the whole macro step);
2. the first trial step is the full ``macro_h`` (the step size is not carried across
   macro steps); while ``t < t_k + macro_h``: one step of ``h`` gives the propagated
   solution ``y1`` (weights ``b``: the **lower** order, 4th for RKF45, 7th for RKF78) and
   the embedded one ``y1_hat``; the error of group ``g`` (a slice of the state, one per
   Basilisk state vector or per component) is ``||y1_g - y1_hat_g||_2``, its tolerance
   ``||y1_g||_2 rel_tol_g + abs_tol`` -- the norm of the *new propagated* state, as Basilisk
   takes the norm of the state it would keep (``rel_tol_g`` is ``rel_tol``, or 0 for a
   group flagged ``relative_off``: Basilisk's state-specific ``relTol``, which MJScene
   zeroes for qpos and qvel when the scene has a free body); ``err = max_g error_g / tolerance_g``;
3. accepted when ``err <= 1`` (``t += h``, ``y = y1``); in either case
   ``h = 0.9 h (1 / err)^(1/p)`` (``p`` = ``error_order``: 5 or 8), clamped to
   ``[0.1 h, 4 h]`` and then to the time left in the macro step;
4. ``post_step(y, args)`` once, after the macro step (Basilisk's post-integration hook
   runs once per task step); with ``project_trials`` also on both trial solutions of
   every step, before the error test (MJScene's ``MJQPosStateData::propagateState``
   renormalizes the quaternions of every state it propagates, trial solutions included).

``extrapolate=True`` propagates the higher-order solution instead (local extrapolation);
the tolerance then uses its norm.

Arithmetic as Basilisk: both solutions are ``y + (sum_j w_j k_j) h`` (:mod:`.step`), the
error is the difference of the two rounded solutions, and a group's squared norm is
summed in the order of Eigen 3.4's vectorized reduction with SSE2 packets of two doubles
(``MatrixXd::norm``; for groups of up to 3 entries that is left to right). A group of one
entry uses ``|x|`` (Basilisk's per-component error control; equal to ``sqrt(x*x)`` unless
``x*x`` under- or overflows).

Where Basilisk has no defined behaviour this module decides: an error estimate that is
not a number (nan anywhere) rejects the step and shrinks it 10x (Basilisk's
``std::max`` would silently skip a nan group and its step size would become nan); an
error of exactly 0 grows the step by the 4x clamp (as Basilisk's ``pow(1/0, 1/p)`` =
inf does); a rejected step below ``1e-15 macro_h`` (or too small to advance the time)
raises :class:`PropagationError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..jit import jit
from .clock import monotonic_ns, return_wait_ns
from .driver import (
    ArithmeticGuard,
    PropagationError,
    check_count,
    check_norm_groups,
    check_positive,
    no_input,
    non_finite_message,
    run_in_chunks,
)
from .loop_cache import cached_loop
from .step import step_functions
from .tableau import ButcherTableau, scheme as _scheme

#: a rejected trial step below this fraction of the macro step ends the propagation
MIN_STEP_FRACTION = 1.0e-15

#: Basilisk's safetyFactorForNextStepSize, maximumFactorIncrease..., minimumFactorDecrease...
SAFETY, MAX_GROWTH, MAX_SHRINK = 0.9, 4.0, 0.1


@dataclass(frozen=True)
class StepCounts:
    """Work done by an adaptive propagation.

    Attributes
    ----------
    rhs_evaluations : int
        Right-hand-side evaluations (stages x trial steps).
    accepted : int
        Accepted steps.
    rejected : int
        Rejected trial steps.
    """

    rhs_evaluations: int
    accepted: int
    rejected: int


@jit(nrt=False)
def squared_norm(x, lo, hi):
    """``sum(x[lo:hi] ** 2)`` in the order of Eigen 3.4's vectorized ``squaredNorm`` of a
    dynamic-size vector with packets of two doubles (SSE2): two packet accumulators
    over blocks of four, then a packet remainder, the horizontal sum, the scalar tail."""
    size = hi - lo
    if size < 2:
        return x[lo] * x[lo] if size == 1 else 0.0
    aligned = (size // 2) * 2
    aligned2 = (size // 4) * 4
    r0a = x[lo] * x[lo]
    r0b = x[lo + 1] * x[lo + 1]
    if aligned > 2:
        r1a = x[lo + 2] * x[lo + 2]
        r1b = x[lo + 3] * x[lo + 3]
        i = lo + 4
        while i < lo + aligned2:
            r0a = r0a + x[i] * x[i]
            r0b = r0b + x[i + 1] * x[i + 1]
            r1a = r1a + x[i + 2] * x[i + 2]
            r1b = r1b + x[i + 3] * x[i + 3]
            i += 4
        r0a = r0a + r1a
        r0b = r0b + r1b
        if aligned > aligned2:
            j = lo + aligned2
            r0a = r0a + x[j] * x[j]
            r0b = r0b + x[j + 1] * x[j + 1]
    res = r0a + r0b
    for i in range(lo + aligned, hi):
        res = res + x[i] * x[i]
    return res


@jit(nrt=False)
def max_relative_error_groups(y_new, y_other, bounds, rel_tols, abs_tol, diff):
    """``max_g ||(y_new - y_other)_g|| / (||y_new_g|| rel_tols[g] + abs_tol)``; nan if any
    group's ratio is nan.

    Parameters
    ----------
    y_new : ndarray, shape (n,)
        The solution that would be propagated.
    y_other : ndarray, shape (n,)
        The embedded solution.
    bounds : ndarray of int64, shape (G + 1,)
        Group ``g`` is ``[bounds[g], bounds[g + 1])``.
    rel_tols : ndarray, shape (G,)
        Relative tolerance of each group (>= 0; Basilisk's state-specific ``relTol``).
    abs_tol : float
        Absolute tolerance (> 0).
    diff : ndarray, shape (n,)
        Scratch, left holding ``y_new - y_other``.
    """
    n = y_new.shape[0]
    for i in range(n):
        diff[i] = y_new[i] - y_other[i]
    worst = 0.0
    for g in range(bounds.shape[0] - 1):
        lo = bounds[g]
        hi = bounds[g + 1]
        if hi - lo == 1:
            e = abs(diff[lo])
            s = abs(y_new[lo])
        else:
            e = math.sqrt(squared_norm(diff, lo, hi))
            s = math.sqrt(squared_norm(y_new, lo, hi))
        ratio = e / (s * rel_tols[g] + abs_tol)
        if ratio != ratio:
            return ratio
        if worst < ratio:
            worst = ratio
    return worst


def max_relative_error(y_new, y_other, bounds, rel_tol, abs_tol, diff):
    """:func:`max_relative_error_groups` with the same relative tolerance ``rel_tol`` (a
    float) for every group."""
    rel_tols = np.full(np.asarray(bounds).shape[0] - 1, float(rel_tol))
    return max_relative_error_groups(y_new, y_other, bounds, rel_tols, abs_tol, diff)


@jit(nrt=False)
def next_step(h, err, inv_p, time_left):
    """Basilisk's step-size update after a trial step of ``h`` with error ratio ``err``."""
    if err == 0.0:
        h_new = h * MAX_GROWTH  # 0.9 h (1/0)^(1/p) = inf, clamped
    elif np.isfinite(err):
        h_new = SAFETY * h * (1.0 / err) ** inv_p
        if h * MAX_GROWTH < h_new:
            h_new = h * MAX_GROWTH
        if h_new < h * MAX_SHRINK:
            h_new = h * MAX_SHRINK
    else:
        h_new = h * MAX_SHRINK
    if time_left < h_new:
        h_new = time_left
    return h_new


@jit(cache=False, nrt=False, nogil=True)
def _adaptive_loop(step, rhs, pre_step, post_step, s, p, t0, y, macro_h, k_start, k_stop, record_every, args,
                   rel_tols, abs_tol, bounds, h_min, records, n_rec, work, sol, diff, counts, fail,
                   project):
    """Macro steps ``k_start .. k_stop - 1`` (macro step ``k`` starts at ``t0 + k macro_h``).

    Records ``y`` after every macro step whose count is a multiple of ``record_every``
    (0: never) into ``records[n_rec:]``; adds to ``counts`` = (rhs evaluations,
    accepted, rejected). Returns ``(status, kind, n_recorded, post_step_total, end_ns)``:
    ``status`` -1 on success, else the 1-based failed macro step; ``kind`` 0 for a
    non-finite state, 1 for a step size that fell below ``h_min`` (then ``fail`` holds
    the time, the error ratio and the step size). ``project``: apply ``post_step`` to both
    trial solutions of every step, before the error test (its return value is not counted).
    ``end_ns``: the monotonic clock as the loop returns (:mod:`.clock`).
    """
    n = y.shape[0]
    inv_p = 1.0 / p
    total = 0
    for k in range(k_start, k_stop):
        t_start = t0 + k * macro_h
        pre_step(t_start, y, args)
        t_end = t_start + macro_h
        t = t_start
        h = macro_h
        while t < t_end:
            step(rhs, t, y, h, args, work, sol)
            counts[0] += s
            if project:
                post_step(sol[0], args)
                post_step(sol[1], args)
            err = max_relative_error_groups(sol[0], sol[1], bounds, rel_tols, abs_tol, diff)
            accepted = err <= 1.0
            if accepted:
                t += h
                for i in range(n):
                    y[i] = sol[0, i]
                counts[1] += 1
            else:
                counts[2] += 1
            h_new = next_step(h, err, inv_p, t_end - t)
            if not accepted and (h_new < h_min or t + h_new == t):
                fail[0] = t
                fail[1] = err
                fail[2] = h_new
                return k + 1, 1, n_rec, total, monotonic_ns()
            h = h_new
        total += post_step(y, args)
        for i in range(n):
            if not np.isfinite(y[i]):
                return k + 1, 0, n_rec, total, monotonic_ns()
        if record_every > 0 and (k + 1) % record_every == 0:
            for i in range(n):
                records[n_rec, i] = y[i]
            n_rec += 1
    return -1, 0, n_rec, total, monotonic_ns()


def propagate_adaptive(
    scheme: ButcherTableau | str,
    rhs,
    pre_step,
    post_step,
    y0: np.ndarray,
    macro_h: float,
    n_macro: int,
    record_every: int,
    args,
    *,
    rel_tol: float,
    abs_tol: float,
    norm_groups,
    relative_off=None,
    project_trials: bool = False,
    extrapolate: bool = False,
    compiled: bool,
    t0: float = 0.0,
    state_names: list[str] | None = None,
    engine: str = "engine",
    progress: bool | None = None,
    timing: dict | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, StepCounts]:
    """Propagate ``y0`` by ``n_macro`` adaptive macro steps of ``macro_h`` (module docstring).

    Parameters
    ----------
    scheme : ButcherTableau or str
        An embedded pair (``"rkf45"``, ``"rkf78"``).
    rhs, pre_step, post_step : callable
        ``rhs(t, y, args, ydot)``; ``pre_step(t, y, args)`` at the start of each macro
        step (None: nothing); ``post_step(y, args) -> int`` after each macro step.
        Compiled kernels when ``compiled``, plain Python callables otherwise.
    y0 : ndarray, shape (n,)
        Initial state (not modified).
    macro_h : float
        Macro step (task period) [s], > 0.
    n_macro : int
        Number of macro steps, >= 0.
    record_every : int
        Record every this many macro steps, plus the initial state; 0: only the final
        state.
    args : object
        Engine data handed to the three kernels.
    rel_tol, abs_tol : float
        Tolerances, finite and > 0 (``abs_tol`` in the units of each group).
    norm_groups : array of int, shape (G + 1,)
        Group boundaries ``0 = b_0 < b_1 < ... < b_G = n``; group ``g`` is
        ``y[b_g:b_{g+1}]`` (BSM: one group per registered state vector; MJScene: one per
        component).
    relative_off : array of bool, shape (G,), optional
        Groups whose tolerance is ``abs_tol`` alone (relative tolerance 0), as MJScene
        sets for its qpos and qvel states when the scene has a free body; default none.
    project_trials : bool
        Apply ``post_step`` to both trial solutions of every step, before the error test
        and so also to every accepted sub-step (MJScene's qpos ``propagateState``
        renormalizes the quaternions of every state it propagates); default False.
    extrapolate : bool
        Propagate the higher-order solution (local extrapolation) instead of the lower.
    compiled : bool
        Run the compiled loop (numba) or the same source interpreted.
    t0 : float
        Initial time [s].
    state_names : list of str, optional
        Names of the state components, for error messages.
    engine : str
        Engine name, for error messages and the progress bar.
    progress : bool, optional
        As :func:`~dyncompare.integrator.propagate_fixed_step` (counted in macro steps).
    timing : dict, optional
        As :func:`~dyncompare.integrator.propagate_fixed_step`: receives ``return_wait_s``.

    Returns
    -------
    times : ndarray, shape (m,)
        Record times [s] (``t0 + k macro_h``).
    states : ndarray, shape (m, n)
        Recorded states.
    final : ndarray, shape (n,)
        State after the last macro step.
    post_step_total : int
        Sum of what ``post_step`` returned.
    counts : StepCounts
        Right-hand-side evaluations, accepted and rejected steps.

    Raises
    ------
    ValueError
        Bad arguments (naming the parameter), before any work.
    PropagationError
        A non-finite state after a macro step, or a step size that fell below
        ``1e-15 macro_h``; the message names the engine, the macro step and the time.
    """
    tab = _scheme(scheme)
    if not tab.adaptive:
        raise ValueError(f"scheme must be an embedded pair (rkf45, rkf78) for adaptive steps, got {tab.name!r}")
    macro_h = check_positive("macro_h", macro_h, "s")
    n_macro = check_count("n_macro", n_macro)
    record_every = check_count("record_every", record_every)
    rel_tol = check_positive("rel_tol", rel_tol)
    abs_tol = check_positive("abs_tol", abs_tol)
    t0 = float(t0)
    if not math.isfinite(t0):
        raise ValueError(f"t0 must be finite [s], got {t0!r}")
    y = np.array(y0, dtype=np.float64, copy=True)
    if y.ndim != 1 or y.size == 0:
        raise ValueError(f"y0 must be a non-empty 1-D state vector, got shape {y.shape}")
    bounds = check_norm_groups(norm_groups, y.size)
    rel_tols = np.full(bounds.size - 1, rel_tol)
    if relative_off is not None:
        off = np.asarray(relative_off)
        if off.dtype != np.bool_ or off.shape != rel_tols.shape:
            raise ValueError(f"relative_off must be {rel_tols.size} booleans (one per norm group), got {relative_off!r}")
        rel_tols[off] = 0.0

    n_rec = n_macro // record_every + 1 if record_every > 0 else 0
    records = np.empty((max(n_rec, 1), y.size))
    work = np.empty((tab.stages + 1, y.size))
    sol = np.empty((2, y.size))
    diff = np.empty(y.size)
    counts = np.zeros(3, dtype=np.int64)
    fail = np.zeros(3)
    step = step_functions(tab, tab.weights(bool(extrapolate)), compiled)
    p = float(tab.error_order)
    h_min = MIN_STEP_FRACTION * macro_h
    guard = None
    cached = None
    if compiled:
        loop = _adaptive_loop
        pre = no_input if pre_step is None else pre_step
        cached = cached_loop(_adaptive_loop, tab, tab.weights(bool(extrapolate)), False, rhs, pre, post_step)
    else:
        loop = _adaptive_loop.py_func
        pre = no_input.py_func if pre_step is None else pre_step
        guard = ArithmeticGuard(rhs, post_step)
        rhs, post_step = guard.rhs, guard.post_step
    state = {"got": 0, "total": 0, "kind": 0, "wait_ns": 0}
    if record_every > 0:
        records[0] = y
        state["got"] = 1

    def run(k_start: int, k_stop: int) -> int:
        rest = (tab.stages, p, t0, y, macro_h, k_start, k_stop, record_every, args, rel_tols, abs_tol, bounds, h_min,
                records, state["got"], work, sol, diff, counts, fail, bool(project_trials))
        status, state["kind"], state["got"], done, end_ns = (cached(*rest) if cached is not None
                                                             else loop(step, rhs, pre, post_step, *rest))
        state["wait_ns"] += return_wait_ns(end_ns)
        state["total"] += done
        return status

    status = run_in_chunks(run, n_macro, compiled=compiled, progress=progress, engine=engine)
    got, total = state["got"], state["total"]
    if timing is not None:
        timing["return_wait_s"] = state["wait_ns"] * 1e-9
    if status >= 0:
        cause = guard.cause() if guard else ""
        if state["kind"] == 1:
            raise PropagationError(
                f"{engine}: adaptive step size fell to {fail[2]:.3g} s (minimum {h_min:.3g} s) at t = {fail[0]:.9g} s "
                f"in macro step {status} ({tab.name}, error ratio {float(fail[1])!r}){cause}"
            )
        raise PropagationError(non_finite_message(engine, status, t0 + status * macro_h, y, state_names, cause))
    step_counts = StepCounts(int(counts[0]), int(counts[1]), int(counts[2]))
    if record_every > 0:
        times = t0 + np.arange(got) * (record_every * macro_h)
        return times, records[:got].copy(), y, int(total), step_counts
    return np.array([t0 + n_macro * macro_h]), y[None, :].copy(), y, int(total), step_counts
