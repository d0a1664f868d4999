"""The compiled variable-mass BSM (:mod:`dyncompare.engines.bsm.varmass_kernel`) against its
reference path (:mod:`dyncompare.engines.bsm.varmass`)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.orbits import MU_EARTH
from dyncompare.spacecraft.propulsion import VarMassSpacecraft, series_spacecraft

from varmass_helpers import series_initial_state

DT = 0.05
N_STEPS = 200  # 10 s: one pendulum period, the thrust step and the first-stage lag included
#: Same equations in the same order; the paths differ only in the summation order inside
#: small products and in the 3x3 inverses (cofactors vs LAPACK), i.e. ~1e-16 per evaluation.
#: The error is measured per state group against the group's size (below); measured after
#: 200 steps: <= 2.5e-13, set by omega (3.5e-16 rad/s on 1.4e-3 rad/s: the round-off of its
#: O(1e-3) terms, not growing with the steps), the other groups <= 1e-13. 1e-12 still
#: catches any wrong term (a dropped term is O(1) of its group, a wrong mass rate O(1e-4)).
TOL_GROUP = 1e-12


def _groups(model: VarMassBsm) -> list[np.ndarray]:
    """State groups in which an error is measured against the group's size: r, v, sigma,
    omega, the tank mass, then each slosh element's phase-space state (angles or rho and
    their rates, in units of 1 s: slosh periods are ~10 s, so rates are of the size of the
    displacements; a settled element's rate, e.g. the axial damper's ~2e-5 m/s, is a
    cancellation of ~0.15 m/s^2 terms and is measured against its displacement) and its mass."""
    g = [np.arange(i, i + 3) for i in (0, 3, 6, 9)]
    if model.tank is not None:
        g.append(np.array([model.tank.offset]))
    if model.pendulum is not None:
        o = model.pendulum.offset
        g += [np.arange(o, o + 4), np.array([o + 4])]
    for e in model.smds:
        g += [np.array([e.offset, e.offset + 1]), np.array([e.offset + 2])]
    return g


def _group_error(model, fast, ref) -> float:
    worst = 0.0
    for idx in _groups(model):
        size = np.linalg.norm(ref[:, idx], axis=1).max()
        err = np.linalg.norm(fast[:, idx] - ref[:, idx], axis=1).max()
        worst = max(worst, err / size if size > 0.0 else err)
    return worst


CONFIGS = {
    "basilisk-lag": dict(first_stage_zero_flow=True),
    "flow-now": dict(),
    "mass-rate-terms": dict(update_only=False),
    "central-tank-rate": dict(update_only=False, tank_inertia_rate="central"),
}


@pytest.mark.parametrize("name, use_thruster", [(n, True) for n in CONFIGS] + [("flow-now", False),
                                                                           ("mass-rate-terms", False)])
def test_compiled_matches_reference(name, use_thruster):
    """Every option of VarMassBsm with thrust, and the leak with and without the mass-rate
    terms, on the series.md orbit: every recorded state of the compiled path equals the
    reference path's to TOL_GROUP of its group."""
    model = VarMassBsm(series_spacecraft(use_thruster), MU_EARTH, **CONFIGS[name])
    y0 = model.initial_state(*series_initial_state(MU_EARTH))
    _, ref = model.propagate(y0, DT, N_STEPS, 10)
    _, fast = model.propagate(y0, DT, N_STEPS, 10, compiled=True)
    assert fast.shape == ref.shape
    assert _group_error(model, fast, ref) < TOL_GROUP


def test_compiled_without_slosh_or_tank():
    """Empty effector rows: a bare hub (no tank) and a tank without slosh, in free space."""
    sc0 = series_spacecraft()
    bare = VarMassSpacecraft(sc0.dry_mass, sc0.dry_inertia_B, None)
    no_slosh = dataclasses.replace(sc0, pendulum=None, smds=())
    for sc in (bare, no_slosh):
        model = VarMassBsm(sc)
        y0 = model.initial_state(np.zeros(3), np.zeros(3), np.zeros(3), np.array([0.01, -0.02, 0.015]))
        _, ref = model.propagate(y0, DT, 100, 10)
        _, fast = model.propagate(y0, DT, 100, 10, compiled=True)
        assert _group_error(model, fast, ref) < TOL_GROUP
        assert model.total_mass(fast[-1]) == pytest.approx(model.total_mass(ref[-1]), rel=1e-15)
