"""Kernels apart from their workspace: the model constants are packed from the case, every
propagation gets its own scratch (for MuJoCo its own ``mjData``), so two propagations of one
engine in two threads give exactly what two sequential ones give; the packed slots are
named and hold the case's values."""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from dyncompare.case.inputs import Inputs
from dyncompare.engines.bsm import kernel as bk
from dyncompare.engines.bsm import chain_kernel as ck
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco import kernels as mk
from dyncompare.engines.mujoco.engine import MujocoMultibodyEngine
from dyncompare.jit import JIT_ENABLED
from dyncompare.scenarios import compare_rw_panels as rw
from dyncompare.spacecraft.chain import HingedChain

needs_jit = pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")


def scheduled_case(tf: float = 0.6):
    """The free flyer with two panels, three wheels, one 3-segment chain and wheel and hinge
    torques switching mid-run (the input latch is live state of a propagation)."""
    case = rw.cases(rw.validate_parameters(tf=tf, record_dt=0.02))["main"]
    sc = case.spacecraft
    chain = HingedChain.from_array("arm", 3, 30.0, 1.5, 400.0, 2.0, (0.0, 0.0, 0.9), np.eye(3),
                                   theta0=np.array([math.radians(5.0), 0.0, 0.0]))
    sc = dataclasses.replace(sc, chains=(chain,))
    n_w, n_p = len(sc.wheels), len(sc.panels)
    inputs = Inputs.build(n_w, n_p, wheel_torque={"t": [0.0, 0.23], "values": [[0.01] * n_w, [-0.02] * n_w]},
                          hinge_torque={"t": [0.0, 0.37], "values": [[0.0] * n_p, [0.5] * n_p]})
    return dataclasses.replace(case, spacecraft=sc, inputs=inputs)


def _states(traj) -> np.ndarray:
    return np.hstack([traj.r_CN_N, traj.v_CN_N, traj.sigma_BN, traj.omega_BN_B, traj.wheel_speeds, traj.panel_theta,
                      traj.panel_theta_dot, traj.extras["chain_theta"], traj.extras["chain_theta_dot"]])


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_jit)])
@pytest.mark.parametrize("engine_cls", [BsmEngine, MujocoMultibodyEngine])
def test_two_threads_equal_two_sequential_propagations(engine_cls, compiled):
    """One engine, two propagations at once in two threads: each is bit for bit the
    sequential propagation (no scratch, latch or ``mjData`` shared between them)."""
    engine = engine_cls(scheduled_case(2.0 if compiled else 0.4))
    first = _states(engine.propagate(compiled=compiled))
    second = _states(engine.propagate(compiled=compiled))
    np.testing.assert_array_equal(first, second)
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = [pool.submit(engine.propagate, None, compiled) for _ in range(2)]
        results = [_states(f.result()) for f in futures]
    for r in results:
        np.testing.assert_array_equal(r, first)
    assert np.ptp(first[:, 9:12], axis=0).max() > 0.0  # the run does move (the test can fail)


@needs_jit
def test_every_kernels_call_has_its_own_workspace():
    """Two ``kernels`` calls share the model constants and nothing else."""
    case = scheduled_case()
    bsm = BsmEngine(case)
    _, _, a = bsm.kernels(True)
    _, _, b = bsm.kernels(True)
    assert a.model is b.model
    for x, y in zip(a.ws, b.ws):
        assert not np.shares_memory(x, y)
    mj = MujocoMultibodyEngine(case)
    _, _, a = mj.kernels(True)
    _, _, b = mj.kernels(True)
    assert a.d_addr != b.d_addr and a.m_addr == b.m_addr
    for name in ("qpos", "qvel", "qacc_smooth", "qfrc_bias", "xfrc", "ctrl", "inp", "ctrl_value"):
        assert not np.shares_memory(getattr(a, name), getattr(b, name)), name
    assert not np.shares_memory(a.inp, mj.layout.inp)


def test_bsm_model_is_packed_from_the_case():
    """``pack(case)`` needs no engine; its named slots hold the case's values."""
    case = scheduled_case()
    sc = case.spacecraft
    model = bk.pack(case)
    assert model.hub[bk.HUB_MASS] == sc.hub.mass
    np.testing.assert_array_equal(model.hub[bk.HUB_R_BC : bk.HUB_R_BC + 3], sc.hub.r_BcB_B)
    np.testing.assert_array_equal(model.hub[bk.HUB_INERTIA : bk.HUB_INERTIA + 9], BsmEngine(case).I_hub.ravel())
    assert model.hub[bk.HUB_MU] == case.mu
    for row, w in zip(model.wheels, sc.wheels):
        np.testing.assert_array_equal(row[bk.WHEEL_AXIS : bk.WHEEL_AXIS + 3], w.spin_axis_B)
        assert row[bk.WHEEL_JS] == w.js
    for row, p in zip(model.panels, sc.panels):
        assert (row[bk.P_MASS], row[bk.P_D], row[bk.P_K], row[bk.P_C]) == (p.mass, p.d, p.k, p.c)
        np.testing.assert_array_equal(row[bk.P_INERTIA : bk.P_INERTIA + 3], p.inertia_S)
        np.testing.assert_array_equal(row[bk.P_R_H : bk.P_R_H + 3], p.r_HB_B)
        np.testing.assert_array_equal(row[bk.P_DCM : bk.P_DCM + 9], p.dcm_HB.ravel())
    chain = sc.chains[0]
    row = model.chains[0]
    assert (row[ck.C_N], row[ck.C_MASS], row[ck.C_D]) == (chain.n_segments, chain.mass, chain.d)
    assert int(row[bk.CHAIN_OFFSET]) == BsmEngine(case).chain_offsets[0]
    ws = bk.workspace(model)
    assert ws.mats.shape == (bk.N_MATS, 3, 3) and ws.vecs.shape == (bk.N_VECS, 3)
    assert ws.pan.shape == (len(sc.panels), bk.PAN_COLS)
    assert ws.chain_work.shape == (1, chain.n_segments, ck.WORK_COLS)
    np.testing.assert_array_equal(ws.inp, model.in_v[0])


