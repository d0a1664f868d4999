"""Physics checks of the variable-mass BSM reference path (dyncompare.engines.bsm.varmass)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.orbits import MU_EARTH, rv_to_elements
from dyncompare.spacecraft.propulsion import (G0, FuelTank, SpringMassDamper, Thruster, VarMassSpacecraft,
                                              series_spacecraft)

from varmass_helpers import series_initial_state

DT = 0.05
Z = np.zeros(3)


def _run(model, n, every, state=None):
    y0 = model.initial_state(Z, Z, Z, Z) if state is None else model.initial_state(*state)
    return model.propagate(y0, DT, n, every)


@pytest.mark.parametrize("lag", [False, True])
def test_mass_budget(lag):
    """Total mass = initial mass - integral of the flow, to round-off (the flow is constant,
    RK4 integrates it exactly; with the lag one first stage, mdot dt / 6, is missing)."""
    sc = series_spacecraft()
    m = VarMassBsm(sc, first_stage_zero_flow=lag)
    n = 200
    t, s = _run(m, n, 20)
    used = sc.mass_flow * (t - (DT / 6.0 if lag else 0.0) * (t > 0))
    total = np.array([m.total_mass(y) for y in s])
    assert np.abs(total - (sc.wet_mass - used)).max() < 1e-10
    # every propellant mass depletes in proportion to its current mass: the ratios hold
    y0, y1 = s[0], s[-1]
    idx = m.mass_index()
    ratio = y1[idx] / y0[idx]
    assert np.ptp(ratio) < 1e-13


def test_rocket_equation():
    """Tank and thruster at B (the CoM stays at B): the speed gain equals g0 Isp ln(m0/m1),
    the integral of F/m, to the RK4 truncation (bound: 1e-9 relative)."""
    sc = VarMassSpacecraft(1500.0, np.array([1200.0, 2000.0, 1900.0]), FuelTank(0.75, Z, 1500.0),
                           thruster=Thruster(445.0, 234.0, Z, np.array([0.0, 0.0, 1.0])))
    m = VarMassBsm(sc)
    n = 2000
    t, s = _run(m, n, n)
    m0, m1 = m.total_mass(s[0]), m.total_mass(s[-1])
    dv = np.linalg.norm(m.com_state(s[-1])[1])
    rocket = G0 * sc.thruster.isp * math.log(m0 / m1)
    assert dv == pytest.approx(rocket, rel=1e-9)
    assert np.abs(s[-1][9:12]).max() < 1e-15  # no torque: no rotation


def test_no_flow_conserves_momentum_and_energy():
    """Thruster off and zero flow: a rigid spacecraft with slosh. Undamped, energy and the
    angular momentum about the CoM are conserved to RK4 truncation (dt 0.05 s vs slosh
    periods of about 10 s: measured drift ~1e-10 relative; bound 1e-8); with damping the
    momentum stays conserved and the energy decreases."""
    sc0 = series_spacecraft()
    for damped in (False, True):
        pend = sc0.pendulum if damped else dataclasses.replace(sc0.pendulum, damping=0.0)
        smds = sc0.smds if damped else tuple(dataclasses.replace(s, c=0.0) for s in sc0.smds)
        sc = dataclasses.replace(sc0, thruster=None, pendulum=pend, smds=smds)
        m = VarMassBsm(sc)
        t, s = _run(m, 1200, 100, (Z, Z, Z, np.array([0.01, -0.02, 0.015])))
        H0, E0 = m.momentum_and_energy(s[0])
        HE = [m.momentum_and_energy(y) for y in s]
        dH = max(np.linalg.norm(H - H0) for H, _ in HE) / np.linalg.norm(H0)
        dE = np.array([E for _, E in HE]) - E0
        assert dH < 1e-8
        if damped:
            assert np.all(np.diff([E for _, E in HE]) < 0.0)
        else:
            assert np.abs(dE).max() / E0 < 1e-8
        assert m.total_mass(s[-1]) == sc.wet_mass


def test_short_burn_low_thrust_estimates():
    """60 s of the series.md burn (0.01 of the orbit period): speed gain vs the rocket
    delta-v and semi-major-axis rise vs da = 2 a^(3/2) mu^(-1/2) dv (Gauss, tangential
    thrust on a circular orbit). Neglected: gravity along the track (flight-path angle
    ~ n t / 2 ~ 0.03 rad times the gain) and the thrust's misalignment by slosh; bounds
    2e-2 (speed: gravity's along-track work), 1e-3 (a, vis-viva form) and 5e-3 (a,
    linear form: its second-order term is ~2 dv/v = 2.4e-3)."""
    sc = series_spacecraft()
    m = VarMassBsm(sc, MU_EARTH)
    state = series_initial_state(MU_EARTH)
    n = 1200
    t, s = _run(m, n, n, state)
    r0, v0 = m.com_state(s[0])
    r1, v1 = m.com_state(s[-1])
    rocket = G0 * sc.thruster.isp * math.log(m.total_mass(s[0]) / m.total_mass(s[-1]))
    # compare against a coasting orbit over the same time to remove gravity's own speed change
    coast = VarMassBsm(dataclasses.replace(sc, thruster=None), MU_EARTH)
    _, sc_ = _run(coast, n, n, state)
    _, vc = coast.com_state(sc_[-1])
    gain = np.linalg.norm(v1) - np.linalg.norm(vc)
    assert gain == pytest.approx(rocket, rel=2e-2)
    a0 = rv_to_elements(MU_EARTH, r0, v0).a
    a1 = rv_to_elements(MU_EARTH, r1, v1).a
    # the impulsive form of the same estimate (vis-viva at r0 with v0 + dv): second order in dv/v
    a_est = 1.0 / (2.0 / np.linalg.norm(r0) - (np.linalg.norm(v0) + rocket) ** 2 / MU_EARTH)
    assert a1 - a0 == pytest.approx(a_est - a0, rel=1e-3)
    assert a1 - a0 == pytest.approx(2.0 * a0**1.5 / math.sqrt(MU_EARTH) * rocket, rel=5e-3)  # first order


@pytest.mark.parametrize("make, word", [
    (lambda: Thruster(445.0, -234.0, Z, [0, 0, 1]), "isp"),
    (lambda: Thruster(-445.0, 234.0, Z, [0, 0, 1]), "force"),
    (lambda: FuelTank(0.75, Z, 1500.0, capacity=1000.0), "capacity"),
    (lambda: dataclasses.replace(series_spacecraft(), tank=FuelTank(0.75, [0, 0, -0.8], 500.0)), "slosh"),
    (lambda: dataclasses.replace(series_spacecraft(), tank=None), "tank"),
    (lambda: VarMassSpacecraft(1500.0, [1200.0, 2000.0, 1900.0], None,
                               thruster=Thruster(445.0, 234.0, Z, [0, 0, 1])), "tank"),
    (lambda: SpringMassDamper(25.0, [0, 0, 0], 1.0), "axis"),
    (lambda: VarMassBsm(series_spacecraft(), tank_inertia_rate="x"), "tank_inertia_rate"),
])
def test_bad_input(make, word):
    with pytest.raises(ValueError, match=word):
        make()
