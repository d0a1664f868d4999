"""The hub-centric back-substitution engine (Basilisk ``spacecraft`` formulation).

The hub carries ``r_BN_N``, ``v_BN_N``, the MRP ``sigma_BN`` and ``omega_BN_B``; state
effectors (reaction wheels, hinged panels, hinged chains) append their coordinates. At every derivative
evaluation the coupled equations are reduced to the 6x6 hub system

    [A B; C D] [rddot_B; omega_dot] = [v_tr; v_rot]

which is solved by the Schur complement, after which every effector back-substitutes
for its own second derivatives (:doc:`equations </book/equations>`). Gravity is a point-mass field
evaluated once at the system CoM and applied uniformly (no gravity-gradient torque, unless
the case option ``bsm_gravity_gradient`` adds one: :mod:`.gravity_gradient`).

Two paths compute the same thing: the reference path (this module and
:mod:`.effectors`, numpy, one object per effector) and the compiled path
(:mod:`.kernel`, numba, packed arrays), compared by the tests.
"""

from __future__ import annotations

import copy

import numpy as np

from ...attitude import mrp_rate_matrix, mrp_to_dcm, skew
from ...case import Case, hub_origin_state
from ...jit import JIT_ENABLED
from ...orbits.gravity import gravity_field
from ...spacecraft import Spacecraft
from ..base import Engine, Trajectory
from . import gravity_gradient as gg
from . import kernel
from .chain import HingedChainEffector
from .effectors import HingedPanelEffector, ReactionWheelEffector, add_contributions, sum_mass_properties

HUB_STATE_NAMES = [f"{n}[{i}]" for n in ("r_BN_N", "v_BN_N", "sigma_BN", "omega_BN_B") for i in range(3)]


