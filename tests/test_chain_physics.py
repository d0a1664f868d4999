"""Physics of a free-floating hub with two hinged chains (series.md FlexPanels geometry):
conservation with c = 0, and agreement with MuJoCo's nested-hinge model (mass matrix and
accelerations).

The BSM hub system is assembled here from the chain effectors alone, independently of
the engine (tests/test_chain_engines.py runs the engines): free floating, no gravity, no
external torque, hub CoM at B.
"""

import math

import mujoco
import numpy as np
import pytest

from dyncompare.attitude import mrp_rate_matrix, mrp_to_dcm, principal_angle_between, skew
from dyncompare.engines.bsm import chain_kernel as ck
from dyncompare.engines.bsm.chain import HingedChainEffector
from dyncompare.engines.mujoco.chain_model import chain_joint_name, hub_chains_model
from dyncompare.integrator import propagate_fixed_step
from dyncompare.spacecraft import Hub
from dyncompare.spacecraft.chain import HingedChain

HUB = Hub(600.0, np.diag([400.0, 380.0, 360.0]))
OMEGA0 = np.array([0.010, -0.020, 0.015])


def flex_chains(n, k=600.0, c=5.0, theta0_deg=8.0, theta_dot0=None):
    """The two FlexPanels arrays: root hinges at (+-0.8, 0, 0), dcm_HB = I (both toward -x)."""
    theta0 = np.zeros(n)
    theta0[0] = math.radians(theta0_deg)
    return tuple(
        HingedChain.from_array(
            name, n, 60.0, 3.0, k, c, (x, 0.0, 0.0), np.eye(3), theta0=theta0, theta_dot0=None if theta_dot0 is None else theta_dot0[i]
        )
        for i, (name, x) in enumerate((("plus", 0.8), ("minus", -0.8)))
    )


