"""The Basilisk reference adapter reproduces the [Basilisk] figures of scenarios.md.

Needs PyPI ``bsk==2.12.1`` (``pip install -e .[basilisk]``); skipped otherwise. Basilisk is
the reference, not one of the compared engines. Which figures are deterministic and which
are round-off dominated (and so only reproducible as a band) is noted per test.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import sys

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk reference tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare.attitude import relative_principal_angle  # noqa: E402
from dyncompare.case import Case, InitialState, Inputs, TimeGrid, as_gravity  # noqa: E402
from dyncompare.engines.mujoco.model import (  # noqa: E402
    model_differences,
    multibody_model,
    multibody_spec,
    panel_joint_name,
    point_mass_model,
    spec_to_xml,
)
from dyncompare.orbits import MU_EARTH  # noqa: E402
from dyncompare.reference import basilisk as B  # noqa: E402
from dyncompare.reference import basilisk_scenarios as S  # noqa: E402
from dyncompare.reference import validation as V  # noqa: E402
from dyncompare.runner import run_case  # noqa: E402
from dyncompare.scenarios import compare_orbit, compare_orbit_multibody  # noqa: E402
from dyncompare.scenarios.common import initial_orbit_state  # noqa: E402
from dyncompare.spacecraft.description import HingedPanel, Hub, ReactionWheel, Spacecraft  # noqa: E402

pytestmark = pytest.mark.basilisk

REF = S.BASILISK_REFERENCE_FIGURES
OMEGA0 = np.array([0.010, -0.020, 0.015])
R0, V0 = initial_orbit_state(MU_EARTH)
ZERO = np.zeros(3)


def rel(a, b):
    return abs(a - b) / abs(b)


def _multibody_case(extended: bool) -> Case:
    """The default scenarioCompareOrbitMultibody case of one regime (the spacecraft, its
    12 deg panels and wheel torques, OMEGA0, the default orbit R0, V0)."""
    return compare_orbit_multibody.cases(compare_orbit_multibody.validate_parameters())[
        "extended" if extended else "compact"]


def _case(sc, mu, r0, v0, omega0, dt, n_steps, record_every, *, wheel_speeds=None, wheel_torque=None,
          hinge_theta=None, hinge_theta_dot=None, torque_B=None, translational_only=False) -> Case:
    """A case from the spacecraft and the former adapter arguments (initial system-CoM
    state, identity attitude, constant inputs, the grid)."""
    init = InitialState(r0, v0, omega_BN_B=omega0, wheel_speeds=wheel_speeds, hinge_theta=hinge_theta,
                        hinge_theta_dot=hinge_theta_dot)
    inputs = Inputs.build(len(sc.wheels), len(sc.panels), wheel_torque=wheel_torque, torque_B=torque_B)
    return Case(sc, init, TimeGrid(dt, n_steps, record_every), as_gravity(mu), inputs,
                translational_only=translational_only)


def _on(case: Case, mu, r0, v0, omega0, dt, n_steps, record_every) -> Case:
    """``case`` with another gravity, initial CoM state and rate, and grid."""
    init = InitialState(r0, v0, omega_BN_B=omega0, wheel_speeds=case.initial.wheel_speeds,
                        hinge_theta=case.initial.hinge_theta, hinge_theta_dot=case.initial.hinge_theta_dot)
    return case.replace(gravity=as_gravity(mu), initial=init, grid=TimeGrid(dt, n_steps, record_every))


def _basilisk_scenario(module, **overrides):
    """``S.basilisk_summary`` with the trajectories kept: the scenario's cases on Basilisk's
    engines, summarized by the scenario's own ``summarize``; ``summary[label]["bsm"]`` /
    ``["mujoco"]`` are the Basilisk trajectories (one-case scenarios: ``summary["bsm"]``)."""
    p = module.validate_parameters(**overrides)
    cases = module.cases(p)
    trajectories = {}
    for label, case in cases.items():
        ran = run_case(case, [S.BASILISK_ENGINE[e] for e in case.engines])
        trajectories[label] = {e: ran[S.BASILISK_ENGINE[e]] for e in case.engines}
    summary = module.summarize(p, cases, trajectories)
    for label, tr in trajectories.items():
        block = summary if len(trajectories) == 1 else summary[label]
        block.update(tr)
        block["runtime_bsm_s"] = tr["bsm"].runtime_s
        block["runtime_mujoco_s"] = tr["mujoco"].runtime_s
    return summary


# ------------------------------------------------------------------------------------
# the full-horizon reference figures (about 12 s in all)
# ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def orbit():
    return _basilisk_scenario(compare_orbit)


@pytest.fixture(scope="module")
def multibody():
    return _basilisk_scenario(compare_orbit_multibody)


@pytest.fixture(scope="module")
def compact(multibody):
    return multibody["compact"]


@pytest.fixture(scope="module")
def extended(multibody):
    return multibody["extended"]


def test_installed_version():
    assert B.BASILISK_VERSION == B.EXPECTED_BASILISK_VERSION


def test_scenario_orbit_figures(orbit):
    ref = REF["scenarioCompareOrbit"]
    assert orbit["n_samples"] == ref["n_samples"] == 195
    assert orbit["tf_s"] == ref["tf_s"]
    np.testing.assert_allclose(orbit["bsm"].t_s, np.arange(195) * 60.0)
    # RK4 truncation: deterministic
    assert rel(orbit["bsm_vs_kepler_max_m"], ref["bsm_vs_kepler_max_m"]) < 2e-4
    assert rel(orbit["mujoco_vs_kepler_max_m"], ref["mujoco_vs_kepler_max_m"]) < 2e-4
    assert rel(orbit["bsm_energy_drift"], ref["bsm_energy_drift"]) < 5e-3
    assert rel(orbit["mujoco_energy_drift"], ref["mujoco_energy_drift"]) < 5e-3
    # the two engines integrate the same ODE: round-off (measured 5.19e-8, figure 5.2e-8)
    assert rel(orbit["cross_engine_position_max_m"], ref["cross_engine_position_max_m"]) < 0.02
    assert orbit["bsm"].sigma_BN is None and orbit["mujoco"].sigma_BN is None
    # the reproduction module computes the same summary
    shown = S.scenario_orbit()
    for key in ref:
        if not key.startswith("runtime"):
            assert shown[key] == orbit[key], key


def test_compact_figures(compact):
    ref = REF["scenarioCompareOrbitMultibody"]["compact"]
    assert compact["n_samples"] == ref["n_samples"] == 98
    np.testing.assert_allclose(compact["bsm"].t_s, np.arange(98) * 60.0)
    assert rel(compact["bsm_vs_kepler_max_m"], ref["bsm_vs_kepler_max_m"]) < 0.01
    assert rel(compact["mujoco_vs_kepler_max_m"], ref["mujoco_vs_kepler_max_m"]) < 0.01
    assert rel(compact["cross_engine_orbit_max_m"], ref["cross_engine_orbit_max_m"]) < 0.02
    # round-off floor of MuJoCo's gyroscopic bias at orbital speed: 3.1e-5 (1e-4 after a
    # 1e-15 rad/s change of omega0); reproduced because the run is bit-identical to
    # Basilisk's scenario script on this platform kind (else expect 1e-5..3e-4)
    assert rel(compact["cross_engine_attitude_max_rad"], ref["cross_engine_attitude_max_rad"]) < 0.02
    assert rel(compact["cross_engine_wheel_speed_max_radps"], ref["cross_engine_wheel_speed_max_radps"]) < 0.02


def test_extended_figures(extended):
    ref = REF["scenarioCompareOrbitMultibody"]["extended"]
    assert extended["n_samples"] == ref["n_samples"] == 98
    # the gravity-gradient model difference: physics, not round-off
    assert rel(extended["cross_engine_attitude_max_rad"], ref["cross_engine_attitude_max_rad"]) < 1e-3
    assert rel(extended["cross_engine_wheel_speed_max_radps"], ref["cross_engine_wheel_speed_max_radps"]) < 0.01
    # The CoM orbit metrics are round-off dominated with offset panels: under 1e-15..1.6e-14
    # rad/s changes of omega0 they spread over 1.50-1.66e-6 (BSM vs Kepler), 0.42-2.7e-6
    # (MJScene vs Kepler) and 1.0e-7-1.55e-6 m (cross). They match the figures only
    # because the runs are bit-identical to Basilisk's own scenario script, which needs
    # theta0 = 12 * (pi/180) (Basilisk's D2R; (12*pi)/180 is 1 ulp off) and the same
    # libm/CPU kind as the reference machine; elsewhere expect values inside those bands.
    assert rel(extended["bsm_vs_kepler_max_m"], ref["bsm_vs_kepler_max_m"]) < 0.01
    assert rel(extended["mujoco_vs_kepler_max_m"], ref["mujoco_vs_kepler_max_m"]) < 0.01
    assert rel(extended["cross_engine_orbit_max_m"], ref["cross_engine_orbit_max_m"]) < 0.01
    # the panels stay outboard and the hinge angles bounded
    assert np.all(np.abs(extended["bsm"].panel_theta) < 0.5)
    np.testing.assert_allclose(extended["bsm"].panel_theta, extended["mujoco"].panel_theta, atol=0.05)


def test_full_orbit_runtimes(compact, extended, orbit):
    """Runtime is machine specific; only check it is measured and sane (< 10x figure)."""
    for res, key in ((compact, "compact"), (extended, "extended")):
        ref = REF["scenarioCompareOrbitMultibody"][key]
        assert 0 < res["runtime_bsm_s"] < 10 * ref["runtime_bsm_s"]
        assert 0 < res["runtime_mujoco_s"] < 10 * ref["runtime_mujoco_s"]
    assert 0 < orbit["runtime_bsm_s"] < 1.0 and 0 < orbit["runtime_mujoco_s"] < 1.0


# ------------------------------------------------------------------------------------
# short-horizon checks
# ------------------------------------------------------------------------------------


def test_com_and_hub_origin_conversion():
    """physics.md section 1 (BSM) and 7.8 (MJScene): CoM in, CoM out; hub origin = CoM - c."""
    case = _on(_multibody_case(True), MU_EARTH, R0, V0, OMEGA0, 0.1, 0, 1)
    sc, theta0 = case.spacecraft, case.initial.hinge_theta
    m, pts = sc.body_mass_distribution(theta0)
    np.testing.assert_allclose(pts[1], [1.973777, 0.0, 0.249494], atol=1e-6)
    np.testing.assert_allclose(pts[2], [-1.973777, 0.0, 0.249494], atol=1e-6)
    assert m.sum() == 700.0
    c_bsm = sc.system_com_B(theta0)
    c_mj = sc.system_com_B(theta0, include_wheels=True)
    np.testing.assert_allclose(c_bsm, [0.0, 0.0, 0.035642], atol=1e-6)
    assert 0 < np.linalg.norm(c_mj - c_bsm) < 1e-9  # the 3e-6 kg of MuJoCo wheels

    r_B, v_B, c = B.mjscene_initial_hub_state(case)
    np.testing.assert_array_equal(c, c_mj)
    np.testing.assert_array_equal(r_B, R0 - c_mj)
    np.testing.assert_array_equal(v_B, V0 - np.cross(OMEGA0, c_mj))

    bsm = B.run_spacecraft(case)
    mj = B.run_mjscene(case)
    for tr, cc in ((bsm, c_bsm), (mj, c_mj)):
        assert tr.t_s.tolist() == [0.0]
        assert np.abs(tr.r_CN_N[0] - R0).max() < 1e-8  # 7e6 m: a few ulp
        assert np.abs(tr.v_CN_N[0] - V0).max() < 1e-11
        assert np.abs(tr.extras["r_BN_N"][0] - (R0 - cc)).max() < 1e-8
        assert np.abs(tr.extras["v_BN_N"][0] - (V0 - np.cross(OMEGA0, cc))).max() < 1e-11
        np.testing.assert_allclose(tr.panel_theta[0], [12 * math.pi / 180] * 2, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(mj.extras["r_BN_N"][0], R0 - c_mj)


def test_mjcf_panel_and_wheel_frames_match_bsm_convention():
    """MuJoCo bodies of the generated MJCF sit where the BSM description puts them, for
    the scenario panels (quat "0 0 0 1" on the +x panel) and a skewed hinge frame."""
    mujoco = pytest.importorskip("mujoco")
    skew = _rotation([0.3, -0.5, 0.8], 0.7)
    sc = Spacecraft(
        Hub(600.0, [400.0, 380.0, 360.0], r_BcB_B=[0.01, -0.02, 0.03]),
        (ReactionWheel("w", [1.0, 2.0, -0.5], 0.08, 0.05, 1e-6),),
        _multibody_case(True).spacecraft.panels
        + (HingedPanel("skew", 20.0, [5.0, 4.0, 3.0], 0.7, 10.0, 1.0, [0.1, 0.6, -0.2], skew),),
    )
    model = mujoco.MjModel.from_xml_string(B.mjcf_from_spacecraft(sc))
    body = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)  # noqa: E731
    plus_x, minus_x = sc.panels[0].name, sc.panels[1].name  # the scenario's +x and -x panels
    np.testing.assert_array_equal(model.body_pos[body(plus_x)], [0.8, 0.0, 0.0])
    np.testing.assert_array_equal(model.body_quat[body(plus_x)], [0.0, 0.0, 0.0, 1.0])  # 180 deg about z
    np.testing.assert_array_equal(model.body_pos[body(minus_x)], [-0.8, 0.0, 0.0])
    np.testing.assert_array_equal(model.body_quat[body(minus_x)], [1.0, 0.0, 0.0, 0.0])
    data = mujoco.MjData(model)
    thetas = [0.21, -0.4, 0.3]
    for p, th in zip(sc.panels, thetas):
        data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, panel_joint_name(p.name))]] = th
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    for p, th in zip(sc.panels, thetas):
        bid = body(p.name)
        np.testing.assert_allclose(data.xipos[bid], p.r_SB_B(th), atol=1e-13)
        # body frame = S: x_B = R x_S, i.e. R = [SB]^T
        np.testing.assert_allclose(data.xmat[bid].reshape(3, 3), p.dcm_SB(th).T, atol=1e-13)
        # hinge axis = s2
        jid = model.body_jntadr[bid]
        np.testing.assert_allclose(data.xaxis[jid], p.dcm_SB(th)[1], atol=1e-13)
        # inertia about the panel CoM in B axes
        R = data.ximat[bid].reshape(3, 3)
        np.testing.assert_allclose(R @ np.diag(model.body_inertia[bid]) @ R.T, p.inertia_S_B(th), atol=1e-12)
    hub = body("hub")
    np.testing.assert_allclose(data.xipos[hub], sc.hub.r_BcB_B, atol=1e-15)
    wid = body("w")
    R = data.ximat[wid].reshape(3, 3)
    np.testing.assert_allclose(R @ np.diag(model.body_inertia[wid]) @ R.T, sc.wheels[0].inertia_B, atol=1e-14)
    np.testing.assert_allclose(data.xaxis[model.body_jntadr[wid]], sc.wheels[0].spin_axis_B, atol=1e-15)
    np.testing.assert_allclose(model.body_subtreemass[hub], 600 + 1e-6 + 120.0)


def _compare_free_floating(case, n=1000, dt=0.02, every=50):
    case = _on(case, 0.0, ZERO, ZERO, OMEGA0, dt, n, every)
    b = B.run_spacecraft(case)
    m = B.run_mjscene(case)
    assert b.n_samples == m.n_samples == n // every + 1
    return {
        "attitude": relative_principal_angle(b.sigma_BN, m.sigma_BN).max(),
        "omega": np.abs(b.omega_BN_B - m.omega_BN_B).max(),
        "wheels": np.abs(b.wheel_speeds - m.wheel_speeds).max(),
        "theta": np.abs(b.panel_theta - m.panel_theta).max(),
        "theta_dot": np.abs(b.panel_theta_dot - m.panel_theta_dot).max(),
        "r_C": np.abs(b.r_CN_N - m.r_CN_N).max(),
        "v_C": np.abs(b.v_CN_N - m.v_CN_N).max(),
    }


def test_free_floating_engines_agree():
    """scenarioCompareRwPanels-like (no gravity, 20 s): the engines agree up to the model
    difference of the 1e-6 kg MuJoCo wheels (hinge angles ~5e-10 rad, independent of dt)."""
    d = _compare_free_floating(_multibody_case(True))
    assert d["attitude"] < 1e-10 and d["omega"] < 1e-11 and d["wheels"] < 1e-11
    assert d["theta"] < 3e-9 and d["theta_dot"] < 3e-9
    assert d["r_C"] < 1e-12 and d["v_C"] < 1e-13


def test_free_floating_skewed_geometry_agrees_to_round_off():
    """With negligible wheel masses the two Basilisk engines agree to round-off also for
    skewed wheel axes, a skewed hinge frame, a hinge rate at t = 0, a non-diagonal hub
    inertia and an offset hub CoM: the MJCF conventions match the Basilisk effectors."""
    base = _multibody_case(True)
    sc = Spacecraft(
        Hub(600.0, [[400.0, 3.0, -2.0], [3.0, 380.0, 1.0], [-2.0, 1.0, 360.0]], r_BcB_B=[0.02, -0.01, 0.03]),
        (
            ReactionWheel("a", [1.0, 1.0, 0.0], 0.08, 0.04, 1e-12),
            ReactionWheel("b", [0.0, 1.0, -1.0], 0.08, 0.04, 1e-12),
            ReactionWheel("c", [0.2, -0.3, 1.0], 0.08, 0.04, 1e-12),
        ),
        base.spacecraft.panels
        + (HingedPanel("skew", 20.0, [5.0, 4.0, 3.0], 0.7, 40.0, 2.0, [0.1, 0.6, -0.2],
                       _rotation([0.3, -0.5, 0.8], 0.7)),),
    )
    theta0 = list(base.initial.hinge_theta)
    case = _case(sc, 0.0, ZERO, ZERO, OMEGA0, 0.02, 0, 1, wheel_speeds=[5.0, 0.0, -3.0],
                 wheel_torque=[0.01, -0.02, 0.005], hinge_theta=theta0 + [0.2], hinge_theta_dot=[0.0, 0.0, 0.05])
    d = _compare_free_floating(case)
    assert d["attitude"] < 1e-12 and d["omega"] < 1e-13 and d["wheels"] < 1e-12
    assert d["theta"] < 1e-12 and d["theta_dot"] < 1e-12
    assert d["r_C"] < 1e-12 and d["v_C"] < 1e-13
    # the principal frames of the non-diagonal tensors are ours (numpy eigh), bit for bit
    mujoco = pytest.importorskip("mujoco")
    assert model_differences(mujoco.MjModel.from_xml_string(B.mjcf_from_spacecraft(sc)), multibody_model(sc)) == []


def _random_spacecraft(n):
    rng = np.random.default_rng(2026)
    out = []
    for _ in range(n):
        ps = V.random_parameter_set(rng)["scenarioCompareOrbitMultibody"]
        p = compare_orbit_multibody.validate_parameters(**ps)
        out.append(compare_orbit_multibody.cases(p)["extended"].spacecraft)
    return out


def test_mjscene_model_is_our_mujoco_model():
    """MJScene is built from our MuJoCo engine's own spec: its MJCF compiles to a model
    bit-identical to ours in every numeric array (defaults, randomized, a skewed
    geometry, the point mass). MuJoCo's default 6-digit XML would not: on randomized
    parameters it rounds masses, inertias, poses and springs (1e-8..1e-3 relative)."""
    mujoco = pytest.importorskip("mujoco")
    crafts = [_multibody_case(False).spacecraft, _multibody_case(True).spacecraft, *_random_spacecraft(3)]
    for sc in crafts:
        ours = multibody_model(sc)
        xml = B.mjcf_from_spacecraft(sc)
        assert model_differences(mujoco.MjModel.from_xml_string(xml), ours) == []
        six = mujoco.MjModel.from_xml_string(spec_to_xml(multibody_spec(sc), full_precision=False))
        assert model_differences(six, ours) != []  # at least body_iquat (the wheel frames)
    for sc in crafts[2:]:
        six = mujoco.MjModel.from_xml_string(spec_to_xml(multibody_spec(sc), full_precision=False))
        rounded = {d.split(":")[0] for d in model_differences(six, multibody_model(sc))}
        assert {"body_mass", "body_inertia", "jnt_stiffness"} <= rounded
    mass, inertia = 1234.5678901234, [900.123456789, 800.98765432, 600.5]
    xml = B.mjcf_point_mass(mass, inertia)
    assert model_differences(mujoco.MjModel.from_xml_string(xml), point_mass_model(mass, inertia)) == []
    # the names MJScene looks up are the engine's
    sc = crafts[1]
    m = mujoco.MjModel.from_xml_string(B.mjcf_from_spacecraft(sc))
    J, A, BODY = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_BODY
    names = [(BODY, "hub"), (J, "hub_free")]
    names += [(BODY, w.name) for w in sc.wheels] + [(J, f"{w.name}_spin") for w in sc.wheels]
    names += [(A, f"{w.name}_motor") for w in sc.wheels]
    names += [(BODY, p.name) for p in sc.panels] + [(J, f"{p.name}_hinge") for p in sc.panels]
    for obj, name in names:
        assert mujoco.mj_name2id(m, obj, name) >= 0, name


def test_wheel_torque_acts_from_t0_and_transverse_inertia_is_unused():
    """One wheel about x, hub at rest, no gravity: omega_x = -u t / I_core,x and
    Omega = u t (1/Js + 1/I_core,x) exactly (linear in t, so RK4 is exact); a lag of the
    command would show at the first step."""
    u, js, ic = 0.03, 0.08, 400.0
    sc = Spacecraft(Hub(600.0, [ic, 380.0, 360.0]), (ReactionWheel("rw_x", [1, 0, 0], js, 0.04, 1e-6),))
    case = _case(sc, 0.0, ZERO, ZERO, ZERO, 0.1, 10, 1, wheel_torque=[u])
    t = np.arange(11) * 0.1
    for run in (B.run_spacecraft, B.run_mjscene):
        tr = run(case)
        np.testing.assert_allclose(tr.wheel_speeds[:, 0], u * t * (1 / js + 1 / ic), rtol=1e-12, atol=1e-16)
        np.testing.assert_allclose(tr.omega_BN_B[:, 0], -u * t / ic, rtol=1e-12, atol=1e-18)
    # the balanced model never reads Jt/Jg: factory Js/2 and the description's jt agree bitwise
    case = _on(_multibody_case(True), MU_EARTH, R0, V0, OMEGA0, 0.1, 200, 50)
    a = B.run_spacecraft(case, wheel_transverse="factory")
    b = B.run_spacecraft(case, wheel_transverse="description")
    for name in ("r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta", "panel_theta_dot"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_external_torque_bsm_attitude_independent_of_orbit():
    """scenarioCompareTorque: the BSM attitude is bit-identical orbiting and at rest; the
    MJScene torque actuator gives the same motion at rest."""
    sc = Spacecraft(Hub(750.0, [900.0, 800.0, 600.0]))
    w0 = [0.02, -0.01, 0.03]
    torque = [0.2, -0.3, 0.4]
    rest_case = _case(sc, 0.0, ZERO, ZERO, w0, 0.1, 1000, 10, torque_B=torque)
    orbiting = B.run_spacecraft(_case(sc, MU_EARTH, R0, V0, w0, 0.1, 1000, 10, torque_B=torque))
    at_rest = B.run_spacecraft(rest_case)
    np.testing.assert_array_equal(orbiting.sigma_BN, at_rest.sigma_BN)
    np.testing.assert_array_equal(orbiting.omega_BN_B, at_rest.omega_BN_B)
    mj = B.run_mjscene(rest_case)
    assert relative_principal_angle(at_rest.sigma_BN, mj.sigma_BN).max() < 1e-8
    assert np.abs(at_rest.omega_BN_B - mj.omega_BN_B).max() < 1e-12
    # the torque changed the rate
    assert np.abs(at_rest.omega_BN_B[-1] - w0).max() > 1e-2


def test_recording_grid_and_final_state_only():
    base = _multibody_case(True)
    for run in (B.run_spacecraft, B.run_mjscene):
        full = run(_on(base, MU_EARTH, R0, V0, OMEGA0, 0.1, 300, 100))
        last = run(_on(base, MU_EARTH, R0, V0, OMEGA0, 0.1, 300, 0))
        assert full.t_s.tolist() == [0.0, 10.0, 20.0, 30.0]
        assert last.t_s.tolist() == [30.0]
        for name in ("r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta", "panel_theta_dot"):
            np.testing.assert_array_equal(getattr(last, name)[0], getattr(full, name)[-1])
            np.testing.assert_array_equal(getattr(full.final, name), getattr(last, name))
        # the end of the horizon off the sampling grid: only in ``final``
        off = run(_on(base, MU_EARTH, R0, V0, OMEGA0, 0.1, 250, 100))
        assert off.t_s.tolist() == [0.0, 10.0, 20.0] and off.final.t_s.tolist() == [25.0]
        for name in ("r_CN_N", "sigma_BN", "wheel_speeds", "panel_theta"):
            np.testing.assert_array_equal(getattr(off, name), getattr(full, name)[:3])
        assert not np.array_equal(off.final.r_CN_N[0], full.r_CN_N[2])
        assert full.wheel_speeds.shape == (4, 3) and full.panel_theta.shape == (4, 2)
        assert np.all(np.sum(full.sigma_BN**2, axis=1) <= 1.0)
        assert full.runtime_s > 0
    assert full.engine == "basilisk_mjscene"
    pm = B.run_mjscene_point_mass(_point_mass_case(10.0, 12, 6))
    np.testing.assert_allclose(pm.t_s, [0.0, 60.0, 120.0])
    np.testing.assert_array_equal(pm.r_CN_N[0], R0)


def test_argument_checks():
    sc = _multibody_case(False).spacecraft
    with pytest.raises(ValueError, match="translational_only"):
        _case(sc, MU_EARTH, R0, V0, OMEGA0, 10.0, 1, 1, translational_only=True)
    case = _on(_multibody_case(False), MU_EARTH, R0, V0, OMEGA0, 0.1, 1, 1)
    with pytest.raises(ValueError, match="dt"):
        B.build_spacecraft(case, TimeGrid(0.0, 1, 1))
    with pytest.raises(ValueError, match="record_every"):
        B.build_mjscene(case, TimeGrid(0.1, 1, -1))
    with pytest.raises(ValueError, match="mu"):
        _on(case, -1.0, R0, V0, OMEGA0, 0.1, 1, 1)
    uniform = dataclasses.replace(case, options=case.options.replace(mujoco_gravity="uniform"))
    for build in (B.build_spacecraft, B.build_mjscene):
        with pytest.raises(ValueError, match="options.*mujoco_gravity=uniform"):
            build(uniform)
    run = B.build_mjscene_point_mass(_point_mass_case(10.0, 1, 1))
    run.execute()
    with pytest.raises(RuntimeError):
        run.execute()


def test_worker_subprocess_is_bit_identical(monkeypatch):
    """MJScene runs move to a worker process when another libmujoco is global in this
    process (see the module docstring); the worker returns the same numbers."""
    args = (_on(_multibody_case(True), MU_EARTH, R0, V0, OMEGA0, 0.1, 200, 50),)
    here = B.run_spacecraft(*args)
    there = B._run_in_worker("build_spacecraft", args, {})
    for name in ("t_s", "r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta", "panel_theta_dot"):
        np.testing.assert_array_equal(getattr(here, name), getattr(there, name))
        np.testing.assert_array_equal(getattr(here.final, name), getattr(there.final, name))
    assert there.runtime_s > 0
    if B.mjscene_in_process():
        a = B.run_mjscene(*args)
        monkeypatch.setenv("DYNCOMPARE_BASILISK_ISOLATE", "1")
        run = B.build_mjscene(*args)
        assert run.info.get("isolated")
        b = run.execute()
        for name in ("r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds", "panel_theta"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_import_error_names_the_install_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "Basilisk", None)
    monkeypatch.delitem(sys.modules, "dyncompare.reference.basilisk")
    with pytest.raises(ImportError, match=r"pip install -e \.\[basilisk\].*bsk==2\.12\.1"):
        importlib.import_module("dyncompare.reference.basilisk")
    monkeypatch.undo()
    assert importlib.import_module("dyncompare.reference.basilisk") is B


# ------------------------------------------------------------------------------------


def _point_mass_case(dt, n_steps, record_every) -> Case:
    """scenarioCompareOrbit's point mass (750 kg, inertia 900/800/600 kg m^2) on the default orbit."""
    return _case(Spacecraft(Hub(750.0, [900.0, 800.0, 600.0])), MU_EARTH, R0, V0, ZERO, dt, n_steps, record_every,
                 translational_only=True)


def _rotation(axis, angle):
    """A proper rotation matrix (DCM of a frame rotated by ``angle`` about ``axis``)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return (np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K).T

