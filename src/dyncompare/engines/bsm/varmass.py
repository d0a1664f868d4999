"""Variable-mass back-substitution model: dry hub, depleting tank, slosh, thruster.

Reference (numpy) path of the BSM with Basilisk's mass-depletion terms
(docs/design/variable_mass.md has the equations). State layout::

    [0:3] r_BN_N  [3:6] v_BN_N  [6:9] sigma_BN  [9:12] omega_BN_B  [12] m_tank (load)
    pendulum (if any): phi, theta, phi_dot, theta_dot, m_pend
    each spring-mass-damper: rho, rho_dot, m_smd

Each effector gives its mass properties, its back-substitution blocks after eliminating
its own second derivatives, and back-substitutes; the masses are states integrated with
the rest by the shared RK4. Mass flow: the thruster's (or the leak's) total flow leaves the
tank's propellant, split over load, pendulum and dampers in proportion to their current
masses (Basilisk ``fuelTank``).

Options (both reproduce Basilisk facts, see the design note):

``first_stage_zero_flow``
    Basilisk's thruster computes its mass flow from the thrust state of the previous
    derivative call, so the very first evaluation of a run sees zero mass flow while the
    thrust is on. True reproduces that; False (default) uses the flow of the current thrust.
``update_only``
    True (default, Basilisk ``FuelTank`` default ``updateOnly``): the masses deplete but the
    equations of motion take every mass rate as zero (no ``-2 m' (c' + w x c)``, no
    ``-m' c / m^2`` in ``c'``, no tank depletion torque); False: those terms are added.
``tank_inertia_rate``
    ``"full"`` (default): the tank's inertia rate about B includes the parallel-axis term
    ``m_T' (r.r I - r r^T)``; ``"central"``: only ``(2/5) m_T' R^2 I`` (Basilisk before its
    issue #1487).
"""

from __future__ import annotations

import math

import numpy as np

from ...attitude import mrp_rate_matrix, mrp_to_dcm, skew
from ...orbits.gravity import gravity_field
from ...spacecraft.propulsion import VarMassSpacecraft
from .effectors import add_contributions, sum_mass_properties

_Z3 = np.zeros(3)
_Z33 = np.zeros((3, 3))


class TankEffector:
    """Non-sloshing tank load: state ``m_T``, at the tank centre, inertia (2/5) m_T R^2 I3."""

    n_states = 1

    def __init__(self, sc: VarMassSpacecraft, offset: int, inertia_rate: str):
        self.offset = offset
        self.R = sc.tank.radius
        self.r = np.array(sc.tank.r_TB_B)
        self.m0 = sc.load_mass
        self.full = inertia_rate == "full"
        self.mdot = 0.0  # set by the model before contributions
        self.dynamics_mdot = 0.0  # the rate the equations of motion use (0 when update-only)

    def state_names(self):
        return ["m_tank"]

    def initial_states(self):
        return [self.m0]

    def mass(self, y):
        return max(y[self.offset], 0.0)

    def mass_properties(self, y, omega):
        m = self.mass(y)
        rt = skew(self.r)
        I = 0.4 * m * self.R**2 * np.eye(3) + m * rt @ rt.T
        return m, self.r, _Z3, I, _Z33

    def contributions(self, y, sigma, omega, g_N, BN):
        md = self.dynamics_mdot
        I_prime = 0.4 * md * self.R**2 * np.eye(3)
        if self.full:
            I_prime = I_prime + md * (self.r @ self.r * np.eye(3) - np.outer(self.r, self.r))
        return _Z33, _Z33, _Z33, _Z33, _Z3, -I_prime @ omega

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        ydot[self.offset] = self.mdot

    def momentum_and_energy(self, y, omega):
        m = self.mass(y)
        I_c = 0.4 * m * self.R**2 * np.eye(3)
        rd = np.cross(omega, self.r)
        return I_c @ omega + m * np.cross(self.r, rd), 0.5 * omega @ I_c @ omega + 0.5 * m * rd @ rd


