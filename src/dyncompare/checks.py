"""Argument checks shared by the description, the engines and the reference adapter.

Each raises a ``ValueError`` naming the argument and the accepted values.
"""

from __future__ import annotations

import math

import numpy as np


def vec3(name: str, value) -> np.ndarray:
    """``value`` as a float array of shape (3,), finite."""
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must be a list of 3 numbers, got {value!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return a


def direction(name: str, value) -> np.ndarray:
    """``value`` as a unit float array of shape (3,): :func:`vec3`, non-zero, normalized."""
    a = vec3(name, value)
    n = float(np.linalg.norm(a))
    if not n > 0.0:
        raise ValueError(f"{name} must be a non-zero direction, got {value!r}")
    return a / n


def positive(name: str, value, unit: str, allow_zero: bool = False) -> float:
    """``value`` as a float, finite and > 0 (``allow_zero``: >= 0) [``unit``]."""
    v = float(value)
    ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        rng = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rng} [{unit}], got {value!r}")
    return v


def gravitational_parameter(mu) -> float:
    """``mu`` as a float, finite and >= 0 [m^3/s^2] (0: no gravity)."""
    mu = float(mu)
    if not (math.isfinite(mu) and mu >= 0.0):
        raise ValueError(f"mu must be a finite number >= 0 [m^3/s^2] (0: no gravity), got {mu!r}")
    return mu
