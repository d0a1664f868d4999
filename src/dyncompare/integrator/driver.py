"""What the fixed and the adaptive loops share: hooks, chunked progress, failure reporting.

A compiled loop runs a range of (macro) steps and returns a status: -1 when every step
completed, otherwise the 1-based index of the first failed step. :func:`run_in_chunks`
calls it once for a short run, or in 1 % chunks under a tqdm progress bar for a long
one on a terminal; the chunking changes nothing (same steps, same times, same records).
"""

from __future__ import annotations

import math
import numbers
import sys
import time
from typing import Callable

import numpy as np

from ..jit import jit

#: a propagation expected to take longer than this shows a progress bar on a terminal [s]
PROGRESS_AFTER_S = 3.0


class PropagationError(RuntimeError):
    """A propagation produced a non-finite state (or could not find a step size)."""


@jit(nrt=False)
def no_input(t, y, args):
    """The default ``pre_step``: latches nothing."""
    return None


def _chunks(n_steps: int, first: int) -> list[tuple[int, int]]:
    bounds = [0, min(first, n_steps)]
    size = max(1, (n_steps - bounds[-1]) // 100)
    while bounds[-1] < n_steps:
        bounds.append(min(n_steps, bounds[-1] + size))
    return list(zip(bounds[:-1], bounds[1:]))


def run_in_chunks(run: Callable[[int, int], int], n_steps: int, *, compiled: bool, progress: bool | None,
                  engine: str) -> int:
    """Run steps ``0 .. n_steps - 1`` through ``run(k_start, k_stop) -> status``.

    Parameters
    ----------
    run : callable
        Runs steps ``k_start .. k_stop - 1``; returns -1 or the 1-based failed step.
    n_steps : int
        Number of (macro) steps.
    compiled : bool
        Sets the size of the first, timing chunk (200 steps compiled, 20 interpreted).
    progress : bool or None
        Show a bar when the run is estimated to take longer than
        :data:`PROGRESS_AFTER_S`; None: only when standard error is a terminal.
    engine : str
        Label of the bar.

    Returns
    -------
    int
        The status of the last chunk run (-1: all steps done).
    """
    show = progress if progress is not None else sys.stderr.isatty()
    if not show:
        return run(0, n_steps)
    status = -1
    bar = None
    start = time.perf_counter()
    for a, b in _chunks(n_steps, 200 if compiled else 20):
        status = run(a, b)
        if status >= 0:
            break
        if bar is None and a == 0 and b < n_steps:
            elapsed = time.perf_counter() - start
            if elapsed * n_steps / max(b, 1) > PROGRESS_AFTER_S:
                from tqdm import tqdm

                bar = tqdm(total=n_steps, initial=b, unit="step", desc=engine, leave=False)
            else:  # short: finish in one call
                status = run(b, n_steps)
                break
        elif bar is not None:
            bar.update(b - a)
    if bar is not None:
        bar.close()
    return status


class ArithmeticGuard:
    """Interpreted path only: Python floats raise where numpy/numba give inf/nan.

    :meth:`rhs` and :meth:`post_step` wrap the engine's kernels so that such an error is
    reported as the non-finite result it is (the derivative, or the state, filled with
    nan), and remembered for the error message.
    """

    def __init__(self, rhs, post_step):
        self._rhs = rhs
        self._post_step = post_step
        self.causes: list[str] = []

    def _note(self, exc: ArithmeticError) -> None:
        self.causes.append(f"{type(exc).__name__}: {exc}")

    def rhs(self, t, y, args, ydot):
        try:
            self._rhs(t, y, args, ydot)
        except ArithmeticError as exc:
            self._note(exc)
            ydot[:] = np.nan

    def post_step(self, y, args):
        try:
            return self._post_step(y, args)
        except ArithmeticError as exc:
            self._note(exc)
            y[:] = np.nan
            return 0

    def cause(self) -> str:
        return f" ({self.causes[0]})" if self.causes else ""


def non_finite_message(engine: str, step: int, t: float, y: np.ndarray, state_names: list[str] | None,
                       cause: str = "") -> str:
    """``"<engine>: non-finite state at step <k> (t = <t> s): <name> = <value>"``."""
    bad = np.flatnonzero(~np.isfinite(y))
    bad = int(bad[0]) if bad.size else 0
    name = state_names[bad] if state_names and bad < len(state_names) else f"component {bad}"
    return f"{engine}: non-finite state at step {step} (t = {t:.9g} s): {name} = {float(y[bad])!r}{cause}"


# ------------------------------------------------------------------------------ checks


def check_count(name: str, value, low: int = 0) -> int:
    """``value`` as an int >= ``low`` (bool and non-integral numbers refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def check_positive(name: str, value, unit: str = "") -> float:
    """``value`` (a real number, not a bool or a string) as a finite float > 0."""
    ok_type = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if ok_type else math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a finite number > 0{f' [{unit}]' if unit else ''}, got {value!r}")
    return v


def check_norm_groups(norm_groups, n: int) -> np.ndarray:
    """Group boundaries as int64 ``[0 = b_0 < b_1 < ... < b_G = n]``, G >= 1."""
    try:
        bounds = np.asarray(norm_groups)
    except Exception:  # noqa: BLE001 - anything not array-like is reported below
        bounds = np.zeros(0)
    ok = (
        bounds.ndim == 1
        and bounds.size >= 2
        and (np.issubdtype(bounds.dtype, np.integer))
        and int(bounds[0]) == 0
        and int(bounds[-1]) == n
        and bool(np.all(np.diff(bounds) > 0))
    )
    if not ok:
        raise ValueError(
            "norm_groups must be increasing integer group boundaries [0, ..., n] with at least one "
            f"non-empty group (n = {n} states), got {norm_groups!r}"
        )
    return np.ascontiguousarray(bounds, dtype=np.int64)
