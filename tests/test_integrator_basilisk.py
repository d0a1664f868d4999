"""The adaptive loop against Basilisk's own svIntegratorRKF45 / svIntegratorRKF78.

The same wheel-and-panel spacecraft, stepped by our BSM engine through
:func:`~dyncompare.integrator.propagate_adaptive` (one error norm per Basilisk state
vector) and by Basilisk's back-substitution spacecraft with its adaptive integrator at
the same task period and tolerance. Our BSM kernel and Basilisk's differ by round-off
(their RK4 runs agree to ~1e-17 rad/s free floating, ~3e-16 in orbit, not bit for bit),
so the adaptive runs can only agree to that level -- and they do only if every accept /
reject decision and every step size is the same: a different sequence leaves a
difference of the size of the local errors (>= 1e-12 here, 50x the bound at least), which the control runs
(local extrapolation, a 2x tolerance) show.

Needs PyPI ``bsk==2.12.1``; skipped otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk reference tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare.integrator import propagate_adaptive, propagate_fixed_step  # noqa: E402
from dyncompare.jit import JIT_ENABLED  # noqa: E402
from dyncompare.reference import basilisk as B  # noqa: E402
from dyncompare.runner import build_engine  # noqa: E402
from dyncompare.scenarios import compare_orbit_multibody as om  # noqa: E402
from dyncompare.scenarios import compare_rw_panels as rw  # noqa: E402

pytestmark = [pytest.mark.basilisk, pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")]

def bsm_norm_groups(names: list[str]) -> np.ndarray:
    """Basilisk's BSM state vectors: hub r, v, sigma, omega (3 each), all wheel speeds in
    one vector (reactionWheelStateEffector), each panel's theta and theta_dot alone."""
    bounds, i = [0], 0
    while i < len(names):
        if names[i].startswith(("r_BN_N", "v_BN_N", "sigma_BN", "omega_BN_B")):
            i += 3
        elif names[i].startswith("Omega_"):
            while i < len(names) and names[i].startswith("Omega_"):
                i += 1
        else:
            i += 1
        bounds.append(i)
    return np.array(bounds)


def basilisk_final(case, integrator=None, tol=None):
    """Basilisk's spacecraft on the case's grid, under ``integrator`` (None: the case's,
    rk4) with ``relTol = absTol = tol``: the builder picks the svIntegrator."""
    if integrator is not None:
        case = case.replace(integrator=integrator, tol=tol)
    return B.build_spacecraft(case, case.grid.unrecorded()).execute().final


def _start(engine):
    rhs, post, args = engine.kernels(True)
    assert engine.pre_step_kernel(True) is None  # constant inputs in these cases
    y0 = engine.initial_state()
    post(y0, args)
    return rhs, post, args, y0


def ours_final(case, integrator, tol, **kw):
    engine = build_engine(case, "bsm")
    rhs, post, args, y0 = _start(engine)
    g = case.grid
    _, _, y, switches, _ = propagate_adaptive(integrator, rhs, None, post, y0, g.h, g.n_steps, 0, args, rel_tol=tol,
                                              abs_tol=tol, norm_groups=bsm_norm_groups(engine.state_names()),
                                              compiled=True, progress=False, **kw)
    return engine.outputs(np.array([g.n_steps * g.h]), y[None, :], switches)


def ours_rk4_final(case):
    engine = build_engine(case, "bsm")
    rhs, post, args, y0 = _start(engine)
    g = case.grid
    _, _, y, switches = propagate_fixed_step(rhs, post, y0, g.h, g.n_steps, 0, args, compiled=True, progress=False)
    return engine.outputs(np.array([g.n_steps * g.h]), y[None, :], switches)


def omega_difference(a, b) -> float:
    return float(np.max(np.abs(a.omega_BN_B[-1] - b.omega_BN_B[-1])))


CASES = {
    # free floating, 30 s of 0.5 s macro steps (Basilisk's Pareto RwPanels setting)
    "rwpanels": lambda: rw.cases(rw.validate_parameters(tf=30.0, dt=0.5, record_dt=30.0))["main"],
    # in orbit (gravity, and Basilisk's gravity bookkeeping states), ~300 s
    "orbit": lambda: om.cases(om.validate_parameters(n_orbits=300.0 / 5800.0, dt=0.5, record_dt=0.5))["extended"],
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("integrator, tol", [("rkf45", 1e-8), ("rkf78", 1e-10)])
def test_adaptive_runs_agree_with_basilisk_to_the_engines_round_off(case, integrator, tol):
    c = CASES[case]()
    floor = omega_difference(ours_rk4_final(c), basilisk_final(c))  # the kernels' round-off
    theirs = basilisk_final(c, integrator, tol)
    ours = ours_final(c, integrator, tol)
    # 20x the RK4 floor (the adaptive runs take 5-30x more derivative evaluations) + 1e-16
    assert omega_difference(ours, theirs) < 20.0 * floor + 1e-16, (omega_difference(ours, theirs), floor)
    # controls: a different step sequence is visible far above that
    other_tol = ours_final(c, integrator, 2.0 * tol)
    extrapolated = ours_final(c, integrator, tol, extrapolate=True)
    assert omega_difference(other_tol, theirs) > 50.0 * (20.0 * floor + 1e-16)
    assert omega_difference(extrapolated, theirs) > 50.0 * (20.0 * floor + 1e-16)
