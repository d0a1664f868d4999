"""The two engines against each other: same physics, same answer (to round-off)."""

import mujoco
import numpy as np
import pytest

from conftest import make_case
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco.model import multibody_model
from dyncompare.metrics import attitude_difference, position_difference
from dyncompare.runner import run_case
from dyncompare.scenarios import compare_orbit
from dyncompare.scenarios import compare_rw_panels as rw


def orbit_runs(**overrides):
    """Both engines on scenarioCompareOrbit's case."""
    return run_case(compare_orbit.cases(compare_orbit.validate_parameters(**overrides))["main"])


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"dt": 20.0, "n_orbits": 1.0},
        {"semi_major_axis_m": 9000e3, "eccentricity": 0.3, "inclination_deg": 80.0, "true_anomaly_deg": 10.0,
         "n_orbits": 1.0},
    ],
)
def test_orbit_engines_agree(overrides):
    out = orbit_runs(**overrides)
    bsm, mj = out["bsm"], out["mujoco"]
    assert position_difference(bsm.r_CN_N, mj.r_CN_N).max() < 1e-6


def test_orbit_error_scales_as_dt4():
    from dyncompare.scenarios.common import kepler_truth, orbit_elements

    errors = {}
    for dt in (40.0, 20.0, 10.0):
        p = compare_orbit.validate_parameters(dt=dt, record_dt=120.0, n_orbits=1.0)
        for name, traj in orbit_runs(**p).items():
            truth = kepler_truth(p["mu"], orbit_elements(p), traj.t_s)
            errors[name, dt] = position_difference(traj.r_CN_N, truth.r_CN_N).max()
    for name in ("bsm", "mujoco"):
        for a, b in ((40.0, 20.0), (20.0, 10.0)):
            assert 13 < errors[name, a] / errors[name, b] < 19, errors


def test_multibody_free_floating_engines_agree_to_round_off():
    """Free floating with damping and motor torques, 120 s at dt = 0.02 s: hub attitude,
    rates, wheel speeds and hinge angles agree below 1e-9 (the only model difference is
    the 3e-6 kg of MuJoCo wheel bodies, a relative 4e-9 of the mass)."""
    case = rw.cases(rw.validate_parameters())["main"]
    assert (case.grid.dt, case.grid.n_steps, case.grid.record_every) == (0.02, 6000, 25)
    out = run_case(case)
    b, m = out["bsm"], out["mujoco"]
    assert attitude_difference(b.sigma_BN, m.sigma_BN).max() < 1e-9
    assert np.abs(b.omega_BN_B - m.omega_BN_B).max() < 1e-9
    assert np.abs(b.wheel_speeds - m.wheel_speeds).max() < 1e-9
    assert np.abs(b.panel_theta - m.panel_theta).max() < 1e-9
    assert np.abs(b.panel_theta_dot - m.panel_theta_dot).max() < 1e-9
    # the wheels did spin up and the panels did move: the comparison is not vacuous
    assert np.abs(b.wheel_speeds[-1]).min() > 1.0 and np.ptp(b.panel_theta[:, 0]) > 0.1


@pytest.mark.parametrize("theta_deg", [12.0, -30.0, 55.0])
def test_bsm_mass_properties_equal_mujoco_model(theta_deg):
    """System mass, CoM from B and inertia about B of the BSM equal those of the compiled
    MuJoCo model in the same configuration (wheel bodies: 3e-6 kg at B)."""
    case = make_case(True, panel_theta0_deg=theta_deg, omega0_B=[0.0, 0.0, 0.0])
    sc = case.spacecraft
    engine = BsmEngine(case)
    y = engine.initial_state()
    y[0:3] = 0.0
    m_b, c_b, _, I_b, _ = engine.mass_properties(y)
    model = multibody_model(sc)
    data = mujoco.MjData(model)
    for k, p in enumerate(sc.panels):  # set the hinge angles by joint name
        data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, _panel_joint(model, p.name))]] = case.initial.hinge_theta[k]
    mujoco.mj_kinematics(model, data)
    masses = model.body_mass[1:]
    m_mj = masses.sum()
    c_mj = (masses[:, None] * data.xipos[1:]).sum(axis=0) / m_mj
    I_mj = np.zeros((3, 3))
    for i in range(1, model.nbody):
        R = data.ximat[i].reshape(3, 3)
        r = data.xipos[i]
        I_mj += R @ np.diag(model.body_inertia[i]) @ R.T + model.body_mass[i] * (r @ r * np.eye(3) - np.outer(r, r))
    assert m_mj == pytest.approx(m_b + 3e-6, rel=1e-14)
    np.testing.assert_allclose(c_mj, c_b * m_b / m_mj, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(I_mj, I_b, rtol=1e-12, atol=1e-10)


def _panel_joint(model, panel_name):
    from dyncompare.engines.mujoco.model import panel_joint_name

    return panel_joint_name(panel_name)
