"""Metrics of the orbit-raising burn (scenarioCompareVariableMass, as Basilisk's series documents them).

Engine-agnostic: :class:`VarMassHistory` holds the sampled quantities of one run (our BSM
fills it from its states with :func:`history_from_states`; a Basilisk run or another
engine fills it from its own outputs), :func:`burn_metrics` reduces it to the series'
metrics. SI units throughout; arrays have one row per sample.

Two orbit points: Basilisk's script forms the semi-major axis and the speed change from the
hub origin B (``r_BN_N``, ``v_BN_N``); the system CoM (``r_CN_N``, ``v_CN_N``) is the
physical one. They differ by ``[NB](c' + omega x c)`` (~1e-3 m/s here, ~1 m of semi-major
axis), so both are reported and agreement with Basilisk is judged on the hub's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .attitude import mrp_to_dcm, principal_angle_between
from .metrics import attitude_difference
from .spacecraft.propulsion import G0


@dataclass(frozen=True)
class VarMassHistory:
    """Sampled quantities of one variable-mass run.

    Parameters
    ----------
    t : (k,) times [s]
    r_BN_N, v_BN_N : (k, 3) hub origin position [m] and velocity [m/s], N frame
    r_CN_N, v_CN_N : (k, 3) system CoM position [m] and velocity [m/s], N frame
    sigma_BN : (k, 3) MRPs;  omega_BN_B : (k, 3) body rate [rad/s]
    m_tank : (k,) non-sloshing tank load [kg];  m_total : (k,) system mass [kg]
    c_B : (k, 3) system CoM from B, body frame [m]
    rho : (k, n) spring-mass-damper displacements [m] (n may be 0)
    phi, theta : (k,) pendulum angles [rad] (zeros without a pendulum)
    """

    t: np.ndarray
    r_BN_N: np.ndarray
    v_BN_N: np.ndarray
    r_CN_N: np.ndarray
    v_CN_N: np.ndarray
    sigma_BN: np.ndarray
    omega_BN_B: np.ndarray
    m_tank: np.ndarray
    m_total: np.ndarray
    c_B: np.ndarray
    rho: np.ndarray
    phi: np.ndarray
    theta: np.ndarray

    def __post_init__(self):
        k = np.asarray(self.t).shape[0] if np.ndim(self.t) == 1 else -1
        if k < 1:
            raise ValueError(f"t must be a non-empty 1-d array of times, got shape {np.shape(self.t)!r}")
        for name in ("r_BN_N", "v_BN_N", "r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "c_B"):
            a = np.asarray(getattr(self, name), float)
            if a.shape != (k, 3):
                raise ValueError(f"{name} must have shape ({k}, 3) (one row per sample), got {a.shape!r}")
            object.__setattr__(self, name, a)
        for name in ("m_tank", "m_total", "phi", "theta"):
            a = np.asarray(getattr(self, name), float)
            if a.shape != (k,):
                raise ValueError(f"{name} must have shape ({k},), got {a.shape!r}")
            object.__setattr__(self, name, a)
        rho = np.asarray(self.rho, float)
        if rho.ndim != 2 or rho.shape[0] != k:
            raise ValueError(f"rho must have shape ({k}, n_smd), got {rho.shape!r}")
        object.__setattr__(self, "rho", rho)
        object.__setattr__(self, "t", np.asarray(self.t, float))


def semi_major_axis(mu: float, r_N: np.ndarray, v_N: np.ndarray) -> np.ndarray:
    """Vis-viva semi-major axis ``1 / (2/|r| - |v|^2/mu)`` [m] per row (Basilisk's script form)."""
    _check_mu(mu)
    r = np.linalg.norm(np.atleast_2d(r_N), axis=1)
    v = np.linalg.norm(np.atleast_2d(v_N), axis=1)
    return 1.0 / (2.0 / r - v * v / mu)


def velocity_frame(r_N: np.ndarray, v_N: np.ndarray) -> np.ndarray:
    """The velocity-aligned frame [VN] (rows: x = y x z, y along r x v, z along v), (k, 3, 3)."""
    r = np.atleast_2d(np.asarray(r_N, float))
    v = np.atleast_2d(np.asarray(v_N, float))
    z = v / np.linalg.norm(v, axis=1, keepdims=True)
    h = np.cross(r, v)
    y = h / np.linalg.norm(h, axis=1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=1)


def angle_to_velocity_frame(sigma_BN: np.ndarray, r_N: np.ndarray, v_N: np.ndarray) -> np.ndarray:
    """Principal angle [rad] between the body frame and the instantaneous velocity-aligned
    frame of ``r_N``, ``v_N``, per row (``4 atan |sigma_rel|``, accurate near 0)."""
    s = np.atleast_2d(np.asarray(sigma_BN, float))
    VN = velocity_frame(r_N, v_N)
    return np.array([principal_angle_between(mrp_to_dcm(sigma), vn) for sigma, vn in zip(s, VN)])


def rocket_delta_v(isp: float, m0: float, m1: float) -> float:
    """Tsiolkovsky ``g0 Isp ln(m0/m1)`` [m/s]."""
    if not (math.isfinite(isp) and isp > 0.0):
        raise ValueError(f"isp must be finite and > 0 [s], got {isp!r}")
    if not (m0 > 0.0 and m1 > 0.0 and math.isfinite(m0) and math.isfinite(m1)):
        raise ValueError(f"m0, m1 must be finite and > 0 [kg], got {m0!r}, {m1!r}")
    return G0 * isp * math.log(m0 / m1)


def burn_metrics(h: VarMassHistory, mu: float, isp: float) -> dict:
    """The series' metrics of one run, at its last sample against its first.

    Returns
    -------
    dict
        ``propellant_depleted_fraction`` (of the tank load, Basilisk's), ``wet_mass_change_fraction``,
        ``mass_initial_kg``, ``mass_final_kg``, ``propellant_used_kg``,
        ``semi_major_axis_rise_m`` (hub origin, Basilisk's script), ``semi_major_axis_rise_com_m``,
        ``speed_change_m_s`` (hub origin), ``speed_change_com_m_s``, ``rocket_delta_v_m_s``,
        ``com_shift_B_m`` (3, c(T) - c(0) in B), ``angle_to_velocity_frame_rad`` (at the end, the
        frame of the CoM's r and v), ``angle_to_velocity_frame_max_rad``,
        ``angle_to_velocity_frame_hub_rad`` (at the end, the frame of the hub origin's r and v),
        ``pitch_rate_retention`` (omega_y(T) / omega_y(0)), ``max_abs_rho_m`` (n), ``max_abs_phi_rad``,
        ``max_abs_theta_rad``.
    """
    _check_mu(mu)
    a_hub = semi_major_axis(mu, h.r_BN_N[[0, -1]], h.v_BN_N[[0, -1]])
    a_com = semi_major_axis(mu, h.r_CN_N[[0, -1]], h.v_CN_N[[0, -1]])
    speed_hub = np.linalg.norm(h.v_BN_N[[0, -1]], axis=1)
    speed_com = np.linalg.norm(h.v_CN_N[[0, -1]], axis=1)
    angle = angle_to_velocity_frame(h.sigma_BN, h.r_CN_N, h.v_CN_N)
    angle_hub = angle_to_velocity_frame(h.sigma_BN[[-1]], h.r_BN_N[[-1]], h.v_BN_N[[-1]])[0]
    if h.omega_BN_B[0, 1] == 0.0:
        raise ValueError("omega_BN_B: the initial pitch rate omega_y(0) is 0, the retention is undefined")
    m0, m1 = float(h.m_total[0]), float(h.m_total[-1])
    return {
        "propellant_depleted_fraction": float(1.0 - h.m_tank[-1] / h.m_tank[0]),
        "wet_mass_change_fraction": float(1.0 - m1 / m0),
        "mass_initial_kg": m0,
        "mass_final_kg": m1,
        "propellant_used_kg": m0 - m1,
        "semi_major_axis_rise_m": float(a_hub[1] - a_hub[0]),
        "semi_major_axis_rise_com_m": float(a_com[1] - a_com[0]),
        "speed_change_m_s": float(speed_hub[1] - speed_hub[0]),
        "speed_change_com_m_s": float(speed_com[1] - speed_com[0]),
        "rocket_delta_v_m_s": rocket_delta_v(isp, m0, m1),
        "com_shift_B_m": (h.c_B[-1] - h.c_B[0]).tolist(),
        "angle_to_velocity_frame_rad": float(angle[-1]),
        "angle_to_velocity_frame_max_rad": float(angle.max()),
        "angle_to_velocity_frame_hub_rad": float(angle_hub),
        "pitch_rate_retention": float(h.omega_BN_B[-1, 1] / h.omega_BN_B[0, 1]),
        "max_abs_rho_m": np.abs(h.rho).max(axis=0).tolist() if h.rho.shape[1] else [],
        "max_abs_phi_rad": float(np.abs(h.phi).max()),
        "max_abs_theta_rad": float(np.abs(h.theta).max()),
    }


def burn_differences(a: VarMassHistory, b: VarMassHistory, metrics_a: dict, metrics_b: dict) -> dict[str, float]:
    """Run ``b`` against run ``a`` (same grid; ``metrics_*``: their :func:`burn_metrics`):
    ``attitude_max_rad`` and ``attitude_final_rad`` (principal angle), ``mass_max_abs_kg``
    and ``tank_mass_max_abs_kg`` (largest |difference| of system mass and tank load), and
    ``angle_to_velocity_frame_diff_rad`` (b's final angle to the velocity frame minus a's)."""
    att = attitude_difference(a.sigma_BN, b.sigma_BN)
    return {
        "attitude_max_rad": float(att.max()),
        "attitude_final_rad": float(att[-1]),
        "mass_max_abs_kg": float(np.abs(a.m_total - b.m_total).max()),
        "tank_mass_max_abs_kg": float(np.abs(a.m_tank - b.m_tank).max()),
        "angle_to_velocity_frame_diff_rad": metrics_b["angle_to_velocity_frame_rad"]
        - metrics_a["angle_to_velocity_frame_rad"],
    }


def history_from_states(model, t: np.ndarray, states: np.ndarray, depletion_velocity: bool = False) -> VarMassHistory:
    """A :class:`VarMassHistory` of states in the layout of
    :class:`~dyncompare.engines.bsm.varmass.VarMassBsm` (``model``), e.g. its propagation.

    Vectorized over the samples; the same mass properties as ``model.mass_properties`` (tank
    load clamped at 0).

    Parameters
    ----------
    depletion_velocity : bool
        False (default): the CoM velocity of ``model.com_state``, ``c'`` from the effectors'
        motion only. True: ``c'`` is the whole derivative of ``c``, adding the migration of
        the CoM as the propellant leaves, ``(sum_j mdot_j r_j - mdot c) / m`` (~3e-5 m/s
        here), at the full flow from the second sample on and zero flow at the first (no
        derivative evaluated yet): Basilisk's ``v_CN_N`` output (its post-integration
        ``centerOfMassPrimeSC``, matched to 1e-16 m/s).
    """
    y = np.atleast_2d(np.asarray(states, float))
    if y.shape[1] != model.n_state:
        raise ValueError(f"states must have {model.n_state} columns (the model's layout), got {y.shape[1]}")
    k = y.shape[0]
    m = np.full(k, model.m_hub)
    mc = np.zeros((k, 3))
    mcp = np.zeros((k, 3))
    m_tank = np.zeros(k)
    if model.tank is not None:
        m_tank = y[:, model.tank.offset]
        m_T = np.maximum(m_tank, 0.0)
        m = m + m_T
        mc += m_T[:, None] * model.tank.r
    phi = theta = np.zeros(k)
    if model.pendulum is not None:
        p = model.pendulum
        o = p.offset
        phi, theta, phid, thd, m_P = (y[:, o + i] for i in range(5))
        cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
        L = p.L
        l = np.column_stack([L * cf * ct, L * sf * ct, -L * st]) @ p.P.T
        lp = np.column_stack([L * (-phid * sf * ct - thd * cf * st), L * (phid * cf * ct - thd * sf * st),
                              -L * thd * ct]) @ p.P.T
        m = m + m_P
        mc += m_P[:, None] * (p.d + l)
        mcp += m_P[:, None] * lp
    for e in model.smds:
        rho, rhod, m_s = y[:, e.offset], y[:, e.offset + 1], y[:, e.offset + 2]
        m = m + m_s
        mc += m_s[:, None] * (e.r_P + rho[:, None] * e.p)
        mcp += (m_s * rhod)[:, None] * e.p
    c = mc / m[:, None]
    cp = mcp / m[:, None]
    if depletion_velocity and model.tank is not None:
        cp = cp + _depletion_rate(model, y, m, c)
    NB = np.array([mrp_to_dcm(sigma).T for sigma in y[:, 6:9]])
    r_C = y[:, 0:3] + np.einsum("kij,kj->ki", NB, c)
    v_C = y[:, 3:6] + np.einsum("kij,kj->ki", NB, cp + np.cross(y[:, 9:12], c))
    rho = y[:, [e.offset for e in model.smds]] if model.smds else np.zeros((k, 0))
    return VarMassHistory(t, y[:, 0:3], y[:, 3:6], r_C, v_C, y[:, 6:9], y[:, 9:12], m_tank, m, c, rho, phi, theta)


def _depletion_rate(model, y: np.ndarray, m: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``(sum_j mdot_j r_j - mdot c) / m`` per sample (k, 3): the propellant masses deplete in
    proportion at the model's flow (zero at the first sample and once the tank is empty)."""
    k = y.shape[0]
    parts = [(np.maximum(y[:, model.tank.offset], 0.0), np.broadcast_to(model.tank.r, (k, 3)))]
    if model.pendulum is not None:
        p = model.pendulum
        o = p.offset
        phi, theta = y[:, o], y[:, o + 1]
        l = np.column_stack([p.L * np.cos(phi) * np.cos(theta), p.L * np.sin(phi) * np.cos(theta),
                             -p.L * np.sin(theta)]) @ p.P.T
        parts.append((y[:, o + 4], p.d + l))
    for e in model.smds:
        parts.append((y[:, e.offset + 2], e.r_P + y[:, e.offset][:, None] * e.p))
    total = sum(mj for mj, _ in parts)
    flow = np.where(total > 0.0, model.mass_flow(y[0], first=False), 0.0)
    flow[0] = 0.0
    safe = np.where(total > 0.0, total, 1.0)
    src = sum((-(mj / safe) * flow)[:, None] * rj for mj, rj in parts)
    return (src + flow[:, None] * c) / m[:, None]


def _check_mu(mu: float) -> None:
    if not (math.isfinite(mu) and mu > 0.0):
        raise ValueError(f"mu must be finite and > 0 [m^3/s^2], got {mu!r}")