class BsmEngine(Engine):
    """Back-substitution engine of a :class:`~dyncompare.case.Case`.

    The hub inertia used is ``spacecraft.bsm_hub_inertia`` (core + locked wheel tensors);
    wheels are balanced (massless), panels are hinged bodies, chains are serial hinged
    segments (:mod:`.chain`; their initial joint states are the case's ``chain_theta``,
    ``chain_theta_dot``). A ``translational_only`` case
    is Basilisk's ``pointMassTranslationalOnly`` hub: state ``r_BN_N, v_BN_N``.

    Parameters
    ----------
    case : Case
        The validated case (nothing is checked again here).
    """

    name = "bsm"

    def __init__(self, case: Case):
        self.case = case
        spacecraft = case.spacecraft
        self.spacecraft = spacecraft
        self.mu = case.mu
        self.translational_only = case.translational_only
        #: case option: "none", "bodies" or "system_inertia" (:mod:`.gravity_gradient`)
        self.gravity_gradient = case.options.bsm_gravity_gradient
        if self.translational_only and self.gravity_gradient != "none":
            raise ValueError(f"bsm_gravity_gradient = {self.gravity_gradient!r} is invalid for a translational_only "
                             "case (no attitude): expected 'none'")
        hub = spacecraft.hub
        self.m_hub = hub.mass
        self.r_hub = hub.r_BcB_B
        self.I_hub = kernel.hub_inertia_B(spacecraft)
        self.n_wheels, self.n_panels = len(spacecraft.wheels), len(spacecraft.panels)
        init = case.initial
        offset = 12
        self.effectors: list = []
        for w, omega0 in zip(spacecraft.wheels, init.wheel_speeds):
            self.effectors.append(ReactionWheelEffector(w, offset, omega0))
            offset += 1
        for p, th, thd in zip(spacecraft.panels, init.hinge_theta, init.hinge_theta_dot):
            self.effectors.append(HingedPanelEffector(p, offset, th, thd))
            offset += 2
        #: state index of each chain's theta_0 (theta (N) then theta_dot (N) follow)
        self.chain_offsets: list[int] = []
        for k, ch in enumerate(spacecraft.chains):
            self.effectors.append(HingedChainEffector(ch, offset, *case.chain_initial(k)))
            self.chain_offsets.append(offset)
            offset += 2 * ch.n_segments
        self.n_state = 6 if self.translational_only else offset
        self.input_times, self.input_values = case.inputs.packed()
        #: inputs held over the current step: wheel torques, hinge torques, force (3), torque (3)
        self.u_now = self.input_values[0].copy()
        self.force_frame_N = case.inputs.force_frame == "N"
        self.has_force = not case.inputs.force.is_zero
        self.apply_inputs(0.0)
        self._model: kernel.BsmModel | None = None

    def apply_inputs(self, t: float) -> None:
        """Latch the inputs held from ``t`` [s] (reference path; the compiled path's pre-step
        does the same on the packed arrays)."""
        k = max(int(np.searchsorted(self.input_times, t + 0.5e-9, side="right")) - 1, 0)
        self.u_now[:] = self.input_values[k]
        n_w, n_p = self.n_wheels, self.n_panels
        for e in self.effectors[: n_w + n_p]:  # chains take no inputs
            i = e.offset - 12
            e.u = float(self.u_now[i]) if i < n_w else float(self.u_now[n_w + (i - n_w) // 2])
        self.force_in = self.u_now[n_w + n_p : n_w + n_p + 3]
        self.tau_B = self.u_now[n_w + n_p + 3 : n_w + n_p + 6]

    # ------------------------------------------------------------------ layout
    def state_names(self) -> list[str]:
        names = HUB_STATE_NAMES[: self.n_state if self.translational_only else 12]
        for e in ([] if self.translational_only else self.effectors):
            names += e.state_names()
        return names

    @property
    def wheel_slice(self) -> slice:
        return slice(12, 12 + len(self.spacecraft.wheels))

    @property
    def panel_theta_index(self) -> np.ndarray:
        start = 12 + len(self.spacecraft.wheels)
        return start + 2 * np.arange(len(self.spacecraft.panels))

    # ------------------------------------------------------------------ mass properties
    def mass_properties(self, y: np.ndarray):
        """System mass [kg], CoM ``c`` from B [m], ``c'`` [m/s], inertia about B and its rate."""
        m, mc, mc_prime, inertia, inertia_prime = sum_mass_properties(
            self.effectors, y, self.m_hub, self.m_hub * self.r_hub, self.I_hub.copy())
        return m, mc / m, mc_prime / m, inertia, inertia_prime

    def initial_state(self) -> np.ndarray:
        """Hub state from the CoM initial conditions (:doc:`equations </book/equations>`)."""
        y = np.zeros(self.n_state)
        init = self.case.initial
        y[0:3] = init.r_CN_N
        y[3:6] = init.v_CN_N
        if self.translational_only:
            return y
        y[6:9] = init.sigma_BN
        y[9:12] = init.omega_BN_B
        for e in self.effectors:
            y[e.offset : e.offset + e.n_states] = e.initial_states()
        _, c, c_prime, _, _ = self.mass_properties(y)
        y[0:3], y[3:6] = hub_origin_state(init.r_CN_N, init.v_CN_N, init.sigma_BN, init.omega_BN_B, c, c_prime)
        return y

    # ------------------------------------------------------------------ dynamics (reference)
    def gravity_N(self, r_N: np.ndarray) -> np.ndarray:
        """Point-mass gravity [m/s^2] at ``r_N``; zero when ``mu == 0``."""
        return gravity_field(self.mu, r_N) if self.mu != 0.0 else np.zeros(3)

    def derivative_reference(self, y: np.ndarray, ydot: np.ndarray) -> None:
        """One BSM derivative evaluation, in Basilisk's order (:doc:`equations </book/equations>`)."""
        if self.translational_only:
            ydot[0:3] = y[3:6]
            ydot[3:6] = self.gravity_N(y[0:3])
            return
        sigma, omega = y[6:9], y[9:12]
        BN = mrp_to_dcm(sigma)
        NB = BN.T
        m, c, c_prime, inertia, inertia_prime = self.mass_properties(y)
        g_N = self.gravity_N(y[0:3] + NB @ c)
        A = np.zeros((3, 3))
        B = np.zeros((3, 3))
        C = np.zeros((3, 3))
        D = np.zeros((3, 3))
        v_tr = np.zeros(3)
        v_rot = np.zeros(3)
        add_contributions(self.effectors, y, sigma, omega, g_N, BN, (A, B, C, D, v_tr, v_rot))
        ct = skew(c)
        A += m * np.eye(3)
        B += -m * ct
        C += m * ct
        D += inertia
        F_g_B = m * (BN @ g_N)
        v_tr += -2.0 * m * np.cross(omega, c_prime) - m * np.cross(omega, np.cross(omega, c)) + F_g_B
        if self.has_force:
            v_tr += BN @ self.force_in if self.force_frame_N else self.force_in
        v_rot += -np.cross(omega, inertia @ omega) - inertia_prime @ omega + np.cross(c, F_g_B) + self.tau_B
        if self.gravity_gradient != "none" and self.mu != 0.0:
            v_rot += self.gravity_gradient_B(y, BN, m, c, inertia)
        A_inv = np.linalg.inv(A)
        omega_dot = np.linalg.inv(D - C @ A_inv @ B) @ (v_rot - C @ A_inv @ v_tr)
        rddot_B = A_inv @ (v_tr - B @ omega_dot)
        ydot[0:3] = y[3:6]
        ydot[3:6] = NB @ rddot_B
        ydot[6:9] = 0.25 * mrp_rate_matrix(sigma) @ omega
        ydot[9:12] = omega_dot
        rddot_B_back = BN @ ydot[3:6]  # effectors receive the inertial-frame value back
        for e in self.effectors:
            e.derivatives(y, rddot_B_back, omega_dot, ydot)

    def gravity_gradient_B(self, y: np.ndarray, BN: np.ndarray, m: float, c: np.ndarray,
                           inertia: np.ndarray) -> np.ndarray:
        """The gravity-gradient torque of the case option [N m], B axes (:mod:`.gravity_gradient`):
        over the hub and panel CoMs (``bodies``) or from the system inertia about the CoM
        (``system_inertia``); ``inertia`` is the system inertia about B."""
        if self.gravity_gradient == "bodies":
            masses, points = [self.m_hub], [self.r_hub]
            for e in self.effectors:
                if isinstance(e, HingedPanelEffector):
                    masses.append(e.m)
                    points.append(e._frames(y)[6])
                elif isinstance(e, HingedChainEffector):
                    masses += [e.m] * e.n
                    points += list(e.kinematics(y).r)
            return gg.bodies_torque_B(self.mu, y[0:3], BN, masses, points, c)
        r_C = y[0:3] + BN.T @ c
        return gg.system_inertia_torque_B(self.mu, r_C, BN, gg.inertia_about_com(inertia, m, c))

    def post_step_reference(self, y: np.ndarray) -> int:
        """MRP shadow switch after a completed step (``|sigma| > 1``, strict)."""
        if self.translational_only:
            return 0
        s2 = float(y[6:9] @ y[6:9])
        if s2 > 1.0:
            y[6:9] = -y[6:9] / s2
            return 1
        return 0

    # ------------------------------------------------------------------ kernels
    def kernel_model(self) -> kernel.BsmModel:
        """The case's constants as float64 arrays for the compiled kernel (:func:`.kernel.pack`
        of the case; built once, read-only, shared by every propagation)."""
        if self._model is None:
            self._model = kernel.pack(self.case)
        return self._model

    def workspace(self) -> kernel.BsmWorkspace:
        """Fresh scratch (matrices, vectors, per-panel terms, input latch, chain work) for one
        propagation of the compiled kernel."""
        return kernel.workspace(self.kernel_model())

    def reference_workspace(self) -> "BsmEngine":
        """The reference path's per-propagation state: a shallow copy of this engine with its
        own effector objects (their input and caches) and input latch, latched at t = 0."""
        ws = copy.copy(self)
        ws.effectors = [copy.copy(e) for e in self.effectors]
        ws.u_now = self.u_now.copy()
        ws.apply_inputs(0.0)
        return ws

    def kernels(self, compiled: bool):
        """``(rhs, post_step, args)``; the compiled ``args`` are the shared model and a fresh
        :meth:`workspace`, the reference ``args`` a fresh :meth:`reference_workspace`, so
        every call (every propagation) has its own scratch."""
        if compiled:
            args = kernel.KernelArgs(self.kernel_model(), self.workspace())
            if self.translational_only:
                return kernel.rhs_translational, kernel.post_step_translational, args
            return kernel.rhs, kernel.post_step, args
        return _reference_rhs, _reference_post_step, self.reference_workspace()

    def norm_groups(self) -> np.ndarray:
        """Basilisk's adaptive error groups of its ``spacecraft``: one whole-vector norm per
        registered state (r, v, sigma, omega of the hub; all wheel speeds; each panel's theta
        and theta_dot; each chain's angles and rates)."""
        if self.translational_only:
            return np.array([0, 3, 6], dtype=np.int64)
        bounds = [0, 3, 6, 9, 12]
        n_w = self.n_wheels
        if n_w:
            bounds.append(12 + n_w)
        for e in self.effectors[n_w:]:
            if e.n_states == 2:  # a panel: theta and theta_dot are two states
                bounds += [e.offset + 1, e.offset + 2]
            else:  # a chain: its angles, then its rates
                half = e.n_states // 2
                bounds += [e.offset + half, e.offset + e.n_states]
        return np.array(bounds, dtype=np.int64)

    def pre_step_kernel(self, compiled: bool):
        """The input latch run at the start of every step, or None when the inputs are constant."""
        if self.case.inputs.is_constant:
            return None
        return kernel.pre_step if compiled else _reference_pre_step

    # ------------------------------------------------------------------ outputs
    def outputs(self, t_s: np.ndarray, states: np.ndarray, switches: int = 0) -> Trajectory:
        n = len(t_s)
        if self.translational_only:
            return Trajectory(self.name, t_s, states[:, 0:3].copy(), states[:, 3:6].copy(), mrp_switches=switches)
        r_CN_N = np.empty((n, 3))
        v_CN_N = np.empty((n, 3))
        if self.spacecraft.chains and JIT_ENABLED:
            # compiled: a chain case records every step, and the reference loop takes ~1 ms per sample
            args = kernel.KernelArgs(self.kernel_model(), self.workspace())
            kernel.system_com_states(np.ascontiguousarray(states, dtype=float), args, r_CN_N, v_CN_N)
        else:
            for k, y in enumerate(states):
                _, c, c_prime, _, _ = self.mass_properties(y)
                NB = mrp_to_dcm(y[6:9]).T
                r_CN_N[k] = y[0:3] + NB @ c
                v_CN_N[k] = y[3:6] + NB @ (c_prime + np.cross(y[9:12], c))
        theta_i = self.panel_theta_index
        return Trajectory(
            self.name,
            t_s,
            r_CN_N,
            v_CN_N,
            sigma_BN=states[:, 6:9].copy(),
            omega_BN_B=states[:, 9:12].copy(),
            wheel_speeds=states[:, self.wheel_slice].copy(),
            panel_theta=states[:, theta_i].copy(),
            panel_theta_dot=states[:, theta_i + 1].copy(),
            mrp_switches=switches,
            extras={"r_BN_N": states[:, 0:3].copy(), "v_BN_N": states[:, 3:6].copy(), **self.chain_outputs(states)},
        )

    def chain_outputs(self, states: np.ndarray) -> dict:
        """``{"chain_theta": (n, sum N), "chain_theta_dot": (n, sum N)}`` of recorded states:
        every chain's relative joint angles [rad] and rates [rad/s], chains in order, root
        first (empty dict without chains)."""
        if not self.chain_offsets:
            return {}
        th = [states[:, o : o + c.n_segments] for o, c in zip(self.chain_offsets, self.spacecraft.chains)]
        thd = [states[:, o + c.n_segments : o + 2 * c.n_segments] for o, c in zip(self.chain_offsets, self.spacecraft.chains)]
        return {"chain_theta": np.hstack(th), "chain_theta_dot": np.hstack(thd)}

    # ------------------------------------------------------------------ diagnostics
    def momentum_and_energy(self, y: np.ndarray):
        """Rotational angular momentum about the system CoM (N frame) [kg m^2/s] and
        rotational energy [J] of a state (:doc:`equations </book/equations>`)."""
        sigma, omega = y[6:9], y[9:12]
        NB = mrp_to_dcm(sigma).T
        m, c, c_prime, _, _ = self.mass_properties(y)
        c_dot = c_prime + np.cross(omega, c)
        I_hc = self.spacecraft.bsm_hub_inertia
        H = I_hc @ omega + self.m_hub * np.cross(self.r_hub, np.cross(omega, self.r_hub))
        E = 0.5 * omega @ I_hc @ omega + 0.5 * self.m_hub * np.sum(np.cross(omega, self.r_hub) ** 2)
        for e in self.effectors:
            if isinstance(e, ReactionWheelEffector):
                Om = y[e.offset]
                H = H + e.js * Om * e.g_hat
                E += 0.5 * e.js * Om**2 + e.js * Om * (e.g_hat @ omega)
            elif isinstance(e, HingedChainEffector):
                H_j, E_j = e.momentum_and_energy(y, omega)
                H = H + H_j
                E += E_j
            else:
                theta, theta_dot, SB, s1, s2, s3, r_S = e._frames(y)
                omega_S = omega + theta_dot * s2
                I_SB = SB.T @ e.I_S @ SB
                r_S_dot = e.d * theta_dot * s3 + np.cross(omega, r_S)
                H = H + I_SB @ omega_S + e.m * np.cross(r_S, r_S_dot)
                E += 0.5 * omega_S @ I_SB @ omega_S + 0.5 * e.m * r_S_dot @ r_S_dot + 0.5 * e.k * theta**2
        H = H - m * np.cross(c, c_dot)
        E -= 0.5 * m * c_dot @ c_dot
        return NB @ H, E


def _reference_rhs(t, y, engine: BsmEngine, ydot):
    engine.derivative_reference(y, ydot)


def _reference_post_step(y, engine: BsmEngine):
    return engine.post_step_reference(y)


def _reference_pre_step(t, y, engine: BsmEngine):
    engine.apply_inputs(t)
