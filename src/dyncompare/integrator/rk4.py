"""The classic RK4 by its former names (kept for existing imports).

The step is generated from the tableau :data:`~dyncompare.integrator.tableau.RK4`
(:func:`~dyncompare.integrator.step.specialised_step`); :func:`rk4_step` is that step
followed by the post-step hook, bit-identical to the former hand-written RK4.
"""

from __future__ import annotations

from ..jit import jit
from .driver import PROGRESS_AFTER_S, PropagationError
from .fixed import propagate_fixed_step
from .step import specialised_step
from .tableau import RK4, ButcherTableau

__all__ = ["RK4", "ButcherTableau", "PropagationError", "rk4_step", "propagate_fixed_step", "PROGRESS_AFTER_S"]

_RK4 = specialised_step(RK4.a_array, RK4.c_array, RK4.weights(), "rk4", in_place=True)


@jit(cache=False, nrt=False)
def rk4_step(rhs, post_step, t, y, h, args, work):
    """Advance ``y`` in place by one RK4 step of ``h`` seconds from time ``t``.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y, args, ydot)``.
    post_step : callable
        ``post_step(y, args) -> int`` applied once after the step.
    t : float
        Time at the start of the step [s].
    y : ndarray, shape (n,)
        State, overwritten with the state at ``t + h``.
    h : float
        Step [s].
    args : object
        Passed unchanged to ``rhs`` and ``post_step`` (a tuple of arrays when compiled).
    work : ndarray, shape (5, n)
        Scratch: k1, k2, k3, k4 and the stage state.

    Returns
    -------
    int
        What ``post_step`` returned.

    Notes
    -----
    Compiled kernels only (it calls the compiled generated step); the interpreted
    reference is :func:`~dyncompare.integrator.step.rk_step` ``.py_func`` with
    ``RK4``'s arrays.
    """
    _RK4(rhs, t, y, h, args, work, work)
    return post_step(y, args)
