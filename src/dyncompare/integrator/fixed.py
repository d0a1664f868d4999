"""Fixed-step propagation with any scheme of the family (RK4 by default).

A right-hand side has the signature ``rhs(t, y, args, ydot)`` and writes ``dy/dt`` into
``ydot``; an input hook ``pre_step(t, y, args)`` runs at the start of every step, before
the first stage (inputs latched there are held over the whole step, as Basilisk modules
read their input messages once at the task's start); a post-step hook
``post_step(y, args)`` may modify the completed state in place (MRP shadow switch,
quaternion normalization) and returns an int (e.g. switches made). No state is touched
between stages.
"""

from __future__ import annotations

import numpy as np

from ..jit import jit
from .clock import monotonic_ns, return_wait_ns
from .driver import ArithmeticGuard, PropagationError, no_input, non_finite_message, run_in_chunks
from .loop_cache import cached_loop
from .step import step_functions
from .tableau import RK4, ButcherTableau, scheme as _scheme


@jit(cache=False, nrt=False, nogil=True)
def _fixed_loop(step, rhs, pre_step, post_step, t0, y, h, k_start, k_stop, record_every, args, records, n_rec,
                work):
    """Steps ``k_start .. k_stop - 1`` (step ``k`` starts at ``t0 + k h``); records ``y``
    after every step whose count is a multiple of ``record_every`` (0: never) into
    ``records[n_rec:]``.

    Returns ``(status, n_recorded, post_step_total, end_ns)`` where ``status`` is -1 on
    success or the index (1-based) of the first step whose state is not finite, and
    ``end_ns`` the monotonic clock as the loop returns (:mod:`.clock`).
    """
    n = y.shape[0]
    total = 0
    for k in range(k_start, k_stop):
        t = t0 + k * h
        pre_step(t, y, args)
        step(rhs, t, y, h, args, work, work)  # in place: the solution overwrites y
        total += post_step(y, args)
        for i in range(n):
            if not np.isfinite(y[i]):
                return k + 1, n_rec, total, monotonic_ns()
        if record_every > 0 and (k + 1) % record_every == 0:
            for i in range(n):
                records[n_rec, i] = y[i]
            n_rec += 1
    return -1, n_rec, total, monotonic_ns()


def propagate_fixed_step(
    rhs,
    post_step,
    y0: np.ndarray,
    h: float,
    n_steps: int,
    record_every: int,
    args,
    *,
    compiled: bool,
    t0: float = 0.0,
    state_names: list[str] | None = None,
    engine: str = "engine",
    progress: bool | None = None,
    scheme: ButcherTableau | str = RK4,
    pre_step=None,
    timing: dict | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Propagate ``y0`` by ``n_steps`` steps of ``h`` with ``scheme`` and return the records.

    Parameters
    ----------
    rhs, post_step : callable
        Compiled kernels when ``compiled`` is true, plain Python callables otherwise.
    y0 : ndarray, shape (n,)
        Initial state (not modified).
    h : float
        Step [s].
    n_steps : int
        Number of steps.
    record_every : int
        Record the state every this many steps, plus the initial state; 0 records only
        the final state (the benchmark mode).
    args : object
        Engine data handed to ``rhs``, ``pre_step`` and ``post_step``.
    compiled : bool
        Run the compiled loop (numba) or the same source interpreted.
    t0 : float
        Initial time [s].
    state_names : list of str, optional
        Names of the state components, for the error message.
    engine : str
        Engine name, for the error message and the progress bar.
    progress : bool, optional
        Show a tqdm progress bar when the propagation is estimated to take longer than
        :data:`~dyncompare.integrator.driver.PROGRESS_AFTER_S`; default: only when
        standard error is a terminal.
    scheme : ButcherTableau or str
        The scheme (default RK4, bit-identical to the former hand-written RK4); an
        embedded pair propagates its ``b`` solution.
    pre_step : callable, optional
        ``pre_step(t, y, args)`` at the start of every step (compiled when ``compiled``);
        default: nothing.
    timing : dict, optional
        Receives ``return_wait_s``: the time [s] this thread waited, after the compiled
        loop returned, before it ran Python again (the GIL, held by another thread;
        :mod:`.clock`), summed over the loop's calls. A caller timing the propagation
        subtracts it.

    Returns
    -------
    times : ndarray, shape (m,)
        Record times [s].
    states : ndarray, shape (m, n)
        Recorded states.
    final : ndarray, shape (n,)
        State after the last step (recorded or not).
    post_step_total : int
        Sum of what ``post_step`` returned (e.g. MRP shadow switches).

    Raises
    ------
    PropagationError
        At the first step whose state is not finite, naming the engine, the step, the
        time and the state component.
    """
    tab = _scheme(scheme)
    y = np.array(y0, dtype=np.float64, copy=True)
    n_rec = n_steps // record_every + 1 if record_every > 0 else 0
    records = np.empty((max(n_rec, 1), y.size))
    work = np.empty((tab.stages + 1, y.size))
    step = step_functions(tab, tab.weights()[:1], compiled, in_place=True)  # b: the propagated solution
    guard = None
    cached = None
    if compiled:
        loop = _fixed_loop
        pre = no_input if pre_step is None else pre_step
        cached = cached_loop(_fixed_loop, tab, tab.weights()[:1], True, rhs, pre, post_step)
    else:
        loop = _fixed_loop.py_func
        pre = no_input.py_func if pre_step is None else pre_step
        guard = ArithmeticGuard(rhs, post_step)
        rhs, post_step = guard.rhs, guard.post_step
    got = 0
    if record_every > 0:
        records[0] = y
        got = 1
    state = {"got": got, "total": 0, "wait_ns": 0}

    def run(k_start: int, k_stop: int) -> int:
        rest = (t0, y, h, k_start, k_stop, record_every, args, records, state["got"], work)
        status, state["got"], done, end_ns = (cached(*rest) if cached is not None
                                              else loop(step, rhs, pre, post_step, *rest))
        state["wait_ns"] += return_wait_ns(end_ns)
        state["total"] += done
        return status

    status = run_in_chunks(run, n_steps, compiled=compiled, progress=progress, engine=engine)
    got, total = state["got"], state["total"]
    if timing is not None:
        timing["return_wait_s"] = state["wait_ns"] * 1e-9
    if status >= 0:
        raise PropagationError(non_finite_message(engine, status, t0 + status * h, y, state_names,
                                                  guard.cause() if guard else ""))
    if record_every > 0:
        times = t0 + np.arange(got) * (record_every * h)
        return times, records[:got].copy(), y, int(total)
    return np.array([t0 + n_steps * h]), y[None, :].copy(), y, int(total)