class FreeHubWithChains:
    """Hub + chains, BSM back-substitution (physics.md 2.1-2.5 with g = 0, tau = 0).

    ``fast=False`` uses the dense reference effectors, ``fast=True`` the compiled O(N)
    kernels. State: ``r_BN_N, v_BN_N, sigma_BN, omega_BN_B`` then per chain
    ``theta (N), theta_dot (N)``.
    """

    def __init__(self, hub: Hub, chains, fast: bool):
        self.hub, self.chains, self.fast = hub, tuple(chains), fast
        self.offsets = list(12 + np.cumsum([0] + [2 * c.n_segments for c in self.chains[:-1]]))
        self.n_state = 12 + sum(2 * c.n_segments for c in self.chains)
        self.effectors = [HingedChainEffector(c, o) for c, o in zip(self.chains, self.offsets)]
        self.packed = [ck.pack_chain(c) for c in self.chains]

    def initial_state(self) -> np.ndarray:
        """System CoM at rest at the origin, sigma = 0, omega = OMEGA0."""
        y = np.zeros(self.n_state)
        y[9:12] = OMEGA0
        for e in self.effectors:
            y[e.offset : e.offset + e.n_states] = e.initial_states()
        m, c, c_prime, _, _ = self.mass_properties(y)
        y[0:3] = -c
        y[3:6] = -(c_prime + np.cross(OMEGA0, c))
        return y

    def _chain_views(self, y, e):
        n = e.n
        return y[e.offset : e.offset + n], y[e.offset + n : e.offset + 2 * n]

    def mass_properties(self, y):
        m = self.hub.mass
        mc = np.zeros(3)
        mc_prime = np.zeros(3)
        inertia = self.hub.inertia_Bc_B.copy()
        inertia_prime = np.zeros((3, 3))
        for e, (p, work) in zip(self.effectors, self.packed):
            if self.fast:
                ck.chain_kinematics(p, *self._chain_views(y, e), work)
                m += ck.chain_mass_properties(p, work, mc, mc_prime, inertia, inertia_prime)
            else:
                m_j, r_j, rp_j, I_j, Ip_j = e.mass_properties(y, y[9:12])
                m += m_j
                mc += m_j * r_j
                mc_prime += m_j * rp_j
                inertia += I_j
                inertia_prime += Ip_j
        return m, mc / m, mc_prime / m, inertia, inertia_prime

    def rhs(self, t, y, args, ydot):
        sigma, omega = y[6:9], y[9:12]
        BN = mrp_to_dcm(sigma)
        m, c, c_prime, inertia, inertia_prime = self.mass_properties(y)
        A, B, C, D = (np.zeros((3, 3)) for _ in range(4))
        v_tr, v_rot = np.zeros(3), np.zeros(3)
        for e, (p, work) in zip(self.effectors, self.packed):
            if self.fast:
                ck.chain_contributions(p, *self._chain_views(y, e), omega, np.zeros(3), work, A, B, C, D, v_tr, v_rot)
            else:
                for acc, blk in zip((A, B, C, D, v_tr, v_rot), e.contributions(y, sigma, omega, np.zeros(3), BN)):
                    acc += blk
        ct = skew(c)
        A += m * np.eye(3)
        B -= m * ct
        C += m * ct
        D += inertia
        v_tr += -2.0 * m * np.cross(omega, c_prime) - m * np.cross(omega, np.cross(omega, c))
        v_rot += -np.cross(omega, inertia @ omega) - inertia_prime @ omega
        A_inv = np.linalg.inv(A)
        omega_dot = np.linalg.solve(D - C @ A_inv @ B, v_rot - C @ A_inv @ v_tr)
        rddot_B = A_inv @ (v_tr - B @ omega_dot)
        ydot[0:3] = y[3:6]
        ydot[3:6] = BN.T @ rddot_B
        ydot[6:9] = 0.25 * mrp_rate_matrix(sigma) @ omega
        ydot[9:12] = omega_dot
        for e, (p, work) in zip(self.effectors, self.packed):
            if self.fast:
                o, n = e.offset, e.n
                ck.chain_derivatives(p, y[o + n : o + 2 * n], work, rddot_B, omega_dot, ydot[o : o + n], ydot[o + n : o + 2 * n])
            else:
                e.derivatives(y, rddot_B, omega_dot, ydot)

    def mass_matrix(self, y) -> np.ndarray:
        """The system matrix the BSM equations imply, in ``(rddot_B (B), omega_dot, theta_ddot
        of each chain)``: hub rows from physics.md 2.2, coupling columns Q = M_th_r^T,
        R = M_th_w^T and the joint blocks M_thth (dense reference)."""
        m, c, _, inertia, _ = self.mass_properties(y)
        n_tot = self.n_state - 12
        nq = 6 + n_tot // 2
        M = np.zeros((nq, nq))
        M[0:3, 0:3] = m * np.eye(3)
        M[0:3, 3:6] = -m * skew(c)
        M[3:6, 0:3] = m * skew(c)
        M[3:6, 3:6] = inertia
        col = 6
        for e in self.effectors:
            M_th, M_r, M_w, _ = e.theta_equations(y, y[9:12], np.zeros(3))
            sl = slice(col, col + e.n)
            M[sl, sl] = M_th
            M[sl, 0:3] = M_r
            M[sl, 3:6] = M_w
            M[0:3, sl] = M_r.T
            M[3:6, sl] = M_w.T
            col += e.n
        return M

    def invariants(self, y):
        """Angular momentum about the system CoM, N frame [kg m^2/s], and total energy
        (kinetic about the CoM + springs) [J] (physics.md section 6)."""
        omega = y[9:12]
        m, c, c_prime, _, _ = self.mass_properties(y)
        c_dot = c_prime + np.cross(omega, c)
        H = self.hub.inertia_Bc_B @ omega
        E = 0.5 * omega @ self.hub.inertia_Bc_B @ omega
        for e in self.effectors:
            H_j, E_j = e.momentum_and_energy(y, omega)
            H = H + H_j
            E += E_j
        H = H - m * np.cross(c, c_dot)
        E -= 0.5 * m * c_dot @ c_dot
        return mrp_to_dcm(y[6:9]).T @ H, E