def test_named_slots_are_distinct_and_in_range():
    """Each packed row's slots and each workspace index are distinct and fit the sizes."""
    hub = [bk.HUB_MASS, *range(bk.HUB_R_BC, bk.HUB_R_BC + 3), *range(bk.HUB_INERTIA, bk.HUB_INERTIA + 9), bk.HUB_MU]
    panel = [bk.P_MASS, *range(bk.P_INERTIA, bk.P_INERTIA + 3), bk.P_D, bk.P_K, bk.P_C,
             *range(bk.P_R_H, bk.P_R_H + 3), *range(bk.P_DCM, bk.P_DCM + 9)]
    mats = [bk.M_INERTIA, bk.M_INERTIA_P, bk.M_SB, bk.M_BN, bk.M_A, bk.M_B, bk.M_C, bk.M_D, bk.M_T1, bk.M_T2,
            bk.M_AINV, bk.M_SCHUR_INV]
    vecs = [bk.V_C, bk.V_CP, bk.V_TR, bk.V_ROT, bk.V_G_N, bk.V_G_B, bk.V_TMP, bk.V_TMP2, bk.V_F, bk.V_RDDOT, bk.V_WDOT]
    chain = [ck.C_N, ck.C_MASS, *range(ck.C_INERTIA, ck.C_INERTIA + 3), ck.C_D, ck.C_K, ck.C_C,
             *range(ck.C_R_H, ck.C_R_H + 3), *range(ck.C_DCM, ck.C_DCM + 9)]
    flags = [mk.F_HAS_FORCE, mk.F_FORCE_N, mk.F_HINGE_TORQUE, mk.F_GRAVITY_UNIFORM, mk.F_COM_RELATIVE]
    for slots, size in ((hub, bk.HUB_SIZE), (panel, bk.PANEL_SIZE), (mats, bk.N_MATS), (vecs, bk.N_VECS),
                        (chain, ck.CHAIN_SIZE), (flags, mk.N_FLAGS)):
        assert len(set(slots)) == len(slots) and max(slots) < size
    assert mk.CompiledArgs._fields[:2] == ("m_addr", "d_addr") and len(mk.CompiledArgs._fields) == 27


@needs_jit
def test_a_finished_propagation_hands_its_mujoco_workspace_back():
    """After a propagation its ``mjData`` serves the next one (no 1.5-2 ms allocation per
    run), with the input latch back at the case's t = 0 values; one that is still lent out
    is never handed to a second caller."""
    case = scheduled_case(0.6)
    mj = MujocoMultibodyEngine(case)
    first = _states(mj.propagate(compiled=True))
    (returned,) = mj._free[True]
    assert not np.array_equal(returned.inp, mj.layout.inp)  # the schedule switched during the run (can fail)
    _, _, again = mj.kernels(True)
    assert again is returned.args  # handed back, reused
    np.testing.assert_array_equal(again.inp, mj.layout.inp)
    np.testing.assert_array_equal(again.ctrl_value, mj.layout.ctrl_value)
    _, _, other = mj.kernels(True)  # `again` is lent out: a fresh one
    assert other.d_addr != again.d_addr
    mj.release_kernels(again)
    mj.release_kernels(other)
    np.testing.assert_array_equal(_states(mj.propagate(compiled=True)), first)
    np.testing.assert_array_equal(_states(MujocoMultibodyEngine(case).propagate(compiled=True)), first)


def test_start_state_is_computed_once_and_handed_out_as_copies():
    """The engine's start state is its initial state, computed once; a caller that changes
    its copy does not change the next one."""
    mj = MujocoMultibodyEngine(scheduled_case())
    a = mj.start_state()
    np.testing.assert_array_equal(a, mj.initial_state())
    a[:] = np.nan
    np.testing.assert_array_equal(mj.start_state(), mj.initial_state())


@needs_jit
def test_the_integrator_loops_release_the_gil():
    """The compiled loops (the generic ones and the generated, disk-cached ones) are
    compiled ``nogil``: the studies' thread workers propagate on two cores at once."""
    from dyncompare.integrator import adaptive, fixed, loop_cache
    from dyncompare.integrator.driver import no_input
    from dyncompare.integrator.tableau import RK4

    for loop in (fixed._fixed_loop, adaptive._adaptive_loop):
        assert loop.targetoptions.get("nogil") is True, loop.__name__
    text = loop_cache._module_text(fixed._fixed_loop, RK4.a_array, RK4.c_array, RK4.weights()[:1], True,
                                   mk.compiled_rhs, no_input, mk.compiled_post_step)
    assert text is not None and "@jit(cache=True, nrt=False, nogil=True)\ndef run(" in text