class PendulumEffector:
    """Spherical pendulum at the tank centre: states ``phi, theta, phi_dot, theta_dot, m``."""

    n_states = 5

    def __init__(self, sc: VarMassSpacecraft, offset: int):
        p = sc.pendulum
        self.p = p
        self.offset = offset
        self.L = p.length
        self.dd = p.damping
        self.d = np.array(sc.tank.r_TB_B)
        self.P = p.dcm_B_P0
        self.p01, self.p02, self.p03 = self.P[:, 0], self.P[:, 1], self.P[:, 2]
        self.mdot = 0.0
        self._cache = None

    def state_names(self):
        return ["phi", "theta", "phi_dot", "theta_dot", "m_pendulum"]

    def initial_states(self):
        p = self.p
        return [p.phi0, p.theta0, p.phi_dot0, p.theta_dot0, p.mass]

    def _geometry(self, y):
        o = self.offset
        phi, th, phid, thd = y[o], y[o + 1], y[o + 2], y[o + 3]
        m = y[o + 4]
        L = self.L
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        l = self.P @ np.array([L * cf * ct, L * sf * ct, -L * st])
        lp = self.P @ np.array([L * (-phid * sf * ct - thd * cf * st), L * (phid * cf * ct - thd * sf * st), -L * thd * ct])
        return phi, th, phid, thd, m, cf, sf, ct, st, l, lp

    def mass_properties(self, y, omega):
        *_, m, cf, sf, ct, st, l, lp = self._geometry(y)
        r = self.d + l
        rt, rpt = skew(r), skew(lp)
        return m, r, lp, m * rt @ rt.T, -m * (rpt @ rt + rt @ rpt)

    def contributions(self, y, sigma, omega, g_N, BN):
        phi, th, phid, thd, m, cf, sf, ct, st, l, lp = self._geometry(y)
        L, d = self.L, self.d
        L2 = L * L
        g_B = BN @ g_N
        r = d + l
        p01, p02, p03 = self.p01, self.p02, self.p03
        L_T = np.cross(l, m * g_B - self.dd * lp)
        wwd = np.cross(omega, np.cross(omega, d))
        inner = 2.0 * np.cross(omega, lp) + np.cross(omega, np.cross(omega, l))
        p03l = np.cross(p03, l)
        a_phi = -p03l / (L2 * ct * ct)
        b_phi = np.cross(p03l, l + d) / (L2 * ct * ct)
        c_phi = (-m * p03 @ np.cross(l, wwd) + p03 @ L_T + 2.0 * m * L2 * phid * thd * ct * st
                 - m * p03 @ np.cross(l, inner)) / (m * L2 * ct * ct)
        p02p = self.P @ np.array([-sf, cf, 0.0])
        p02pl = np.cross(p02p, l)
        a_th = -p02pl / L2
        b_th = np.cross(p02pl, l + d) / L2
        c_th = (-m * p02p @ np.cross(l, wwd) + p02p @ L_T - m * L2 * phid * phid * ct * st
                - m * p02p @ np.cross(l, inner)) / (m * L2)
        e_phi = sf * ct * p01 - cf * ct * p02
        e_th = cf * st * p01 + sf * st * p02 + ct * p03
        q = ((-cf * ct * p01 - sf * ct * p02) * phid * phid
             + (-cf * ct * p01 - sf * ct * p02 + st * p03) * thd * thd
             + (2.0 * sf * st * p01 - 2.0 * cf * st * p02) * phid * thd
             - e_phi * c_phi - e_th * c_th)
        mL = m * L
        A = -mL * (np.outer(e_phi, a_phi) + np.outer(e_th, a_th))
        B = -mL * (np.outer(e_phi, b_phi) + np.outer(e_th, b_th))
        rf, rt_ = np.cross(r, e_phi), np.cross(r, e_th)
        C = -mL * (np.outer(rf, a_phi) + np.outer(rt_, a_th))
        D = -mL * (np.outer(rf, b_phi) + np.outer(rt_, b_th))
        v_tr = -mL * q
        v_rot = -m * (np.cross(omega, np.cross(r, lp)) + L * np.cross(r, q))
        self._cache = (a_phi, b_phi, c_phi, a_th, b_th, c_th)
        return A, B, C, D, v_tr, v_rot

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        a_phi, b_phi, c_phi, a_th, b_th, c_th = self._cache
        o = self.offset
        ydot[o] = y[o + 2]
        ydot[o + 1] = y[o + 3]
        ydot[o + 2] = a_phi @ rddot_B + b_phi @ omega_dot + c_phi
        ydot[o + 3] = a_th @ rddot_B + b_th @ omega_dot + c_th
        ydot[o + 4] = self.mdot

    def momentum_and_energy(self, y, omega):
        *_, m, cf, sf, ct, st, l, lp = self._geometry(y)
        r = self.d + l
        rd = lp + np.cross(omega, r)
        return m * np.cross(r, rd), 0.5 * m * rd @ rd


