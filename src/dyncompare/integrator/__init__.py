"""The shared integrator family: both engines are stepped by this code and nothing else.

Schemes are data (:mod:`.tableau`: ``euler``, ``rk2``, ``rk4``, ``rkf45``, ``rkf78``), one
step implementation reads them (:mod:`.step`), and two loops drive it: fixed steps
(:func:`propagate_fixed_step`) and Basilisk's adaptive macro steps
(:func:`propagate_adaptive`).
"""

from .adaptive import StepCounts, propagate_adaptive
from .driver import PropagationError, no_input
from .fixed import propagate_fixed_step
from .rk4 import rk4_step
from .step import rk_step, specialised_step, step_source
from .tableau import EULER, RK2, RK4, RKF45, RKF78, SCHEMES, ButcherTableau, scheme

__all__ = [
    "RK4", "ButcherTableau", "PropagationError", "rk4_step", "propagate_fixed_step",
    "EULER", "RK2", "RKF45", "RKF78", "SCHEMES", "scheme", "rk_step", "specialised_step", "step_source", "no_input",
    "propagate_adaptive", "StepCounts",
]