def _post(y, args):
    return 0


def run(system, y0, h, n_steps, every):
    _, states, final, _ = propagate_fixed_step(system.rhs, _post, y0.copy(), h, n_steps, every, None, compiled=False)
    return states, final


def highest_frequency(system, y) -> float:
    """Highest natural frequency [rad/s] of the system linearised at ``y`` (mass matrix of
    the BSM equations, joint stiffness k on every joint; hub modes are rigid)."""
    M = system.mass_matrix(y)
    K = np.zeros_like(M)
    col = 6
    for ch in system.chains:
        K[col : col + ch.n_segments, col : col + ch.n_segments] = ch.k * np.eye(ch.n_segments)
        col += ch.n_segments
    ev = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return math.sqrt(ev.max())


# ------------------------------------------------------------------ conservation
@pytest.mark.parametrize("fast", [False, True], ids=["dense", "fast"])
def test_free_floating_chains_conserve_energy_and_momentum(fast):
    """c = 0, no torques, N = 4 per chain, all joints excited. The total energy drifts only
    by RK4's dissipation: below the linear-oscillator bound (omega_max h)^6 / 72 per step
    of the stiffest mode (omega_max from the linearised BSM equations), and fifth order in
    h (fast path, 2 s at h = 2e-3 and 1e-3; the slower dense path 0.5 s at 2e-3). The
    angular momentum about the system CoM holds to 1e-9 relative (RK4's local truncation of
    the joint oscillations at omega_max h ~ 0.1, measured 1.4e-10; it oscillates and does not
    accumulate) and the CoM stays at the origin to 1e-10 m (the same truncation in the hub
    motion the chains induce)."""
    n = 4
    rng = np.random.default_rng(7)
    system = FreeHubWithChains(HUB, flex_chains(n, c=0.0, theta_dot0=0.3 * rng.normal(size=(2, n))), fast)
    y0 = system.initial_state()
    H0, E0 = system.invariants(y0)
    w_max = highest_frequency(system, y0)
    T, hs = (2.0, (2e-3, 1e-3)) if fast else (0.5, (2e-3,))
    drift = {}
    for h in hs:
        steps = int(round(T / h))
        states, final = run(system, y0, h, steps, steps // 10)
        _, E = system.invariants(final)
        drift[h] = abs(E - E0) / abs(E0)
        bound = (w_max * h) ** 6 / 72.0 * steps
        assert drift[h] < bound, (h, drift[h], bound)
        for y in states:
            H, _ = system.invariants(y)
            assert np.linalg.norm(H - H0) / np.linalg.norm(H0) < 1e-9
            _, c, _, _, _ = system.mass_properties(y)
            np.testing.assert_allclose(y[0:3] + mrp_to_dcm(y[6:9]).T @ c, 0.0, rtol=0, atol=1e-10)
    if fast:
        assert 20.0 < drift[2e-3] / drift[1e-3] < 45.0  # fifth order in h


def test_dense_and_fast_trajectories_agree():
    """Both assemblies from the same state, 0.25 s at h = 1e-3 with damping: same hub
    attitude to 1e-14 rad and same joint angles to 1e-13 rad (round-off only; measured
    2e-18 rad and 1.4e-15 rad)."""
    n = 8
    rng = np.random.default_rng(8)
    chains = flex_chains(n, theta_dot0=0.3 * rng.normal(size=(2, n)))
    dense, fast = FreeHubWithChains(HUB, chains, False), FreeHubWithChains(HUB, chains, True)
    y0 = dense.initial_state()
    _, yd = run(dense, y0, 1e-3, 250, 0)
    _, yf = run(fast, y0, 1e-3, 250, 0)
    assert principal_angle_between(mrp_to_dcm(yd[6:9]), mrp_to_dcm(yf[6:9])) < 1e-14
    np.testing.assert_allclose(yf[12:], yd[12:], rtol=0, atol=1e-13)


# ------------------------------------------------------------------ MuJoCo
def mujoco_state(model, system, y):
    """``qpos, qvel`` of the MuJoCo model for BSM state ``y`` (coordinates map one to one)."""
    NB = mrp_to_dcm(y[6:9]).T
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, NB.ravel())
    qpos = np.zeros(model.nq)
    qvel = np.zeros(model.nv)
    qpos[0:3] = y[0:3]
    qpos[3:7] = quat
    qvel[0:3] = y[3:6]
    qvel[3:6] = y[9:12]
    for e in system.effectors:
        theta, theta_dot = y[e.offset : e.offset + e.n], y[e.offset + e.n : e.offset + 2 * e.n]
        for i in range(e.n):
            j = model.joint(chain_joint_name(e.chain.name, i))
            qpos[j.qposadr[0]] = theta[i]
            qvel[j.dofadr[0]] = theta_dot[i]
    return qpos, qvel


