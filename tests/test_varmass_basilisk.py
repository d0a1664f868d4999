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


# ---------------------------------------------------------------------- the 900 s burn
N_BURN = 18000  # 900 s at dt 0.05 s
#: issue 15's bounds: mass, CoM and semi-major-axis rise within 1e-9 relative, the attitude
#: angle to the velocity frame at 900 s within 1e-6 rad. Measured (first-stage zero flow
#: reproduced): mass 0, CoM shift 3e-14, a rise 1.3e-12 relative, angle 6e-12 rad.
TOL_BURN_REL = 1e-9
TOL_BURN_ANGLE = 1e-6
#: the other metrics: the same equations, so the same round-off level (measured <= 4e-11
#: relative: the pitch-rate retention); 1e-9 relative as for the headline ones
TOL_OTHER_REL = 1e-9


@pytest.fixture(scope="module")
def burn():
    """Basilisk's BSM and ours (compiled) over the 900 s burn, both flow orderings: Basilisk's
    script runs its thruster after the spacecraft (priority -1), so its first derivative call
    sees zero mass flow; our ``first_stage_zero_flow`` reproduces that."""
    from dyncompare.varmass_metrics import burn_metrics, history_from_states

    from varmass_helpers import basilisk_history

    sc = series_spacecraft()
    r, v, sigma, omega = series_initial_state(MU_EARTH)
    out = {}
    for lag in (True, False):
        o = run_basilisk(sc, r, v, sigma, omega, MU_EARTH, DT, N_BURN, 1, thruster_priority=-1 if lag else 2,
                         slosh_history=True)
        model = VarMassBsm(sc, MU_EARTH, first_stage_zero_flow=lag)
        t, s = model.propagate(model.initial_state(r, v, sigma, omega), DT, N_BURN, 1, compiled=True)
        # Basilisk's v_CN_N includes the CoM's migration as the propellant leaves (varmass_metrics)
        ours = burn_metrics(history_from_states(model, t, s, depletion_velocity=True), MU_EARTH, sc.thruster.isp)
        out[lag] = (burn_metrics(basilisk_history(o, sc), MU_EARTH, sc.thruster.isp), ours, o["t"][-1], t[-1])
    return out


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


HEADLINE = ("mass_final_kg", "propellant_used_kg", "com_shift_B_m", "semi_major_axis_rise_m")
OTHERS = ("propellant_depleted_fraction", "wet_mass_change_fraction", "speed_change_m_s", "rocket_delta_v_m_s",
          "semi_major_axis_rise_com_m", "speed_change_com_m_s", "pitch_rate_retention", "max_abs_rho_m",
          "max_abs_phi_rad", "max_abs_theta_rad")


def test_burn_matches_basilisk(burn):
    """Issue 15's measure on the series.md run, Basilisk's first-stage zero flow reproduced."""
    bsk, ours, t_bsk, t_ours = burn[True]
    assert t_bsk == pytest.approx(900.0, abs=1e-9) and t_ours == pytest.approx(900.0, abs=1e-9)
    for key in HEADLINE:
        assert _rel(ours[key], bsk[key]) < TOL_BURN_REL, key
    for key in OTHERS:
        assert _rel(ours[key], bsk[key]) < TOL_OTHER_REL, key
    assert abs(ours["angle_to_velocity_frame_rad"] - bsk["angle_to_velocity_frame_rad"]) < TOL_BURN_ANGLE
    assert abs(ours["angle_to_velocity_frame_hub_rad"] - bsk["angle_to_velocity_frame_hub_rad"]) < TOL_BURN_ANGLE
    assert bsk["angle_to_velocity_frame_rad"] == pytest.approx(0.7268, abs=5e-5)  # series.md's figure


def test_burn_without_the_lag(burn):
    """What the first-stage detail is worth: ours without it against Basilisk's script run
    uses mdot dt / 6 = 1.6e-3 kg more propellant, which fails the 1e-9 bounds on the mass
    (5.7e-7 relative) and the semi-major-axis rise (0.155 m, 6.4e-7 relative) but moves the
    attitude angle by only 2.3e-7 rad, inside its 1e-6 rad bound. With Basilisk's thruster
    before the spacecraft (priority 2) Basilisk has no lag either, and the two agree again."""
    sc = series_spacecraft()
    bsk_lag = burn[True][0]
    bsk_now, ours_now, _, _ = burn[False]
    d_mass = ours_now["propellant_used_kg"] - bsk_lag["propellant_used_kg"]
    assert d_mass == pytest.approx(sc.mass_flow * DT / 6.0, rel=1e-6)
    assert _rel(ours_now["mass_final_kg"], bsk_lag["mass_final_kg"]) > 100 * TOL_BURN_REL
    assert _rel(ours_now["semi_major_axis_rise_m"], bsk_lag["semi_major_axis_rise_m"]) > 100 * TOL_BURN_REL
    d_angle = abs(ours_now["angle_to_velocity_frame_rad"] - bsk_lag["angle_to_velocity_frame_rad"])
    assert 1e-8 < d_angle < TOL_BURN_ANGLE
    for key in ("mass_final_kg", "com_shift_B_m", "semi_major_axis_rise_m", "speed_change_m_s",
                "pitch_rate_retention"):
        assert _rel(ours_now[key], bsk_now[key]) < TOL_BURN_REL, key
    assert abs(ours_now["angle_to_velocity_frame_hub_rad"] - bsk_now["angle_to_velocity_frame_hub_rad"]) < 1e-9


def test_leak_variant_matches_basilisk():
    """``use_thruster=False``: the same flow as a leak and no thrust, 900 s. Without thrust
    the pendulum has no restoring force and swings over (phi passes 4 pi); the physical
    state still agrees with Basilisk to round-off: masses exactly, the CoM in B over the
    whole run (measured 9e-12 m; bound 1e-9 m) and the attitude (measured 2.4e-11 rad;
    bound 1e-9 rad). The pendulum angles are not compared: Basilisk's sphericalPendulum
    changes chart after a step where |cos theta| < sqrt(2)/2 (``modifyStates``: P0 re-defined
    along the bob, phi = theta = 0, rates converted; here first at t = 53.2 s), ours keeps
    the fixed P0 chart (singular only at cos theta = 0; here |theta| <= 1.14 rad), so the
    same bob has other angles."""
    from dyncompare.attitude import relative_principal_angle
    from dyncompare.varmass_metrics import history_from_states

    from varmass_helpers import basilisk_history

    sc = series_spacecraft(use_thruster=False)
    r, v, sigma, omega = series_initial_state(MU_EARTH)
    hb = basilisk_history(run_basilisk(sc, r, v, sigma, omega, MU_EARTH, DT, N_BURN, 20, slosh_history=True), sc)
    model = VarMassBsm(sc, MU_EARTH)
    t, s = model.propagate(model.initial_state(r, v, sigma, omega), DT, N_BURN, 20, compiled=True)
    h = history_from_states(model, t, s)
    assert np.abs(h.m_total - hb.m_total).max() < TOL_MASS
    assert np.abs(h.c_B - hb.c_B).max() < 1e-9
    assert relative_principal_angle(h.sigma_BN, hb.sigma_BN).max() < 1e-9
    assert np.abs(h.omega_BN_B - hb.omega_BN_B).max() < 1e-12
    assert np.abs(s[:, model.pendulum.offset]).max() > 4.0 * np.pi  # the pendulum did swing over
    assert np.abs(s[:, model.pendulum.offset + 1]).max() > np.pi / 4.0 >= np.abs(hb.theta).max()  # the charts
