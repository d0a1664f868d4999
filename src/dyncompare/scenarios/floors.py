"""Round-off floors as ensembles: the same case from initial rates one ulp apart.

A round-off floor is one draw of a random process: the rounding of every operation depends
on the last bits of the state, so the trajectory from an initial rate one ulp away rounds
differently and, where the dynamics amplify it, ends somewhere else. One run gives one
sample of the floor; :func:`ulp_ensemble` gives ``n`` initial rates, each a fixed,
deterministic one-ulp perturbation of the nominal one (no random numbers: the ensemble is
reproducible bit for bit), and :func:`ensemble_stats` summarizes the floors they produce.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Iterable

import numpy as np

#: every non-zero direction of one-ulp steps of a 3-vector: components in {-1, 0, +1},
#: fewest non-zero components first, then in lexicographic order
ULP_DIRECTIONS: tuple[tuple[int, int, int], ...] = tuple(sorted(
    (d for d in itertools.product((-1, 0, 1), repeat=3) if any(d)),
    key=lambda d: (sum(map(abs, d)), d),
))
MAX_DRAWS = len(ULP_DIRECTIONS)  # 26


def step_ulps(x: float, steps: int) -> float:
    """``x`` moved by ``steps`` ulps (``numpy.nextafter`` toward +inf for steps > 0)."""
    toward = math.inf if steps > 0 else -math.inf
    for _ in range(abs(int(steps))):
        x = float(np.nextafter(x, toward))
    return float(x)


def ulp_ensemble(vector: Iterable[float], n: int) -> list[np.ndarray]:
    """``n`` copies of ``vector`` (3,), the k-th moved by one ulp per component along
    ``ULP_DIRECTIONS[k]``.

    Raises
    ------
    ValueError
        ``n`` not in ``1 .. MAX_DRAWS``.
    """
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= MAX_DRAWS):
        raise ValueError(f"ensemble size n = {n!r} is invalid: expected an integer in 1..{MAX_DRAWS} "
                         "(the distinct one-ulp directions of a 3-vector)")
    v = [float(x) for x in vector]
    return [np.array([step_ulps(x, s) for x, s in zip(v, d)]) for d in ULP_DIRECTIONS[:n]]


def ensemble_stats(values: Iterable[float]) -> dict[str, Any]:
    """``{"median", "min", "max", "n", "values"}`` of an ensemble of floors (units of the values).

    ``values`` is kept in draw order (the order of :data:`ULP_DIRECTIONS`).
    """
    v = [float(x) for x in values]
    if not v:
        raise ValueError("an ensemble needs at least one value")
    return {"median": float(np.median(v)), "min": float(min(v)), "max": float(max(v)), "n": len(v), "values": v}


def spread_factor(stats: dict[str, Any]) -> float:
    """``max / min`` of an ensemble: how far apart two single draws of the floor can be."""
    return float(stats["max"] / stats["min"]) if stats["min"] > 0 else math.inf