def random_system_state(system, rng):
    y = np.zeros(system.n_state)
    y[0:3] = rng.normal(size=3)
    y[3:6] = rng.normal(size=3)
    y[6:9] = 0.4 * rng.normal(size=3)
    y[9:12] = 0.5 * rng.normal(size=3)
    y[12:] = 0.5 * rng.normal(size=system.n_state - 12)
    return y


@pytest.mark.parametrize("n", [1, 3, 8])
def test_mass_matrix_matches_mujoco(n):
    """At random configurations the BSM system matrix, mapped to MuJoCo's coordinates
    (linear rate in world axes: M_mj = T^T M_bsm T, T = diag([BN], I, I)), equals
    mj_fullM to 1e-14 of its largest entry (both are sums of the same products; measured 1.5e-15)."""
    rng = np.random.default_rng(20 + n)
    system = FreeHubWithChains(HUB, flex_chains(n), fast=False)
    model = hub_chains_model(HUB, system.chains)
    data = mujoco.MjData(model)
    assert model.nv == 6 + 2 * n
    for _ in range(5):
        y = random_system_state(system, rng)
        data.qpos[:], data.qvel[:] = mujoco_state(model, system, y)
        mujoco.mj_forward(model, data)
        M_mj = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M_mj)
        T = np.eye(model.nv)
        T[0:3, 0:3] = mrp_to_dcm(y[6:9])
        M_bsm = T.T @ system.mass_matrix(y) @ T
        np.testing.assert_allclose(M_bsm, M_mj, rtol=0, atol=1e-14 * np.abs(M_mj).max())


@pytest.mark.parametrize("fast", [False, True], ids=["dense", "fast"])
@pytest.mark.parametrize("n", [1, 4, 16])
def test_accelerations_match_mujoco(n, fast):
    """One derivative evaluation at a random state (rates, springs and dampers active):
    hub linear acceleration (world), omega_dot and every theta_ddot equal MuJoCo's qacc
    to 1e-10 of the largest (MuJoCo's own RNE/LDL round-off with these magnitudes)."""
    rng = np.random.default_rng(40 + n)
    system = FreeHubWithChains(HUB, flex_chains(n), fast=fast)
    model = hub_chains_model(HUB, system.chains)
    data = mujoco.MjData(model)
    for _ in range(3):
        y = random_system_state(system, rng)
        ydot = np.zeros_like(y)
        system.rhs(0.0, y, None, ydot)
        data.qpos[:], data.qvel[:] = mujoco_state(model, system, y)
        mujoco.mj_forward(model, data)
        acc_bsm = np.concatenate([ydot[3:6], ydot[9:12], np.zeros(model.nv - 6)])
        for e in system.effectors:
            for i in range(e.n):
                acc_bsm[model.joint(chain_joint_name(e.chain.name, i)).dofadr[0]] = ydot[e.offset + e.n + i]
        np.testing.assert_allclose(acc_bsm, data.qacc, rtol=0, atol=1e-10 * np.abs(data.qacc).max())
