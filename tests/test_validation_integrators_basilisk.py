"""Our engines against Basilisk's under each scheme of the integrator family (issue 14, item 3).

The RwPanels free flyer (scenarioCompareRwPanels at its defaults: both panels toward -x,
motor-driven wheels) on our BSM against Basilisk's ``spacecraft`` and on our MuJoCo engine
against ``MJScene``, each Basilisk engine stepped by the ``svIntegrator`` of the case's
scheme (:func:`dyncompare.reference.basilisk.check_integrator`), at the same step or macro
step and tolerance.

- Fixed steps (euler dt 0.02, rk2 0.05, rk4 0.1 s; 10 s): both engines agree with
  Basilisk's to round-off. Measured, over both engines: attitude <= 5.8e-16 rad, rate <=
  1.7e-16 rad/s, hinge angles <= 1.7e-16 rad, wheel speeds <= 4.4e-16 rad/s; the bounds are the round-off floors of
  tests/test_validation_basilisk.py (1e-13 rad, 1e-12 rad/s for the wheels) and 1e-14
  rad/s for the hub rate. A wrong scheme on either side leaves >= 1e-7 rad (checked).
- Adaptive (rkf45, rkf78), BSM: Basilisk exposes no step counts, so the accepted-step
  sequence is checked through the final state: it agrees to the same round-off bounds
  (measured, rkf45 1e-8 and rkf78 1e-10, macro 0.5 s, 30 s: attitude <= 8.5e-16 rad, rate
  <= 8.0e-17 rad/s, hinges <= 2.7e-16 rad, wheels <= 2.2e-15 rad/s),
  which a different sequence cannot (it leaves a difference of the size of the local
  errors, >= 1e-12 here: tests/test_integrator_basilisk.py).
- Adaptive, MuJoCo vs ``MJScene``: the same sequence, to the same round-off bounds
  (measured, same cases: attitude <= 2.7e-15 rad, rate <= 1.6e-16 rad/s, hinges <= 4.9e-16
  rad, wheels <= 8.0e-15 rad/s). It takes two of MJScene's semantics (bsk 2.12.1,
  ``MJScene::initializeDynamics`` and ``MJQPosStateData::propagateState``), both in our
  MuJoCo engine: (1) with a free body under an adaptive integrator, MJScene sets the
  relative tolerance of its qpos and qvel states to 0, so each component's tolerance is
  ``absTol`` alone (``relative_tolerance_off``); (2) its high-order attitude mode
  renormalizes the quaternion of every state it propagates, both trial solutions included,
  so the error test and every accepted sub-step see a unit quaternion
  (``projects_trial_steps``). Without (1) the sequences differ (3.3e-9 rad / hinges 1.7e-8
  rad at rkf45 1e-8, 2.6e-11 / 1.2e-10 rad at rkf78 1e-10, 30 s); with (1) alone the rates
  and hinges agree to round-off but the attitude keeps 1.7e-12 rad (rkf45), the
  un-normalized sub-steps' drift. Both are far above the bounds, so the test can fail.

Needs PyPI ``bsk==2.12.1``; skipped otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk reference tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare import metrics  # noqa: E402
from dyncompare.case import TimeGrid  # noqa: E402
from dyncompare.engines.mujoco import capi  # noqa: E402,F401  (our libmujoco loaded first, RTLD_LOCAL)
from dyncompare.jit import JIT_ENABLED  # noqa: E402
from dyncompare.reference import basilisk as B  # noqa: E402
from dyncompare.runner import run_case  # noqa: E402
from dyncompare.scenarios import compare_rw_panels as rw  # noqa: E402

pytestmark = [pytest.mark.basilisk, pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")]

#: round-off bounds (tests/test_validation_basilisk.py's free-floating floors; rate: 1e-14)
ROUND_OFF = {"attitude_rad": 1e-13, "rate_radps": 1e-14, "hinge_theta_rad": 1e-13, "wheel_speed_radps": 1e-12}
#: (scheme, step or macro step [s], tol, horizon [s])
SCHEMES = [("euler", 0.02, None, 10.0), ("rk2", 0.05, None, 10.0), ("rk4", 0.1, None, 10.0),
           ("rkf45", 0.5, 1e-8, 30.0), ("rkf78", 0.5, 1e-10, 30.0)]
PAIRS = {"bsm": "basilisk_bsm", "mujoco": "basilisk_mjscene"}


def rw_case(scheme: str, dt: float, tol, tf: float):
    base = rw.cases(rw.validate_parameters())["main"]
    return base.replace(integrator=scheme, tol=tol, grid=TimeGrid.from_horizon(dt, tf, None))


def differences(a, b) -> dict[str, float]:
    """Final-state differences of two trajectories (hub attitude, rate, hinges, wheels)."""
    fa, fb = a.final, b.final
    return {"attitude_rad": float(metrics.attitude_difference(fa.sigma_BN, fb.sigma_BN).max()),
            "rate_radps": float(np.abs(fa.omega_BN_B - fb.omega_BN_B).max()),
            "hinge_theta_rad": float(np.abs(fa.panel_theta - fb.panel_theta).max()),
            "wheel_speed_radps": float(np.abs(fa.wheel_speeds - fb.wheel_speeds).max())}


@pytest.fixture(scope="module")
def runs():
    """Every scheme on all four engines (one Basilisk build each)."""
    out = {}
    for scheme, dt, tol, tf in SCHEMES:
        out[scheme] = run_case(rw_case(scheme, dt, tol, tf), ["bsm", "basilisk_bsm", "mujoco", "basilisk_mjscene"])
    return out


#: (engine, scheme) pairs expected at round-off: every scheme on both engines
ROUND_OFF_PAIRS = [(e, s[0]) for e in PAIRS for s in SCHEMES]


@pytest.mark.parametrize("engine, scheme", ROUND_OFF_PAIRS)
def test_same_scheme_agrees_to_round_off(runs, scheme, engine):
    d = differences(runs[scheme][engine], runs[scheme][PAIRS[engine]])
    failures = {k: (v, ROUND_OFF[k]) for k, v in d.items() if not v <= ROUND_OFF[k]}
    assert not failures, f"{engine} {scheme} vs Basilisk: {failures}"


@pytest.mark.parametrize("engine", list(PAIRS))
def test_a_different_scheme_is_visible(runs, engine):
    """The control: Basilisk's Euler against our RK2 (and Basilisk's RK2 against our
    RK4) is far from round-off, so the builders really run the case's scheme."""
    steps = {s[0]: s for s in SCHEMES}
    for ours, theirs in (("rk2", "euler"), ("rk4", "rk2")):
        _, dt, _, tf = steps[ours]
        other = run_case(rw_case(theirs, dt, None, tf), [PAIRS[engine]])[PAIRS[engine]]
        assert differences(runs[ours][engine], other)["attitude_rad"] > 1e-7, (ours, theirs)


