"""The explicit Runge-Kutta family as data: Butcher tableaus and the registry by name.

Every coefficient is written as a fraction of integers, so the double is the correctly
rounded value of the exact rational (Python's ``int / int`` rounds correctly; Basilisk's
``1408.0 / 2565.0`` of exact doubles gives the same double).

Naming: ``b`` are the weights of the solution that is **propagated** (order
:attr:`ButcherTableau.order`), ``b_hat`` those of the embedded solution used only for the
error estimate (order :attr:`ButcherTableau.error_order`). For the two Fehlberg pairs
this is Basilisk's arrangement: its ``svIntegratorAdaptiveRungeKutta`` propagates the
state built from ``bStarArray``, which holds the *lower*-order weights (4th for RKF45,
7th for RKF78; the comment in Basilisk's header calls them the higher order, the numbers
say otherwise), and ``bArray`` (5th / 8th order) serves only the error estimate. Here
``b`` = Basilisk's ``bStarArray`` and ``b_hat`` = Basilisk's ``bArray``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


def _readonly(values) -> np.ndarray:
    arr = np.ascontiguousarray(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ButcherTableau:
    """An explicit Runge-Kutta scheme, optionally with an embedded pair.

    Attributes
    ----------
    c : tuple of float, length s
        Nodes (stage times as fractions of the step).
    a : tuple of tuple of float, s rows of length s
        Stage matrix, strictly lower triangular (rows written in full). For backward
        compatibility, row ``i`` may also be given with only its first ``i`` entries.
    b : tuple of float, length s
        Weights of the propagated solution.
    order : int
        Order of the propagated solution.
    b_hat : tuple of float, length s, optional
        Weights of the embedded solution (error estimate); None for a fixed-step scheme.
    error_order : int, optional
        Order of the embedded solution, the exponent ``p`` of the step-size control
        ``h_new = 0.9 h (1 / err)^(1/p)`` (Basilisk's ``methodLargestOrder``).
    name : str
        Registry name (``"rk4"`` ...), for messages.
    """

    c: tuple[float, ...]
    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    order: int
    b_hat: tuple[float, ...] | None = None
    error_order: int | None = None
    name: str = ""

    def __post_init__(self) -> None:
        s = len(self.c)
        if s < 1 or len(self.b) != s or len(self.a) != s:
            raise ValueError(f"tableau {self.name!r}: c, a and b must all have s >= 1 entries/rows")
        full = []
        for i, row in enumerate(self.a):
            row = tuple(float(v) for v in row)
            if len(row) < i or len(row) > s:
                raise ValueError(f"tableau {self.name!r}: row {i} of a must have between {i} and {s} entries")
            row = row + (0.0,) * (s - len(row))
            if any(v != 0.0 for v in row[i:]):
                raise ValueError(f"tableau {self.name!r}: a must be strictly lower triangular (row {i})")
            full.append(row)
        object.__setattr__(self, "a", tuple(full))
        if (self.b_hat is None) != (self.error_order is None):
            raise ValueError(f"tableau {self.name!r}: b_hat and error_order go together")
        if self.b_hat is not None and len(self.b_hat) != s:
            raise ValueError(f"tableau {self.name!r}: b_hat must have {s} entries")

    @property
    def stages(self) -> int:
        """Number of stages ``s`` (right-hand-side evaluations per step)."""
        return len(self.c)

    @property
    def adaptive(self) -> bool:
        """Whether the scheme has an embedded solution (an error estimate)."""
        return self.b_hat is not None

    @cached_property
    def a_array(self) -> np.ndarray:
        """``a`` as a read-only float64 array, shape (s, s)."""
        return _readonly(self.a)

    @cached_property
    def c_array(self) -> np.ndarray:
        """``c`` as a read-only float64 array, shape (s,)."""
        return _readonly(self.c)

    @cached_property
    def b_array(self) -> np.ndarray:
        """``b`` as a read-only float64 array, shape (s,)."""
        return _readonly(self.b)

    def weights(self, extrapolate: bool = False) -> np.ndarray:
        """The weight rows handed to the step: row 0 the solution to propagate.

        Returns shape (1, s) (``b``) for a fixed-step scheme; (2, s) for an embedded
        pair: ``(b, b_hat)``, or ``(b_hat, b)`` with ``extrapolate`` (local
        extrapolation: propagate the higher-order solution).
        """
        if not self.adaptive:
            return _readonly([self.b])
        rows = [self.b_hat, self.b] if extrapolate else [self.b, self.b_hat]
        return _readonly(rows)


EULER = ButcherTableau(c=(0.0,), a=((0.0,),), b=(1.0,), order=1, name="euler")

#: Heun's method, Basilisk's svIntegratorRK2 (which also sets the unused diagonal a22 = 1;
#: an explicit step never reads it)
RK2 = ButcherTableau(
    c=(0.0, 1.0),
    a=((0.0, 0.0), (1.0, 0.0)),
    b=(1 / 2, 1 / 2),
    order=2,
    name="rk2",
)

RK4 = ButcherTableau(
    c=(0.0, 1 / 2, 1 / 2, 1.0),
    a=(
        (0.0, 0.0, 0.0, 0.0),
        (1 / 2, 0.0, 0.0, 0.0),
        (0.0, 1 / 2, 0.0, 0.0),
        (0.0, 0.0, 1.0, 0.0),
    ),
    b=(1 / 6, 1 / 3, 1 / 3, 1 / 6),
    order=4,
    name="rk4",
)

#: Fehlberg 4(5), the coefficients of Basilisk's svIntegratorRKF45; propagates the 4th order
RKF45 = ButcherTableau(
    c=(0.0, 1 / 4, 3 / 8, 12 / 13, 1.0, 1 / 2),
    a=(
        (),
        (1 / 4,),
        (3 / 32, 9 / 32),
        (1932 / 2197, -7200 / 2197, 7296 / 2197),
        (439 / 216, -8 / 1, 3680 / 513, -845 / 4104),
        (-8 / 27, 2 / 1, -3544 / 2565, 1859 / 4104, -11 / 40),
    ),
    b=(25 / 216, 0.0, 1408 / 2565, 2197 / 4104, -1 / 5, 0.0),
    order=4,
    b_hat=(16 / 135, 0.0, 6656 / 12825, 28561 / 56430, -9 / 50, 2 / 55),
    error_order=5,
    name="rkf45",
)

#: Fehlberg 7(8), 13 stages (NASA TR R-287, 1968), the coefficients of Basilisk's
#: svIntegratorRKF78; propagates the 7th order
RKF78 = ButcherTableau(
    c=(0.0, 2 / 27, 1 / 9, 1 / 6, 5 / 12, 1 / 2, 5 / 6, 1 / 6, 2 / 3, 1 / 3, 1.0, 0.0, 1.0),
    a=(
        (),
        (2 / 27,),
        (1 / 36, 1 / 12),
        (1 / 24, 0.0, 1 / 8),
        (5 / 12, 0.0, -25 / 16, 25 / 16),
        (1 / 20, 0.0, 0.0, 1 / 4, 1 / 5),
        (-25 / 108, 0.0, 0.0, 125 / 108, -65 / 27, 125 / 54),
        (31 / 300, 0.0, 0.0, 0.0, 61 / 225, -2 / 9, 13 / 900),
        (2 / 1, 0.0, 0.0, -53 / 6, 704 / 45, -107 / 9, 67 / 90, 3 / 1),
        (-91 / 108, 0.0, 0.0, 23 / 108, -976 / 135, 311 / 54, -19 / 60, 17 / 6, -1 / 12),
        (2383 / 4100, 0.0, 0.0, -341 / 164, 4496 / 1025, -301 / 82, 2133 / 4100, 45 / 82, 45 / 164, 18 / 41),
        (3 / 205, 0.0, 0.0, 0.0, 0.0, -6 / 41, -3 / 205, -3 / 41, 3 / 41, 6 / 41, 0.0),
        (-1777 / 4100, 0.0, 0.0, -341 / 164, 4496 / 1025, -289 / 82, 2193 / 4100, 51 / 82, 33 / 164, 12 / 41,
         0.0, 1 / 1),
    ),
    b=(41 / 840, 0.0, 0.0, 0.0, 0.0, 34 / 105, 9 / 35, 9 / 35, 9 / 280, 9 / 280, 41 / 840, 0.0, 0.0),
    order=7,
    b_hat=(0.0, 0.0, 0.0, 0.0, 0.0, 34 / 105, 9 / 35, 9 / 35, 9 / 280, 9 / 280, 0.0, 41 / 840, 41 / 840),
    error_order=8,
    name="rkf78",
)

#: the integrator family by the name used in scenario parameters (``integrator``)
SCHEMES: dict[str, ButcherTableau] = {t.name: t for t in (EULER, RK2, RK4, RKF45, RKF78)}


def scheme(name) -> ButcherTableau:
    """The tableau registered as ``name``; a :class:`ButcherTableau` is returned as is.

    Raises
    ------
    ValueError
        ``name`` is not one of :data:`SCHEMES` (the message names the parameter
        ``integrator`` and lists the known names).
    """
    if isinstance(name, ButcherTableau):
        return name
    if isinstance(name, str) and name in SCHEMES:
        return SCHEMES[name]
    raise ValueError(f"integrator must be one of {', '.join(repr(k) for k in SCHEMES)}, got {name!r}")
