"""The BSM hinged-chain effector: the dense reference reduces to the hinged panel at N = 1,
the O(N) compiled recursion equals the dense reference, and its cost is linear in N."""

import time

import numpy as np
import pytest

from dyncompare.attitude import mrp_to_dcm
from dyncompare.engines.bsm import chain_kernel as ck
from dyncompare.engines.bsm.chain import HingedChainEffector
from dyncompare.engines.bsm.effectors import HingedPanelEffector
from dyncompare.jit import JIT_ENABLED, jit
from dyncompare.spacecraft import HingedPanel
from dyncompare.spacecraft.chain import HingedChain

EPS = np.finfo(float).eps


def rel_err(a, b) -> float:
    """max |a - b| / max |b| (normwise relative difference of two arrays)."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def random_chain(rng, n, **kw) -> HingedChain:
    """Chain of the FlexPanels array cut into ``n`` segments, at a random root hinge with a
    random hinge frame, so that no component of the geometry is special."""
    HB = mrp_to_dcm(0.3 * rng.normal(size=3))
    return HingedChain.from_array("a", n, 60.0, 3.0, 600.0, 5.0, rng.normal(size=3), HB, **kw)


def random_state(rng, n_states, offset=12, scale=1.0):
    """Full state with random hub rate and chain states (relative angles ~ N(0, scale))."""
    y = np.zeros(offset + n_states)
    y[6:9] = 0.3 * rng.normal(size=3)
    y[9:12] = rng.normal(size=3)
    y[offset:] = scale * rng.normal(size=n_states)
    return y


# ------------------------------------------------------------------ N = 1 is the hinged panel
@pytest.mark.parametrize("dcm_HB", [np.eye(3), np.diag([-1.0, -1.0, 1.0]), None])
def test_single_segment_chain_is_the_hinged_panel(dcm_HB):
    """Same geometry (mass, inertia, d, k, c, r_HB_B, dcm_HB) as one HingedPanel: mass
    properties, all six hub blocks and the back-substituted theta_ddot agree to round-off
    (a few ulps of the largest entry; the formulas differ, so not bit for bit)."""
    rng = np.random.default_rng(11)
    HB = mrp_to_dcm(rng.normal(size=3)) if dcm_HB is None else dcm_HB
    geom = dict(mass=50.0, inertia_S=[30.0, 20.0, 12.0], d=1.2, k=150.0, c=8.0, r_HB_B=[0.8, 0.1, -0.2], dcm_HB=HB)
    chain = HingedChainEffector(HingedChain(name="p", n_segments=1, **geom), 12)
    panel = HingedPanelEffector(HingedPanel(name="p", **geom), 12)
    for _ in range(5):
        y = random_state(rng, 2)
        sigma, omega = y[6:9], y[9:12]
        BN = mrp_to_dcm(sigma)
        g_N = 10.0 * rng.normal(size=3)
        for a, b in zip(chain.mass_properties(y, omega), panel.mass_properties(y, omega)):
            assert rel_err(a, b) < 8 * EPS if np.any(b) else np.all(np.asarray(a) == 0)
        for a, b in zip(chain.contributions(y, sigma, omega, g_N, BN), panel.contributions(y, sigma, omega, g_N, BN)):
            assert rel_err(a, b) < 16 * EPS
        rdd, wd = rng.normal(size=3), rng.normal(size=3)
        yd_c, yd_p = np.zeros_like(y), np.zeros_like(y)
        chain.derivatives(y, rdd, wd, yd_c)
        panel.derivatives(y, rdd, wd, yd_p)
        assert yd_c[12] == yd_p[12]
        assert abs(yd_c[13] - yd_p[13]) < 16 * EPS * max(1.0, abs(yd_p[13]))


def test_dense_equations_are_symmetric_and_positive():
    """M_thth is symmetric positive definite and the hub coupling of the contributions is
    the Schur complement -Q M^-1 Q^T (symmetric, negative semidefinite)."""
    rng = np.random.default_rng(3)
    for n in (2, 5):
        e = HingedChainEffector(random_chain(rng, n), 12)
        y = random_state(rng, 2 * n)
        M, M_r, M_w, _ = e.theta_equations(y, y[9:12], np.zeros(3))
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-14 * np.abs(M).max())
        assert np.linalg.eigvalsh(M)[0] > 0
        A, B, C, D, _, _ = e.contributions(y, y[6:9], y[9:12], np.zeros(3), np.eye(3))
        coupling = np.block([[A, B], [C, D]])
        np.testing.assert_allclose(coupling, coupling.T, rtol=0, atol=1e-12 * np.abs(coupling).max())
        assert np.linalg.eigvalsh(0.5 * (coupling + coupling.T))[-1] < 1e-12 * np.abs(coupling).max()


# ------------------------------------------------------------------ fast path vs dense reference
def fast_contributions(chain, y, offset, omega, g_B):
    """All outputs of the compiled chain path for one state."""
    n = chain.n_segments
    p, work = ck.pack_chain(chain)
    theta, theta_dot = y[offset : offset + n], y[offset + n : offset + 2 * n]
    ck.chain_kinematics(p, theta, theta_dot, work)
    mp = [np.zeros(3), np.zeros(3), np.zeros((3, 3)), np.zeros((3, 3))]
    m = ck.chain_mass_properties(p, work, *mp)
    blocks = [np.zeros((3, 3)) for _ in range(4)] + [np.zeros(3), np.zeros(3)]
    ck.chain_contributions(p, theta, theta_dot, omega, g_B, work, *blocks)
    back = (work[:, ck.W_ATH : ck.W_ATH + 3].copy(), work[:, ck.W_BTH : ck.W_BTH + 3].copy(), work[:, ck.W_CTH].copy())
    mass = (m, mp[0] / m, mp[1] / m, mp[2], mp[3])
    return mass, blocks, back, (p, work)


def dense_contributions(chain, y, offset, omega, g_B, dtype=np.float64):
    e = HingedChainEffector(chain, offset)
    y = y.astype(dtype)
    omega = omega.astype(dtype)
    blocks = e.contributions(y, None, omega, g_B.astype(dtype), np.eye(3))
    return e.mass_properties(y, omega), blocks, e._cache, e


LONGDOUBLE_OK = np.finfo(np.longdouble).eps < 1e-18


@pytest.mark.parametrize("n", [1, 2, 3, 8, 32])
def test_fast_path_equals_dense_reference(n):
    """Hub blocks A, B, C, D, v_tr, v_rot and the rows A_th, B_th, c_th of the O(N)
    recursion agree with the dense reference to 1e-12 relative (normwise per array), on
    random folded chains (relative angles ~ N(0, 1) rad) with random rates and gravity.

    Reference: the dense equations in float64 for N <= 8. At N = 32 the joint mass matrix
    of relative angles has cond(M_thth) ~ 1e6, and forming it in float64 limits the dense
    result itself to ~cond * eps ~ 1e-11 (the recursion never forms it); there the
    reference is the same dense formulation evaluated in 80-bit extended precision, and the
    float64 dense path is checked to lie within its own bound 64 cond(M) eps of it."""
    rng = np.random.default_rng(100 + n)
    for _ in range(4):
        chain = random_chain(rng, n)
        y = random_state(rng, 2 * n)
        omega, g_B = y[9:12], 10.0 * rng.normal(size=3)
        mass, blocks, back, _ = fast_contributions(chain, y, 12, omega, g_B)
        ref_mass, ref_blocks, ref_back, e = dense_contributions(chain, y, 12, omega, g_B)
        for a, b in zip(mass, ref_mass):
            assert rel_err(a, b) < 1e-13
        cond = np.linalg.cond(e.theta_equations(y, omega, g_B)[0])
        if n <= 8:
            for a, b in zip(list(blocks) + list(back), list(ref_blocks) + list(ref_back)):
                assert rel_err(a, b) < 1e-12
        if n == 32 or LONGDOUBLE_OK:
            if not LONGDOUBLE_OK:
                pytest.skip("np.longdouble is not extended precision on this platform")
            _, ld_blocks, ld_back, _ = dense_contributions(chain, y, 12, omega, g_B, np.longdouble)
            for a, b, r in zip(list(blocks) + list(back), list(ld_blocks) + list(ld_back), list(ref_blocks) + list(ref_back)):
                assert rel_err(a, b) < 1e-12
                assert rel_err(r, b) < 64 * cond * EPS


def test_fast_derivatives_equal_dense():
    """Back-substitution of given hub accelerations: theta' = theta_dot bit for bit,
    theta_dot' to 1e-12 relative."""
    rng = np.random.default_rng(5)
    n = 8
    chain = random_chain(rng, n)
    y = random_state(rng, 2 * n, offset=20)
    omega, g_B = y[9:12], np.zeros(3)
    _, _, _, (p, work) = fast_contributions(chain, y, 20, omega, g_B)
    _, _, _, e = dense_contributions(chain, y, 20, omega, g_B)
    rdd, wd = rng.normal(size=3), rng.normal(size=3)
    ref = np.zeros_like(y)
    e.derivatives(y, rdd, wd, ref)
    out = np.zeros_like(y)
    ck.chain_derivatives(p, y[20 + n : 20 + 2 * n], work, rdd, wd, out[20 : 20 + n], out[20 + n : 20 + 2 * n])
    assert np.array_equal(out[20 : 20 + n], ref[20 : 20 + n])
    assert rel_err(out[20 + n :], ref[20 + n :]) < 1e-12