@pytest.mark.parametrize("scheme", ["rkf45", "rkf78"])
def test_mujoco_adaptive_within_tolerance(runs, scheme):
    tol = [s[2] for s in SCHEMES if s[0] == scheme][0]
    d = differences(runs[scheme]["mujoco"], runs[scheme]["basilisk_mjscene"])
    assert d["attitude_rad"] < 10.0 * tol and d["hinge_theta_rad"] < 100.0 * tol, d
    # both engines' own step counts are in the trajectory (Basilisk exposes none)
    counts = runs[scheme]["mujoco"].extras["step_counts"]
    assert counts.accepted >= 60 and counts.rhs_evaluations > 0


@pytest.mark.parametrize("scheme", ["rkf45", "rkf78"])
def test_mujoco_adaptive_takes_mjscenes_tolerances_and_projection(runs, scheme):
    """The two MJScene semantics that make the sequence the same are on in our MuJoCo
    engine (module docstring): every qpos/qvel component absolute-only, the quaternion
    renormalized on both trial solutions; the BSM keeps Basilisk's spacecraft semantics."""
    from dyncompare.runner import build_engine  # noqa: PLC0415

    case = rw_case(scheme, 0.5, 1e-8, 1.0)
    mj, bsm = build_engine(case, "mujoco"), build_engine(case, "bsm")
    off = mj.relative_tolerance_off()
    assert off is not None and off.all() and off.size == len(mj.state_names())
    assert mj.projects_trial_steps()
    assert bsm.relative_tolerance_off() is None and not bsm.projects_trial_steps()


def test_options_basilisk_cannot_run_are_refused():
    case = rw_case("rkf45", 0.5, 1e-8, 1.0)
    with pytest.raises(ValueError, match="extrapolate"):
        B.build_spacecraft(case.replace(extrapolate=True))
    with pytest.raises(ValueError, match="extrapolate"):
        B.build_mjscene(case.replace(extrapolate=True))
    with pytest.raises(ValueError, match="error_norm"):
        B.build_spacecraft(case.replace(error_norm="components"))
    # one norm per component is MJScene's own grouping: accepted, identical
    a = B.run_mjscene(case)
    b = B.run_mjscene(case.replace(error_norm="components"))
    np.testing.assert_array_equal(a.final.sigma_BN, b.final.sigma_BN)


def test_rk4_is_the_default_build():
    """A case's default integrator is rk4: the builders still make svIntegratorRK4."""
    case = rw_case("rk4", 0.1, None, 1.0)
    run = B.build_spacecraft(case)
    assert type(run.handles["integrator"]).__name__ == "svIntegratorRK4"
    run = B.build_spacecraft(rw_case("rkf78", 0.5, 1e-9, 1.0))
    assert type(run.handles["integrator"]).__name__ == "svIntegratorRKF78"
    assert run.handles["integrator"].relTol == 1e-9 and run.handles["integrator"].absTol == 1e-9
