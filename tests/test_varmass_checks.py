"""Issue 15's checks (item 4) on our variable-mass BSM, 900 s runs of the compiled path:
the mass budget, the momentum balance behind the rocket equation, the semi-major axis
against Gauss's equation, and with no flow and no thrust the conservation of energy and
angular momentum.

The dynamics are Basilisk's ``updateOnly`` ones (the constant-mass equations at the current
mass): the system's momentum obeys ``sum_j m_j R_j'' = F + m g(R_C)``. The CoM velocity
``v_C = sum_j (m_j/m) R_j'`` (effector motion, ``VarMassBsm.com_state``) then changes by
``F/m + g + sum_j (m_j/m)' R_j'`` with ``R_j'`` the inertial velocity of mass j relative to
B's translation, ``[NB](r_j' + omega x r_j)``; and ``r_C`` moves at ``v_C`` plus the CoM's
migration as the propellant leaves, ``[NB](sum_j mdot_j r_j - mdot c)/m``. Both are computed
here from the states independently of the engine and of :mod:`dyncompare.varmass_metrics`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import simpson

from dyncompare.attitude import mrp_to_dcm
from dyncompare.engines.bsm.varmass import VarMassBsm
from dyncompare.orbits import MU_EARTH
from dyncompare.spacecraft.propulsion import G0, series_spacecraft
from dyncompare.varmass_metrics import history_from_states, semi_major_axis

from varmass_helpers import series_initial_state

DT = 0.05
N = 18000  # 900 s
Z = np.zeros(3)


def _run(sc, mu=0.0, every=1, state=None, **options):
    model = VarMassBsm(sc, mu, **options)
    y0 = model.initial_state(*(state if state is not None else (Z, Z, Z, Z)))
    t, s = model.propagate(y0, DT, N, every, compiled=True)
    return model, t, s


def _mass_terms(model, s):
    """Per sample: thrust acceleration ``F_N/m``, the mass-fraction term
    ``sum_j (m_j/m)' R_j'`` and the CoM migration velocity, N frame (k, 3) each; the flow
    is the full flow (the runs here have no first-stage lag)."""
    flow = model.sc.mass_flow
    k = s.shape[0]
    f, frac, mig = np.zeros((k, 3)), np.zeros((k, 3)), np.zeros((k, 3))
    for i, y in enumerate(s):
        w = y[9:12]
        NB = mrp_to_dcm(y[6:9]).T
        m = model.total_mass(y)
        M = m - model.m_hub
        f[i] = NB @ model.F_B / m
        mr = np.zeros(3)
        for e in model.effectors:
            m_j, r_j, rp_j, _, _ = e.mass_properties(y, w)
            mdot_j = -(m_j / M) * flow
            frac[i] += (mdot_j / m + m_j * flow / m**2) * (NB @ (rp_j + np.cross(w, r_j)))
            mr += m_j * r_j
            mig[i] += NB @ (mdot_j * r_j) / m
        mig[i] += NB @ (flow * mr / m) / m
    return f, frac, mig


@pytest.mark.parametrize("lag", [False, True], ids=["flow-now", "first-stage-zero-flow"])
def test_mass_budget(lag):
    """The system mass is the initial mass minus the integral of the flow at every step of
    the 900 s burn (RK4 integrates a constant flow exactly; with the lag one first stage,
    mdot dt / 6, is missing), to round-off: 18000 updates of five masses <= 1000 kg,
    18000 x 5 x ulp(1000 kg) = 1e-8 kg (measured 7e-10). The propellant masses keep their
    initial ratios (proportional depletion) to 1e-12 (round-off of the ratios)."""
    sc = series_spacecraft()
    model, t, s = _run(sc, MU_EARTH, 1, series_initial_state(MU_EARTH), first_stage_zero_flow=lag)
    h = history_from_states(model, t, s)
    used = sc.mass_flow * (t - (DT / 6.0 if lag else 0.0) * (t > 0))
    assert np.abs(h.m_total - (sc.wet_mass - used)).max() < 1e-8
    idx = model.mass_index()
    ratios = s[:, idx] / s[0, idx]
    assert np.ptp(ratios, axis=1).max() < 1e-12
    assert s[:, idx].min() > 0.0


@pytest.fixture(scope="module")
def free_burn():
    """The series spacecraft burning for 900 s in free space from rest (slosh turns it)."""
    model, t, s = _run(series_spacecraft())
    return model, t, s, _mass_terms(model, s)


def test_momentum_balance_and_rocket_equation(free_burn):
    """Free space: the CoM velocity gain equals the integral of F/m plus the mass-fraction
    term (Simpson over the 18000 steps; its error ~ dt^4 f'''' is far below round-off):
    bound 1e-11 relative (measured 5e-14). Without the mass-fraction term it is off by
    1.8e-7 (the term is real, and is what ``updateOnly`` implies). The integral of |F|/m is
    the rocket equation g0 Isp ln(m0/m1) to 1e-10 (m is linear in t; measured 4e-12), and
    the speed gain falls short of it (2.4 %) only because the slosh turns the thrust axis:
    the gain along the mean thrust direction is |F|/m's integral times the mean cosine."""
    model, t, s, (f, frac, _) = free_burn
    h = history_from_states(model, t, s)
    dv = h.v_CN_N[-1] - h.v_CN_N[0]
    full = simpson(f + frac, x=t, axis=0)
    assert np.linalg.norm(dv - full) / np.linalg.norm(dv) < 1e-11
    thrust_only = simpson(f, x=t, axis=0)
    assert np.linalg.norm(dv - thrust_only) / np.linalg.norm(dv) > 1e-8
    m0, m1 = h.m_total[0], h.m_total[-1]
    rocket = G0 * model.sc.thruster.isp * math.log(m0 / m1)
    assert simpson(np.linalg.norm(f, axis=1), x=t) == pytest.approx(rocket, rel=1e-10)
    assert 0.95 * rocket < np.linalg.norm(dv) < rocket


def test_semi_major_axis_follows_gauss():
    """The 900 s orbit-raising burn: the CoM's semi-major-axis rise equals the integral of
    ``da/dt = 2 a^2 (r . r_mig / r^3 + v . f / mu)`` (vis-viva differentiated along the
    trajectory, f = F/m + the mass-fraction term, r_mig the CoM migration): bound 1e-11
    relative (measured 1.7e-13). The textbook low-thrust form ``2 a^2 v . (F/m) / mu`` is
    within 1e-7 (the two mass terms, 3e-8). The analytic estimates from the tangential
    delta-v dv_t (the integral of the thrust acceleration along the velocity, 125.8 m/s;
    the slosh turns the thrust axis off the velocity): the impulsive vis-viva form
    ``1/(2/a - (v + dv_t)^2/mu)`` within 3e-3 (measured 1.5e-3: the burn spans 0.97 rad of
    orbit, not an impulse) and the first-order form ``2 a^(3/2) mu^(-1/2) dv_t`` within 5e-2
    (measured 4.0e-2: its second-order term is 2.5 dv_t/v = 4.2e-2)."""
    sc = series_spacecraft()
    model, t, s = _run(sc, MU_EARTH, 1, series_initial_state(MU_EARTH))
    h = history_from_states(model, t, s)
    f, frac, mig = _mass_terms(model, s)
    r, v = h.r_CN_N, h.v_CN_N
    a = semi_major_axis(MU_EARTH, r, v)
    rise = a[-1] - a[0]
    rn = np.linalg.norm(r, axis=1)
    full = simpson(2.0 * a**2 * (np.sum(r * mig, axis=1) / rn**3 + np.sum(v * (f + frac), axis=1) / MU_EARTH), x=t)
    assert rise == pytest.approx(full, rel=1e-11)
    textbook = simpson(2.0 * a**2 * np.sum(v * f, axis=1) / MU_EARTH, x=t)
    assert rise == pytest.approx(textbook, rel=1e-7)
    v_hat = v / np.linalg.norm(v, axis=1, keepdims=True)
    dv_t = simpson(np.sum(f * v_hat, axis=1), x=t)
    v0 = math.sqrt(MU_EARTH / a[0])
    assert rise == pytest.approx(1.0 / (2.0 / a[0] - (v0 + dv_t) ** 2 / MU_EARTH) - a[0], rel=3e-3)
    assert rise == pytest.approx(2.0 * a[0] ** 1.5 / math.sqrt(MU_EARTH) * dv_t, rel=5e-2)


@pytest.mark.parametrize("damped", [False, True], ids=["undamped", "damped"])
def test_no_flow_conserves(damped):
    """Thruster removed (no thrust, no flow): a rigid spacecraft with slosh, tumbling in free
    space for 900 s. The angular momentum about the CoM is conserved to the RK4 truncation
    (dt 0.05 s against slosh periods ~10 s; measured 1.5e-10 relative, bound 1e-8), the
    energy too when undamped (a secular RK4 drift: measured 1.3e-7 at 900 s, 32x smaller at
    dt 0.025 s, so truncation and not a missing term; bound 1e-6), and with damping it only
    decreases; the mass does not change."""
    sc0 = series_spacecraft()
    pend = sc0.pendulum if damped else dataclasses.replace(sc0.pendulum, damping=0.0)
    smds = sc0.smds if damped else tuple(dataclasses.replace(x, c=0.0) for x in sc0.smds)
    sc = dataclasses.replace(sc0, thruster=None, pendulum=pend, smds=smds)
    model, t, s = _run(sc, 0.0, 100, (Z, Z, Z, np.array([0.01, -0.02, 0.015])))
    HE = [model.momentum_and_energy(y) for y in s]
    H = np.array([x for x, _ in HE])
    E = np.array([x for _, x in HE])
    assert np.linalg.norm(H - H[0], axis=1).max() / np.linalg.norm(H[0]) < 1e-8
    if damped:
        assert np.all(np.diff(E) < 0.0) and E[-1] < E[0] * (1.0 - 1e-6)
    else:
        assert np.abs(E - E[0]).max() / E[0] < 1e-6
    assert np.all(s[:, model.mass_index()] == s[0, model.mass_index()])
