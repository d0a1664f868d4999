"""The variable-mass BSM (reference path) against Basilisk's BSM on the series.md spacecraft.

Basilisk 2.12.1: ``fuelTank`` (constant volume, ``updateOnly`` default) + ``sphericalPendulum``
+ three ``linearSpringMassDamper`` + ``thrusterDynamicEffector``. Needs PyPI ``bsk==2.12.1``;
skipped otherwise (loudly, with the reason).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="variable-mass Basilisk tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare.engines.bsm.varmass import VarMassBsm  # noqa: E402
from dyncompare.orbits import MU_EARTH  # noqa: E402
from dyncompare.spacecraft.propulsion import series_spacecraft  # noqa: E402

from varmass_helpers import run_basilisk, series_initial_state  # noqa: E402

pytestmark = pytest.mark.basilisk

DT = 0.05
#: the same equations in the same order: measured agreement is at round-off (<= 1e-16 rad
#: attitude, <= 1e-9 m on a 7000 km orbit after 400 steps); bounds leave 100x margin
TOL_SIGMA = 1e-12
TOL_POS = 1e-6
TOL_MASS = 1e-9


def _ours(sc, n, first_stage_zero_flow, mu=MU_EARTH):
    m = VarMassBsm(sc, mu, first_stage_zero_flow=first_stage_zero_flow)
    r, v, sigma, omega = series_initial_state(mu)
    t, s = m.propagate(m.initial_state(r, v, sigma, omega), DT, n, n)
    return m, s[-1]


@pytest.mark.parametrize("lag", [False, True], ids=["flow-now", "first-stage-zero-flow"])
def test_short_burn_matches_basilisk(lag):
    """20 s of the orbit-raising burn: hub state, slosh states and every mass agree with
    Basilisk to round-off. Basilisk's first-stage zero flow appears when its thruster runs
    after the spacecraft in the task (priority -1); ``first_stage_zero_flow`` reproduces it."""
    sc = series_spacecraft()
    n = 400
    r, v, sigma, omega = series_initial_state(MU_EARTH)
    o = run_basilisk(sc, r, v, sigma, omega, MU_EARTH, DT, n, n, thruster_priority=-1 if lag else 2)
    model, y = _ours(sc, n, lag)
    assert np.abs(y[6:9] - o["sigma_BN"][-1]).max() < TOL_SIGMA
    assert np.abs(y[9:12] - o["omega_BN_B"][-1]).max() < TOL_SIGMA
    assert np.abs(y[0:3] - o["r_BN_N"][-1]).max() < TOL_POS
    assert abs(y[12] - o["m_tank_final"]) < TOL_MASS
    assert abs(y[17] - o["final"]["mPend"]) < TOL_MASS
    for i, e in enumerate(model.smds):
        assert abs(y[e.offset] - o["final"][f"rho{i}"]) < TOL_SIGMA
        assert abs(y[e.offset + 2] - o["final"][f"mSmd{i}"]) < TOL_MASS
    assert abs(y[13] - o["final"]["phi"]) < TOL_SIGMA and abs(y[14] - o["final"]["theta"]) < TOL_SIGMA


def test_first_stage_flow_difference():
    """The lag removes exactly one RK4 first stage of flow: mdot dt / 6 (series.md: total used
    about 1e-5 below mass flow x T); both Basilisk orderings show it."""
    sc = series_spacecraft()
    n = 40
    r, v, sigma, omega = series_initial_state(MU_EARTH)
    masses = []
    for lag in (False, True):
        o = run_basilisk(sc, r, v, sigma, omega, MU_EARTH, DT, n, n, thruster_priority=-1 if lag else 2)
        masses.append(o["m_tank_final"] + o["final"]["mPend"] + sum(o["final"][f"mSmd{i}"] for i in range(3)))
    assert masses[1] - masses[0] == pytest.approx(sc.mass_flow * DT / 6.0, rel=1e-9)
