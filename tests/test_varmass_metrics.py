"""The burn metrics of :mod:`dyncompare.varmass_metrics` and the 900 s series.md run of our
BSM (compiled path) against the figures series.md quotes for Basilisk."""

from __future__ import annotations

from dyncompare.scenarios import compare_variable_mass as vm

import dataclasses
import math

import numpy as np
import pytest

from dyncompare.attitude import dcm_to_quaternion, mrp_to_dcm, quaternion_to_mrp
from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.orbits import MU_EARTH
from dyncompare.spacecraft.propulsion import G0, series_spacecraft
from dyncompare.varmass_metrics import (VarMassHistory, angle_to_velocity_frame, burn_metrics, history_from_states,
                                        rocket_delta_v, semi_major_axis, velocity_frame)

from varmass_helpers import series_initial_state

DT = 0.05


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def test_semi_major_axis_and_velocity_frame():
    """A circular orbit's vis-viva a is its radius; the series attitude is the velocity frame
    (angle 0), and a rotation by 0.3 rad about body y away from it is 0.3 rad."""
    r, v, sigma, _ = series_initial_state(MU_EARTH)
    assert semi_major_axis(MU_EARTH, r, v)[0] == pytest.approx(7.0e6, rel=1e-14)
    VN = velocity_frame(r, v)[0]
    assert np.allclose(VN @ VN.T, np.eye(3), atol=1e-15) and np.linalg.det(VN) == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(VN[2], v / np.linalg.norm(v), atol=1e-16)
    assert angle_to_velocity_frame(sigma, r, v)[0] < 1e-15
    sigma_rot = quaternion_to_mrp(dcm_to_quaternion(_rot_y(0.3) @ VN))
    assert angle_to_velocity_frame(sigma_rot, r, v)[0] == pytest.approx(0.3, abs=1e-14)


def test_rocket_delta_v():
    assert rocket_delta_v(234.0, 3000.0, 3000.0) == 0.0
    assert rocket_delta_v(234.0, 3000.0, 1500.0) == pytest.approx(G0 * 234.0 * math.log(2.0), rel=1e-15)


def _short_run(n=400, every=1, **options):
    model = VarMassBsm(series_spacecraft(), MU_EARTH, **options)
    y0 = model.initial_state(*series_initial_state(MU_EARTH))
    t, s = model.propagate(y0, DT, n, every, compiled=True)
    return model, t, s


def test_history_matches_the_model_row_by_row():
    """The vectorized history equals VarMassBsm.mass_properties / com_state per sample
    (the same formulas; 1e-13 relative covers the summation order)."""
    model, t, s = _short_run(200, 20)
    h = history_from_states(model, t, s)
    for i, y in enumerate(s):
        m, c, _, _, _ = model.mass_properties(y, 0.0)
        r_C, v_C = model.com_state(y)
        assert h.m_total[i] == pytest.approx(m, rel=1e-15)
        assert np.abs(h.c_B[i] - c).max() < 1e-13 * np.abs(c).max()
        assert np.abs(h.r_CN_N[i] - r_C).max() < 1e-15 * np.linalg.norm(r_C)
        assert np.abs(h.v_CN_N[i] - v_C).max() < 1e-13 * np.linalg.norm(v_C)
    assert np.array_equal(h.rho, s[:, [e.offset for e in model.smds]])


def test_depletion_velocity_is_the_derivative_of_the_com():
    """With ``depletion_velocity`` the body-frame CoM rate is the whole derivative of c: a
    central difference of c over dt 0.05 s (error ~ dt^2 c''' / 6 ~ 1e-7 m/s against a rate of
    ~1e-3 m/s) agrees with it to 1e-3 of its size, while the effector-motion rate alone misses
    the CoM's migration as the propellant leaves (~3e-5 m/s, > 1e-2 of the size)."""
    model, t, s = _short_run(400, 1)
    sl = slice(1, -1)
    c = history_from_states(model, t, s).c_B
    fd = (c[2:] - c[:-2]) / (2.0 * DT)
    BN = [mrp_to_dcm(sig) for sig in s[sl, 6:9]]
    for depletion, ok in ((True, True), (False, False)):
        h = history_from_states(model, t, s, depletion_velocity=depletion)
        cp = np.array([bn @ (v_c - v_b) for bn, v_c, v_b in zip(BN, h.v_CN_N[sl], h.v_BN_N[sl])])
        cp -= np.cross(s[sl, 9:12], h.c_B[sl])
        err = np.abs(cp - fd).max() / np.abs(fd).max()
        assert (err < 1e-3) if ok else (err > 1e-2), (depletion, err)


#: series.md's Basilisk figures of the 900 s burn, each with the digits it is quoted to (the
#: scenario's table): our run must reproduce every one to half a unit of its last digit (the
#: 1e-9 agreement with a Basilisk run from the same description is tests/test_varmass_basilisk.py's).
SERIES_FIGURES = vm.BASILISK_FIGURES


@pytest.fixture(scope="module")
def series_run():
    """The 900 s burn of series.md on the compiled BSM, Basilisk's first-stage zero flow
    reproduced, every step recorded."""
    model, t, s = _short_run(18000, 1, first_stage_zero_flow=True)
    return model, history_from_states(model, t, s, depletion_velocity=True)


def test_series_run_reproduces_the_series_figures(series_run):
    model, h = series_run
    assert h.t[-1] == pytest.approx(900.0, abs=1e-9)
    got = burn_metrics(h, MU_EARTH, model.sc.thruster.isp)
    for key, (want, tol) in SERIES_FIGURES.items():
        assert abs(got[key] - want) <= tol, (key, got[key], want)
    assert got["mass_initial_kg"] == 3000.0
    assert abs(got["com_shift_B_m"][2] - 0.02856) <= 5e-6  # "+0.02856 m along +z"
    assert abs(got["max_abs_rho_m"][0] - 0.0279) <= 5e-5 and abs(got["max_abs_rho_m"][1] - 0.0269) <= 5e-5
    # the mass budget of the lagged run: one RK4 first stage of flow, mdot dt / 6, is missing;
    # bound: the round-off of 18000 RK4 updates of five masses <= 1000 kg, 18000 x 5 x ulp(1000 kg)
    # = 1e-8 kg (measured 7e-10 kg)
    assert abs(got["propellant_used_kg"] - model.sc.mass_flow * (900.0 - DT / 6.0)) < 1e-8


def test_burn_metrics_bad_input(series_run):
    model, h = series_run
    with pytest.raises(ValueError, match="mu"):
        burn_metrics(h, -1.0, 234.0)
    with pytest.raises(ValueError, match="isp"):
        burn_metrics(h, MU_EARTH, 0.0)
    with pytest.raises(ValueError, match="omega_BN_B"):
        burn_metrics(dataclasses.replace(h, omega_BN_B=np.zeros_like(h.omega_BN_B)), MU_EARTH, 234.0)
    with pytest.raises(ValueError, match="c_B"):
        dataclasses.replace(h, c_B=h.c_B[:-1])
    with pytest.raises(ValueError, match="rho"):
        dataclasses.replace(h, rho=h.rho[:, 0])
    with pytest.raises(ValueError, match="states"):
        history_from_states(model, h.t[:2], np.zeros((2, 5)))
    with pytest.raises(ValueError, match="t must"):
        VarMassHistory(np.zeros(0), *([np.zeros((0, 3))] * 6), np.zeros(0), np.zeros(0), np.zeros((0, 3)),
                       np.zeros((0, 0)), np.zeros(0), np.zeros(0))
