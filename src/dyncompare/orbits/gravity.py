"""Point-mass gravity, formed exactly as Basilisk forms it (:ref:`equations <equations-bsm-gravity>`)."""

from __future__ import annotations

import math

import numpy as np

from ..jit import jit


@jit(inline="always")
def point_mass_acceleration(mu, x, y, z):
    """Acceleration of a point-mass field at (x, y, z).

    Parameters
    ----------
    mu : float
        Gravitational parameter [m^3/s^2].
    x, y, z : float
        Position relative to the attracting centre [m].

    Returns
    -------
    tuple of float
        ``(-r mu) / (|r| |r| |r|)`` component-wise [m/s^2].
    """
    r = math.sqrt(x * x + y * y + z * z)
    r3 = r * r * r
    return (-x * mu) / r3, (-y * mu) / r3, (-z * mu) / r3


def gravity_field(mu: float, r_N: np.ndarray) -> np.ndarray:
    """Vectorised :func:`point_mass_acceleration` for positions of shape (..., 3) [m]."""
    r_N = np.asarray(r_N, dtype=float)
    r = np.sqrt(np.sum(r_N * r_N, axis=-1, keepdims=True))
    return (-r_N * mu) / (r * r * r)