class SmdEffector:
    """Linear spring-mass-damper through the tank centre: states ``rho, rho_dot, m``."""

    n_states = 3

    def __init__(self, sc: VarMassSpacecraft, index: int, offset: int):
        s = sc.smds[index]
        self.s = s
        self.index = index
        self.offset = offset
        self.p = np.array(s.axis)
        self.r_P = np.array(sc.tank.r_TB_B)
        self.k, self.c = s.k, s.c
        self.mdot = 0.0
        self._cache = None

    def state_names(self):
        i = self.index
        return [f"rho_{i}", f"rho_dot_{i}", f"m_smd_{i}"]

    def initial_states(self):
        return [self.s.rho0, self.s.rho_dot0, self.s.mass]

    def _geometry(self, y):
        o = self.offset
        rho, rhod, m = y[o], y[o + 1], y[o + 2]
        return rho, rhod, m, self.r_P + rho * self.p, rhod * self.p

    def mass_properties(self, y, omega):
        rho, rhod, m, r, rp = self._geometry(y)
        rt, rpt = skew(r), skew(rp)
        return m, r, rp, m * rt @ rt.T, -m * (rpt @ rt + rt @ rpt)

    def contributions(self, y, sigma, omega, g_N, BN):
        rho, rhod, m, r, rp = self._geometry(y)
        p = self.p
        g_B = BN @ g_N
        a = -p
        b = np.cross(p, r)
        c = (p @ (m * g_B) - self.k * rho - self.c * rhod - 2.0 * m * p @ np.cross(omega, rp)
             - m * p @ np.cross(omega, np.cross(omega, r))) / m
        self._cache = (a, b, c)
        A = m * np.outer(p, a)
        B = m * np.outer(p, b)
        C = -m * np.outer(b, a)
        D = -m * np.outer(b, b)
        return A, B, C, D, -m * c * p, -m * np.cross(omega, np.cross(r, rp)) + m * c * b

    def derivatives(self, y, rddot_B, omega_dot, ydot):
        a, b, c = self._cache
        o = self.offset
        ydot[o] = y[o + 1]
        ydot[o + 1] = a @ rddot_B + b @ omega_dot + c
        ydot[o + 2] = self.mdot

    def momentum_and_energy(self, y, omega):
        rho, rhod, m, r, rp = self._geometry(y)
        rd = rp + np.cross(omega, r)
        return m * np.cross(r, rd), 0.5 * m * rd @ rd + 0.5 * self.k * rho * rho