# ------------------------------------------------------------------ cost
@jit(cache=False)
def _chain_calls(n_calls, p, theta, theta_dot, omega, g_B, work, mats, vecs, out):
    """``n_calls`` full chain evaluations (kinematics, mass properties, contributions,
    derivatives) as one RK4 stage would do them."""
    acc = 0.0
    for _ in range(n_calls):
        for i in range(3):
            vecs[0, i] = 0.0
            vecs[1, i] = 0.0
        acc += ck.chain_kinematics(p, theta, theta_dot, work) is None
        acc += ck.chain_mass_properties(p, work, vecs[0], vecs[1], mats[0], mats[1])
        ck.chain_contributions(p, theta, theta_dot, omega, g_B, work, mats[2], mats[3], mats[4], mats[5], vecs[2], vecs[3])
        ck.chain_derivatives(p, theta_dot, work, vecs[4], vecs[5], out[0], out[1])
    return acc


def chain_costs(ns, repeats: int = 7) -> dict[int, float]:
    """Best-of-``repeats`` wall time of one chain evaluation [s] for every N in ``ns`` (JIT
    warm; the sizes are measured interleaved so that a burst of load on the shared machine
    hits all of them alike)."""
    cases = {}
    for n in ns:
        rng = np.random.default_rng(n)
        # explicit segments: from_array's I_ax floor of 1e-4 breaks the triangle inequality beyond N ~ 100
        chain = HingedChain("a", n, 60.0 / n, [0.01, 0.02, 0.02], 1.5 / n, 600.0, 5.0, rng.normal(size=3))
        p, work = ck.pack_chain(chain)
        args = (p, 0.2 * rng.normal(size=n), rng.normal(size=n), rng.normal(size=3), np.zeros(3), work)
        args += (np.zeros((6, 3, 3)), np.zeros((6, 3)), np.zeros((2, n)))
        _chain_calls(2, *args)
        cases[n] = (max(200, 100_000 // n), args)
    best = {n: np.inf for n in ns}
    for _ in range(repeats):
        for n, (calls, args) in cases.items():
            t0 = time.perf_counter()
            _chain_calls(calls, *args)
            best[n] = min(best[n], (time.perf_counter() - t0) / calls)
    return best


@pytest.mark.skipif(not JIT_ENABLED, reason="timing needs the compiled path")
def test_chain_cost_is_linear_in_n(capsys):
    """Cost per chain evaluation vs N: from N = 16 to 128 (8x the segments) it must grow by
    less than 16x (linear: 8x plus noise; a dense N x N factorization would be 512x, the
    N^2 formation 64x). Also prints the table (pytest -s)."""
    ns = (1, 2, 4, 8, 16, 32, 64, 128)
    cost = chain_costs(ns)
    with capsys.disabled():
        print("\nchain part per call: " + ", ".join(f"N={n}: {cost[n] * 1e6:.3f} us ({cost[n] * 1e9 / n:.1f} ns/seg)" for n in ns))
    assert cost[128] / cost[16] < 16.0
    assert cost[128] / cost[16] > 3.0  # it does scale with N (the test measures the chain)
