"""Round-off floors as ensembles: the same case from initial rates one ulp apart.

A round-off floor is one draw of a random process: the rounding of every operation depends
on the last bits of the state, so the trajectory from an initial rate one ulp away rounds
differently and, where the dynamics amplify it, ends somewhere else. One run gives one
sample of the floor; :func:`ulp_ensemble` gives ``n`` initial rates, each a fixed,
deterministic one-ulp perturbation of the nominal one (no random numbers: the ensemble is
reproducible bit for bit), :func:`ulp_cases` the cases that start from them, and
:func:`ensemble_stats` summarizes the floors they produce.

Under refinement of the step a round-off floor and a truncation error part ways: every
per-step rounding error is a fresh draw, so a round-off floor falls at most like a random
walk of them, ``sqrt(dt)``, and need not fall at all, while RK4 truncation falls as
``dt^4``. :func:`dt_exponent` fits the law of an ensemble per step, and
:func:`require_roundoff_law` checks that it is round-off, with a band from the ensembles'
own spread (:func:`log_median_standard_error`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any, Iterable

import numpy as np

from .. import metrics
from .common import require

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


def floor_stats(pairs: Iterable[tuple[Any, Any]], quantity: str = "attitude") -> dict[str, Any]:
    """:func:`ensemble_stats` of the largest difference of ``quantity`` (a key of
    :data:`dyncompare.metrics.DIFFERENCES`) between the two trajectories of each pair, one pair a draw."""
    return ensemble_stats(metrics.max_difference(a, b, quantity) for a, b in pairs)


def spread_factor(stats: dict[str, Any]) -> float:
    """``max / min`` of an ensemble: how far apart two single draws of the floor can be."""
    return float(stats["max"] / stats["min"]) if stats["min"] > 0 else math.inf


def bias_roundoff_estimate(mass: float, v_N, inertia_diag) -> float:
    """``eps m |v|^2 / (trace(I)/3)`` [rad/s^2]: the scale of the round-off in MuJoCo's bias
    force of a free body of ``mass`` [kg] and principal inertia ``inertia_diag`` [kg m^2] at
    the speed ``|v_N|`` [m/s] (an identically-zero ``m v x v`` formed from products of size
    ``m |v|^2``), as an angular acceleration."""
    v = np.asarray(v_N, float)
    return float(np.finfo(float).eps * mass * (v @ v) / (sum(inertia_diag) / 3.0))


def ulp_cases(base, n: int, label, **changes) -> dict[str, Any]:
    """``{label(k): case}``: ``base`` (a :class:`~dyncompare.case.Case`) from each of the
    ``n`` one-ulp perturbations of its initial hub rate (:func:`ulp_ensemble`), with
    ``changes`` (grid, engines, options, ...) applied and named by its label."""
    out = {}
    for k, w in enumerate(ulp_ensemble(base.initial.omega_BN_B, n)):
        out[label(k)] = base.replace(initial=dataclasses.replace(base.initial, omega_BN_B=w), **changes,
                                     name=label(k))
    return out


def log_median_standard_error(stats: dict[str, Any]) -> float:
    """Standard error of ``log10(median)`` of an ensemble: ``1.2533 std(log10 values) / sqrt(n)``
    (the median of ``n`` draws of a log-normal-like spread)."""
    logs = np.log10(np.asarray(stats["values"], float))
    return float(1.2533 * np.std(logs, ddof=1) / math.sqrt(len(logs)))


def dt_exponent(by_dt: dict[str, dict[str, Any]]) -> float:
    """Least-squares slope of ``log(median floor)`` against ``log(dt)`` over ``{f"{dt:g}":
    ensemble_stats}``: 4 for RK4 truncation, 1/2 for a random walk of independent per-step
    rounding errors, 0 for a fixed error."""
    dts = np.log10([float(k) for k in by_dt])
    med = np.log10([b["median"] for b in by_dt.values()])
    return float(np.polyfit(dts, med, 1)[0])


def require_roundoff_law(name: str, by_dt: dict[str, dict[str, Any]], sigmas: float) -> None:
    """Check that the ensembles ``{f"{dt:g}": ensemble_stats}`` (the first the coarsest step)
    follow a round-off law under refinement (``CheckFailed`` naming ``name``).

    For each refinement ``k`` (dt/k against dt) the ratio of the ensemble medians must lie
    between ``k^(-1/2) / F`` and ``F``, where ``F = 10^(sigmas s)`` and ``s`` is the standard
    error of the difference of the two log-medians, from the ensembles' own spread
    (:func:`log_median_standard_error`): within ``sigmas`` standard errors of the
    random-walk law below and of no change above. A truncation error (ratio ``k^-4``) fails.
    """
    dts = list(by_dt)
    ref = by_dt[dts[0]]
    for dt in dts[1:]:
        k = float(dts[0]) / float(dt)
        se = math.hypot(log_median_standard_error(ref), log_median_standard_error(by_dt[dt]))
        band = 10.0 ** (sigmas * se)
        ratio = by_dt[dt]["median"] / ref["median"]
        require(f"{name}: median ratio dt/{k:g} : dt (bounds k^-1/2 / F, F; F = {band:.3g} from the spread)", ratio,
                band, above=k**-0.5 / band)