class VarMassBsm:
    """Reference-path BSM of a :class:`~dyncompare.spacecraft.propulsion.VarMassSpacecraft`.

    Parameters
    ----------
    sc : VarMassSpacecraft
    mu : float
        Gravitational parameter [m^3/s^2] of a point-mass field at the origin; 0: free space.
    first_stage_zero_flow : bool
        Reproduce Basilisk's one-evaluation lag of the thruster mass flow (module docstring).
    tank_inertia_rate : {"full", "central"}
    update_only : bool
        Basilisk's ``updateOnly`` (module docstring).
    """

    def __init__(self, sc: VarMassSpacecraft, mu: float = 0.0, *, first_stage_zero_flow: bool = False,
                 tank_inertia_rate: str = "full", update_only: bool = True):
        if not (math.isfinite(mu) and mu >= 0.0):
            raise ValueError(f"mu must be finite and >= 0, got {mu!r}")
        if tank_inertia_rate not in ("full", "central"):
            raise ValueError(f"tank_inertia_rate must be 'full' or 'central', got {tank_inertia_rate!r}")
        self.sc = sc
        self.mu = float(mu)
        self.first_stage_zero_flow = bool(first_stage_zero_flow)
        self.update_only = bool(update_only)
        self.m_hub = sc.dry_mass
        self.I_hub = np.diag(sc.dry_inertia_B)
        offset = 12
        self.effectors: list = []
        self.tank = None
        if sc.tank is not None:
            self.tank = TankEffector(sc, offset, tank_inertia_rate)
            self.effectors.append(self.tank)
            offset += 1
        self.pendulum = None
        if sc.pendulum is not None:
            self.pendulum = PendulumEffector(sc, offset)
            self.effectors.append(self.pendulum)
            offset += 5
        self.smds = []
        for i in range(len(sc.smds)):
            e = SmdEffector(sc, i, offset)
            self.smds.append(e)
            self.effectors.append(e)
            offset += 3
        self.n_state = offset
        th = sc.thruster
        self.thrust_on = th is not None and sc.use_thruster
        self.F_B = th.force * th.direction_B if self.thrust_on else _Z3
        self.tau_B = np.cross(th.r_ThB_B, self.F_B) if self.thrust_on else _Z3
        self.thruster_flow = th.mass_flow if th is not None else 0.0
        self.leak = sc.leak_rate + (0.0 if sc.use_thruster else self.thruster_flow)
        self.n_evaluations = 0

    # ------------------------------------------------------------------ layout
    def state_names(self) -> list[str]:
        names = [f"{n}[{i}]" for n in ("r_BN_N", "v_BN_N", "sigma_BN", "omega_BN_B") for i in range(3)]
        for e in self.effectors:
            names += e.state_names()
        return names

    def mass_index(self) -> np.ndarray:
        """State indices of every depleting mass (tank load, pendulum, dampers)."""
        idx = [self.tank.offset] if self.tank else []
        if self.pendulum:
            idx.append(self.pendulum.offset + 4)
        idx += [e.offset + 2 for e in self.smds]
        return np.array(idx, dtype=int)

    def total_mass(self, y: np.ndarray) -> float:
        """System mass [kg] of a state (the tank load clamped at 0 as Basilisk does)."""
        return self.m_hub + sum(e.mass_properties(y, _Z3)[0] for e in self.effectors)

    # ------------------------------------------------------------------ mass flow
    def mass_flow(self, y: np.ndarray, first: bool) -> float:
        """Total propellant flow [kg/s] at this evaluation (> 0 leaves the tank)."""
        flow = self.leak
        if self.thrust_on and not (first and self.first_stage_zero_flow):
            flow += self.thruster_flow
        return flow

    def _set_mass_rates(self, y: np.ndarray, flow: float) -> float:
        """Split ``flow`` over the propellant masses in proportion to their current masses;
        returns the system mass rate [kg/s] (Basilisk's mDot_SC)."""
        if self.tank is None:
            return 0.0
        m_T = self.tank.mass(y)
        slosh = [y[self.pendulum.offset + 4]] if self.pendulum else []
        slosh += [y[e.offset + 2] for e in self.smds]
        total = m_T + sum(slosh)
        if total <= 0.0:
            flow = 0.0
            total = 1.0
        self.tank.mdot = -m_T / total * flow
        k = 0
        if self.pendulum:
            self.pendulum.mdot = -slosh[0] / total * flow
            k = 1
        for e, m in zip(self.smds, slosh[k:]):
            e.mdot = -m / total * flow
        return -flow

    # ------------------------------------------------------------------ mass properties
    def mass_properties(self, y: np.ndarray, mdot_sc: float = 0.0):
        """System mass [kg], CoM ``c`` from B [m], Basilisk's ``c'`` [m/s] (with its
        ``-mdot c / m^2`` term), inertia about B [kg m^2] and the effectors' inertia rate."""
        m, mc, mcp, inertia, inertia_prime = sum_mass_properties(self.effectors, y, self.m_hub, np.zeros(3),
                                                                 self.I_hub.copy())
        c = mc / m
        c_prime = mcp / m - mdot_sc * c / m / m
        return m, c, c_prime, inertia, inertia_prime

    def initial_state(self, r_CN_N, v_CN_N, sigma_BN, omega_BN_B) -> np.ndarray:
        """State whose system CoM has ``r_CN_N`` [m], ``v_CN_N`` [m/s]."""
        y = np.zeros(self.n_state)
        y[6:9] = sigma_BN
        y[9:12] = omega_BN_B
        for e in self.effectors:
            y[e.offset:e.offset + e.n_states] = e.initial_states()
        _, c, c_prime, _, _ = self.mass_properties(y, 0.0)
        NB = mrp_to_dcm(y[6:9]).T
        y[0:3] = np.asarray(r_CN_N, float) - NB @ c
        y[3:6] = np.asarray(v_CN_N, float) - NB @ (c_prime + np.cross(y[9:12], c))
        return y

    def com_state(self, y: np.ndarray):
        """System CoM position [m] and velocity [m/s] (Basilisk's ``c'``, zero mass flow term
        excluded: the kinematic CoM of the state)."""
        _, c, c_prime, _, _ = self.mass_properties(y, 0.0)
        NB = mrp_to_dcm(y[6:9]).T
        return y[0:3] + NB @ c, y[3:6] + NB @ (c_prime + np.cross(y[9:12], c))

    # ------------------------------------------------------------------ dynamics
    def derivative(self, t: float, y: np.ndarray, ydot: np.ndarray) -> None:
        """One derivative evaluation in Basilisk's order (mass props, gravity, contributions,
        hub solve, back-substitution)."""
        first = self.n_evaluations == 0
        self.n_evaluations += 1
        sigma, omega = y[6:9], y[9:12]
        BN = mrp_to_dcm(sigma)
        NB = BN.T
        mdot_sc = self._set_mass_rates(y, self.mass_flow(y, first))
        if self.update_only:
            mdot_sc = 0.0
            if self.tank is not None:
                self.tank.dynamics_mdot = 0.0
        elif self.tank is not None:
            self.tank.dynamics_mdot = self.tank.mdot
        m, c, c_prime, inertia, inertia_prime = self.mass_properties(y, mdot_sc)
        r_C = y[0:3] + NB @ c
        g_N = gravity_field(self.mu, r_C) if self.mu != 0.0 else np.zeros(3)
        A = m * np.eye(3)
        ct = skew(c)
        B = -m * ct
        C = m * ct
        D = inertia.copy()
        v_tr = (-2.0 * m * np.cross(omega, c_prime) - m * np.cross(omega, np.cross(omega, c))
                - 2.0 * mdot_sc * (c_prime + np.cross(omega, c)))
        v_rot = -np.cross(omega, inertia @ omega) - inertia_prime @ omega
        add_contributions(self.effectors, y, sigma, omega, g_N, BN, (A, B, C, D, v_tr, v_rot))
        F_g_B = m * (BN @ g_N)
        v_tr += F_g_B + self.F_B
        v_rot += np.cross(c, F_g_B) + self.tau_B
        A_inv = np.linalg.inv(A)
        omega_dot = np.linalg.solve(D - C @ A_inv @ B, v_rot - C @ A_inv @ v_tr)
        rddot_B = A_inv @ (v_tr - B @ omega_dot)
        ydot[0:3] = y[3:6]
        ydot[3:6] = NB @ rddot_B
        ydot[6:9] = 0.25 * mrp_rate_matrix(sigma) @ omega
        ydot[9:12] = omega_dot
        rddot_back = BN @ ydot[3:6]
        for e in self.effectors:
            e.derivatives(y, rddot_back, omega_dot, ydot)

    def post_step(self, y: np.ndarray) -> int:
        """MRP shadow switch after a step (``|sigma| > 1``)."""
        s2 = float(y[6:9] @ y[6:9])
        if s2 > 1.0:
            y[6:9] = -y[6:9] / s2
            return 1
        return 0

    def propagate(self, y0: np.ndarray, dt: float, n_steps: int, record_every: int = 1, compiled: bool = False):
        """RK4 with the shared fixed-step driver: this reference path (default) or, with
        ``compiled``, the numba kernel of :mod:`.varmass_kernel` (same equations, ~1e3x faster).

        Returns ``(times (k,), states (k, n))``.
        """
        from ...integrator import propagate_fixed_step

        if compiled:
            from . import varmass_kernel

            return varmass_kernel.propagate(self, y0, dt, n_steps, record_every)

        self.n_evaluations = 0
        t, s, _, _ = propagate_fixed_step(_rhs, _post, y0, dt, n_steps, record_every, self, compiled=False,
                                          state_names=self.state_names(), engine="bsm-varmass", progress=False)
        return t, s

    # ------------------------------------------------------------------ diagnostics
    def momentum_and_energy(self, y: np.ndarray):
        """Rotational angular momentum about the CoM (N frame) [kg m^2/s] and rotational
        energy incl. spring energy [J], of a state."""
        omega = y[9:12]
        NB = mrp_to_dcm(y[6:9]).T
        m, c, c_prime, _, _ = self.mass_properties(y, 0.0)
        c_dot = c_prime + np.cross(omega, c)
        H = self.I_hub @ omega
        E = 0.5 * omega @ self.I_hub @ omega
        for e in self.effectors:
            H_j, E_j = e.momentum_and_energy(y, omega)
            H = H + H_j
            E += E_j
        H = H - m * np.cross(c, c_dot)
        E -= 0.5 * m * c_dot @ c_dot
        return NB @ H, E


def _rhs(t, y, model: VarMassBsm, ydot):
    model.derivative(t, y, ydot)


def _post(y, model: VarMassBsm):
    return model.post_step(y)
