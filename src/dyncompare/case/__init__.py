"""The case: the unit of the library.

A :class:`Case` holds everything one propagation needs (spacecraft description, gravity,
initial state, inputs, time grid, integrator), validated once when it is built. Engines
are built from a case and nothing else; :func:`dyncompare.runner.run_case` runs one.
"""

from .case import ENGINE_NAMES, Budget, Case, PointMassGravity, as_gravity
from .cost import Cost, Mode, estimate, modes
from .grid import MAX_STEPS, TimeGrid, step_count, steps_per, tick_step
from .inputs import Inputs, Schedule, schedule
from .state import InitialState, hub_origin_state

__all__ = [
    "ENGINE_NAMES", "Budget", "Case", "PointMassGravity", "as_gravity", "Cost", "Mode", "estimate", "modes",
    "MAX_STEPS", "TimeGrid", "step_count", "steps_per", "tick_step", "Inputs", "Schedule", "schedule",
    "InitialState", "hub_origin_state",
]
