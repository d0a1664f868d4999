"""Invariants of both engines under random valid inputs (hypothesis).

Random spacecraft (hub mass, inertia and CoM offset; 0-3 wheels on random unit axes with
random js/jt and speeds; 0-2 undamped panels with random hinge points, random [HB]
rotations, d, inertia, stiffness, theta0 and rate), free floating, no damping and no
motor torque, compiled (fast) paths:

* each engine conserves its own total angular momentum about the system CoM, its total
  energy and the position of the system CoM at rest, to the RK4 truncation level. The
  step is chosen per example from an upper bound ``w_b`` of the fastest rate
  (:func:`rate_bound`): ``dt = min(0.02 s, 0.025 / w_b)``. Each invariant must both be
  below a stated tolerance at ``dt / 2`` and drop by at least 2^3 from ``dt`` to
  ``dt / 2`` (RK4 gives 2^4 for momentum and CoM, 2^5 for the energy dissipation; a
  modelling error does not shrink with dt), unless it is at round-off already;
* with gravity, the system CoM of a compact spacecraft (hub + wheels, every mass at the
  hub origin) follows the Kepler orbit (a in [6800, 20000] km, e < 0.5, a fifth of an
  orbit, ``n_p dt <= 0.01`` with ``n_p`` the rate at periapsis): the error at the finer
  step is below ``0.1 a (n_p dt)^4`` and the error ratio between ``2 dt`` and ``dt`` is
  2^4 within 25 %;
* the two engines agree on random free-floating spacecraft (general hub tensors, wheel
  bodies of 1e-12 kg) to ``1e-10`` in hub rates, wheel speeds and hinge states, and to
  ``1e-9`` rad in hub attitude at ``dt / 2`` (MRP against quaternion: RK4 truncation,
  which must shrink from ``dt`` to ``dt / 2``).

Three model findings are kept as strict xfails at the end (each documents a fix).

Example counts are bounded (the file runs in well under a minute) and derandomized, so CI
sees the same examples on every run; a failing example is shrunk and printed by
hypothesis. ``DYNCOMPARE_HYPOTHESIS_SCALE=10`` runs ten times as many examples locally.
"""

from __future__ import annotations

import dataclasses
import math
import os

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from dyncompare.case import Case, InitialState, PointMassGravity, TimeGrid
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco.engine import MujocoMultibodyEngine
from dyncompare.engines.mujoco.model import multibody_model
from dyncompare.integrator import propagate_fixed_step
from dyncompare.jit import JIT_ENABLED
from dyncompare.metrics import attitude_difference
from dyncompare.orbits import MU_EARTH, ClassicalElements, KeplerOrbit, elements_to_rv
from dyncompare.spacecraft import HingedPanel, Hub, ReactionWheel, Spacecraft

COMPILED = JIT_ENABLED  # the fast paths (the reference paths are compared elsewhere)
SCALE = max(1, int(os.environ.get("DYNCOMPARE_HYPOTHESIS_SCALE", "1")))


def _settings(n: int):
    return settings(
        max_examples=n * SCALE,
        deadline=None,
        derandomize=True,  # same examples on every run (CI reproducible)
        database=None,  # nothing written into the working tree
        print_blob=True,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


# ---------------------------------------------------------------------------- strategies


def _num(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _unit_quaternion(u) -> np.ndarray:
    """Shoemake's uniform random rotation from three numbers in [0, 1]."""
    u1, u2, u3 = u
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    return np.array([a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
                     b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)])


def _unit_vector(u) -> np.ndarray:
    """Uniform direction from ``(cos(polar angle), azimuth / 2 pi)`` in [-1, 1] x [0, 1]."""
    z, phi = u[0], 2.0 * math.pi * u[1]
    s = math.sqrt(max(0.0, 1.0 - z * z))
    return np.array([s * math.cos(phi), s * math.sin(phi), z])


def _dcm_from_quaternion(q) -> np.ndarray:
    """Proper rotation matrix of the (normalized) quaternion ``(w, x, y, z)``."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


rotations = st.tuples(*[_num(0.0, 1.0)] * 3).map(lambda u: _dcm_from_quaternion(_unit_quaternion(u)))
unit_vectors = st.tuples(_num(-1.0, 1.0), _num(0.0, 1.0)).map(_unit_vector)


@st.composite
def principal_moments(draw, lo: float, hi: float) -> np.ndarray:
    """Three principal moments in ``[lo, hi]``-ish obeying the triangle inequality:
    ``I3 = |I1 - I2| + t 2 min(I1, I2)``, ``t`` in [0.05, 0.99] (t = 1, a flat plate, is on the edge of what MuJoCo accepts)."""
    i1, i2 = draw(_num(lo, hi)), draw(_num(lo, hi))
    t = draw(_num(0.05, 0.99))
    return np.array([i1, i2, abs(i1 - i2) + t * 2.0 * min(i1, i2)])


@st.composite
def hubs(draw, principal_axes: bool = False, centred: bool = False) -> Hub:
    moments = draw(principal_moments(50.0, 1000.0))  # [kg m^2]
    R = np.eye(3) if principal_axes else draw(rotations)
    # MuJoCo snaps an inertial frame within ~1e-6 of the body frame onto it ("sameframe"):
    # sub-micron CoM offsets and principal axes a few 1e-8 rad off the hub axes are dropped
    # (test_mujoco_keeps_a_sub_micron_hub_com_offset). Such near-aligned draws are made
    # exactly aligned, so the engines are compared on the same model.
    if np.all(np.abs(np.abs(R) - np.round(np.abs(R))) < 1e-4):
        R = np.round(R)
    offset = np.zeros(3) if centred else np.array(draw(st.tuples(*[_num(-0.2, 0.2)] * 3)))  # [m]
    if np.linalg.norm(offset) < 1e-5:
        offset = np.zeros(3)
    return Hub(draw(_num(50.0, 2000.0)), R @ np.diag(moments) @ R.T, offset)


@st.composite
def wheels(draw, name: str, max_speed: float = 50.0, mass: float = 1e-9) -> tuple[ReactionWheel, float]:
    """``(wheel, initial speed [rad/s])``."""
    js = draw(_num(0.01, 0.2))  # [kg m^2]
    # 2 jt >= js; the thin disc 2 jt = js itself fails MuJoCo's compiler on a skewed axis
    # (test_mujoco_builds_a_thin_disc_wheel_on_a_skewed_axis), so keep 0.1 % off it
    jt = js * draw(_num(0.5005, 2.0))
    # ``mass``: only the MuJoCo wheel bodies carry it (the balanced BSM wheels none)
    return ReactionWheel(name, draw(unit_vectors), js, jt, mass), draw(_num(-max_speed, max_speed))


@st.composite
def panels(draw, name: str) -> tuple[HingedPanel, float, float]:
    """``(panel, theta0 [rad], theta_dot0 [rad/s])``."""
    panel = HingedPanel(
        name,
        mass=draw(_num(5.0, 100.0)),  # [kg]
        inertia_S=draw(principal_moments(2.0, 50.0)),  # [kg m^2]
        d=draw(_num(0.3, 3.0)),  # [m]
        k=draw(_num(0.0, 200.0)),  # [N m/rad]
        c=0.0,
        r_HB_B=np.array(draw(st.tuples(*[_num(-2.0, 2.0)] * 3))),  # [m]
        dcm_HB=draw(rotations),
    )
    return panel, draw(_num(-1.0, 1.0)), draw(_num(-0.5, 0.5))


@st.composite
def hub_rates(draw, lo: float = 0.01, hi: float = 0.1) -> np.ndarray:
    return draw(unit_vectors) * draw(_num(lo, hi))  # [rad/s]


def initial_state(ws, ps, omega0, r_CN_N=(0.0, 0.0, 0.0), v_CN_N=(0.0, 0.0, 0.0)) -> InitialState:
    """Attitude identity, hub rate ``omega0``, the drawn wheel speeds and hinge states."""
    return InitialState(np.asarray(r_CN_N, float), np.asarray(v_CN_N, float), omega_BN_B=np.asarray(omega0, float),
                        wheel_speeds=np.array([w[1] for w in ws]), hinge_theta=np.array([p[1] for p in ps]),
                        hinge_theta_dot=np.array([p[2] for p in ps]))


@st.composite
def free_floating_cases(draw, principal_axes: bool = False, wheel_mass: float = 1e-9):
    """``(spacecraft, initial state)``: hub, 0-3 wheels, 0-2 undamped panels, no torques,
    free floating at rest at the origin."""
    hub = draw(hubs(principal_axes=principal_axes))
    ws = [draw(wheels(f"rw{i}", mass=wheel_mass)) for i in range(draw(st.integers(0, 3)))]
    ps = [draw(panels(f"panel{i}")) for i in range(draw(st.integers(0, 2)))]
    sc = Spacecraft(hub, [w[0] for w in ws], [p[0] for p in ps])
    init = initial_state(ws, ps, draw(hub_rates()))
    note(describe(sc, init))
    return sc, init


def describe(sc: Spacecraft, init: InitialState) -> str:
    lines = [f"hub m={sc.hub.mass!r} I={sc.hub.inertia_Bc_B.tolist()!r} r_BcB={sc.hub.r_BcB_B.tolist()!r}",
             f"omega0_B={np.asarray(init.omega_BN_B).tolist()!r}"]
    for w, Omega0 in zip(sc.wheels, init.wheel_speeds):
        lines.append(f"wheel g={w.spin_axis_B.tolist()!r} js={w.js!r} jt={w.jt!r} Omega0={float(Omega0)!r}")
    for p, th, thd in zip(sc.panels, init.hinge_theta, init.hinge_theta_dot):
        lines.append(f"panel m={p.mass!r} I_S={p.inertia_S.tolist()!r} d={p.d!r} k={p.k!r} r_HB={p.r_HB_B.tolist()!r} "
                     f"HB={p.dcm_HB.tolist()!r} theta0={float(th)!r} theta_dot0={float(thd)!r}")
    return "\n".join(lines)


def make_case(sc: Spacecraft, init: InitialState, dt: float, n_steps: int, record_every: int,
              mu: float = 0.0) -> Case:
    """The case both engines are built from (free space unless ``mu`` > 0)."""
    return Case(sc, init, TimeGrid(dt, n_steps, record_every), PointMassGravity(mu) if mu > 0 else None)


# ---------------------------------------------------------------------------- helpers


def rate_bound(sc: Spacecraft, init: InitialState) -> float:
    """An upper bound of the fastest angular rate of the free motion [rad/s].

    A panel mode is at most ``sqrt(k (1/I_s2 + 1/I_hub,min))`` (each side's inertia about
    the hinge axis is at least its central one); wheel gyroscopics add ``sum js |Omega| /
    I_hub,min``; the initial hub and hinge rates count as they are.
    """
    i_min = np.linalg.eigvalsh(sc.bsm_hub_inertia)[0]
    rates = [np.linalg.norm(init.omega_BN_B),
             sum(w.js * abs(Omega0) for w, Omega0 in zip(sc.wheels, init.wheel_speeds)) / i_min]
    for p, thd in zip(sc.panels, init.hinge_theta_dot):
        rates.append(math.sqrt(p.k * (1.0 / p.inertia_S[1] + 1.0 / i_min)))
        rates.append(abs(thd))
    return max(rates)


def free_step(sc: Spacecraft, init: InitialState, horizon: float = 10.0) -> tuple[float, int]:
    """``(dt, n_steps)`` over ``horizon`` [s]: ``dt <= min(0.02, 0.025 / rate_bound)``."""
    dt = min(0.02, 0.025 / rate_bound(sc, init))
    n = int(math.ceil(horizon / dt))
    return horizon / n, n


def states(engine, h: float, n_steps: int, record_every: int) -> np.ndarray:
    """Recorded states (the t = 0 post-step applied first, as ``Engine.propagate`` does)."""
    rhs, post_step, args = engine.kernels(COMPILED)
    y0 = engine.initial_state()
    post_step(y0, args)
    return propagate_fixed_step(rhs, post_step, y0, h, n_steps, record_every, args, compiled=COMPILED)[1]


def bsm_invariants(engine: BsmEngine, ys: np.ndarray):
    """Angular momentum about the system CoM [N m s] (N frame), energy [J], CoM [m]."""
    H, E = zip(*(engine.momentum_and_energy(y) for y in ys))
    traj = engine.outputs(np.zeros(len(ys)), ys)
    return np.array(H), np.array(E), traj.r_CN_N


def mujoco_invariants(engine: MujocoMultibodyEngine, ys: np.ndarray):
    """H about the system CoM, energy and CoM from MuJoCo's bodies (the engine's own
    diagnostics: ``MujocoMultibodyEngine.invariants``)."""
    return engine.invariants(ys)


def drifts(H, E, C, length: float) -> dict[str, float]:
    """Largest deviations from t = 0: momentum relative to ``|H0|``, energy relative to
    ``|E0|``, CoM relative to the spacecraft's ``length`` [m]."""
    return {
        "momentum": float(np.abs(H - H[0]).max() / np.linalg.norm(H[0])),
        "energy": float(np.abs(E - E[0]).max() / abs(E[0])),
        "com": float(np.abs(C - C[0]).max() / length),
    }


def spacecraft_length(sc: Spacecraft) -> float:
    """Largest hub-origin-to-CoM distance of a body, at least 1 m."""
    r = [np.linalg.norm(sc.hub.r_BcB_B)] + [np.linalg.norm(p.r_HB_B) + p.d for p in sc.panels]
    return max(1.0, *r)


# Stated tolerances at dt/2 (relative, see drifts()), about 10x the largest values over
# 3000 random examples (both engines): momentum 8e-8, energy 2e-10, CoM 1.6e-9. These are
# RK4 truncation, which the halving check confirms example by example (measured ratios
# 15-16 for momentum and CoM, >= 12.7 for the energy where it is above round-off).
CONSERVATION_TOL = {"momentum": 1e-6, "energy": 2e-9, "com": 2e-8}
# Below this a drift is round-off: ~1e-16 per step over ~1e4 steps, with margin.
ROUND_OFF = 1e-11
# Halving dt must shrink a truncation error by at least this (RK4: 16 or 32).
MIN_HALVING_RATIO = 8.0


def check_conservation(name: str, coarse: dict[str, float], fine: dict[str, float]) -> None:
    for q, tol in CONSERVATION_TOL.items():
        assert fine[q] <= tol, f"{name}: {q} drift {fine[q]:.3e} > {tol:g} at dt/2 (dt: {coarse[q]:.3e})"
        assert fine[q] <= coarse[q] / MIN_HALVING_RATIO + ROUND_OFF, (
            f"{name}: {q} drift {coarse[q]:.3e} at dt, {fine[q]:.3e} at dt/2: does not shrink like RK4 truncation"
        )


# ---------------------------------------------------------------------------- tests


@_settings(40)
@given(free_floating_cases())
def test_free_floating_bsm_conserves_momentum_energy_and_com(case):
    sc, init = case
    dt, n = free_step(sc, init)
    engine = BsmEngine(make_case(sc, init, dt, n, n // 10))
    length = spacecraft_length(sc)
    coarse = drifts(*bsm_invariants(engine, states(engine, dt, n, n // 10)), length)
    fine = drifts(*bsm_invariants(engine, states(engine, dt / 2, 2 * n, n // 5)), length)
    note(f"dt={dt!r} n={n} coarse={coarse} fine={fine}")
    check_conservation("bsm", coarse, fine)


@_settings(40)
@given(free_floating_cases())
def test_free_floating_mujoco_conserves_momentum_energy_and_com(case):
    sc, init = case
    dt, n = free_step(sc, init)
    engine = MujocoMultibodyEngine(make_case(sc, init, dt, n, n // 10))
    length = spacecraft_length(sc)
    coarse = drifts(*mujoco_invariants(engine, states(engine, dt, n, n // 10)), length)
    fine = drifts(*mujoco_invariants(engine, states(engine, dt / 2, 2 * n, n // 5)), length)
    note(f"dt={dt!r} n={n} coarse={coarse} fine={fine}")
    check_conservation("mujoco", coarse, fine)


# Cross-engine tolerances. The engines integrate the same hub rates, wheel speeds and
# hinge coordinates with the same RK4: those agree to round-off (measured <= 4e-12 over
# 3000 random examples). The hub attitudes (MRP against quaternion) differ by RK4
# truncation (measured <= 2.2e-9 rad at dt, <= 1.5e-10 at dt/2, ratios >= 13.7), so the
# attitude is compared at dt/2 and must shrink from dt to dt/2. The wheel bodies get 1e-12 kg: with the
# default 1e-9 kg, up to 2 m from the system CoM of a 30 kg m^2 hub, the MuJoCo model
# differs by ~1e-10 relative (measured 3e-10 rad/s in the rates, proportional to the mass).
CROSS_TOL = {"attitude": 1e-9, "omega": 1e-10, "wheel_speeds": 1e-10, "theta": 1e-10, "theta_dot": 1e-10}


def cross_differences(sc: Spacecraft, init: InitialState, dt: float, n: int, every: int) -> dict[str, float]:
    case = make_case(sc, init, dt, n, every)
    b = BsmEngine(case).propagate(compiled=COMPILED)
    m = MujocoMultibodyEngine(case).propagate(compiled=COMPILED)
    return {
        "attitude": float(attitude_difference(b.sigma_BN, m.sigma_BN).max()),
        "omega": float(np.abs(b.omega_BN_B - m.omega_BN_B).max()),
        "wheel_speeds": float(np.abs(b.wheel_speeds - m.wheel_speeds).max(initial=0.0)),
        "theta": float(np.abs(b.panel_theta - m.panel_theta).max(initial=0.0)),
        "theta_dot": float(np.abs(b.panel_theta_dot - m.panel_theta_dot).max(initial=0.0)),
    }


@_settings(40)
@given(free_floating_cases(wheel_mass=1e-12))
def test_engines_agree_on_random_free_floating_spacecraft(case):
    sc, init = case
    dt, n = free_step(sc, init)
    coarse = cross_differences(sc, init, dt, n, n // 10)
    fine = cross_differences(sc, init, dt / 2, 2 * n, 2 * (n // 10))
    note(f"dt={dt!r} n={n} coarse={coarse} fine={fine}")
    for k, v in fine.items():
        assert v <= CROSS_TOL[k], f"{k}: BSM and MuJoCo differ by {v:.3e} > {CROSS_TOL[k]:g} at dt/2"
    assert fine["attitude"] <= coarse["attitude"] / MIN_HALVING_RATIO + 1e-12, (
        f"attitude difference {coarse['attitude']:.3e} at dt, {fine['attitude']:.3e} at dt/2: not RK4 truncation")


@st.composite
def orbits(draw) -> ClassicalElements:
    """Random elliptic orbits: a in [6800, 20000] km, e < 0.5, any orientation and phase."""
    angle = _num(0.0, 2.0 * math.pi)
    return ClassicalElements(draw(_num(6800e3, 20000e3)), draw(_num(0.0, 0.49)), draw(_num(0.0, math.pi)),
                             draw(angle), draw(angle), draw(angle))


@st.composite
def compact_cases(draw):
    """Hub (CoM at its origin) + 0-3 slowly spinning wheels, slow hub rate: the system CoM is
    the hub origin in both engines, and translation decouples from rotation."""
    hub = draw(hubs(centred=True))
    ws = [draw(wheels(f"rw{i}", max_speed=2.0)) for i in range(draw(st.integers(0, 3)))]
    sc = Spacecraft(hub, [w[0] for w in ws])
    init = initial_state(ws, [], draw(hub_rates(0.0, 0.005)))
    note(describe(sc, init))
    return sc, init


# Kepler (fine step dt = min(10 s, 0.01 / n_p), n_p the angular rate at periapsis): the CoM
# error at dt is below KEPLER_C a (n_p dt)^4 (measured up to 0.024 over 1900 examples), and
# the ratio of the errors at 2 dt and dt is 2^4 within 25 % (measured 14.5-16.3): the error
# is RK4 truncation, nothing else.
KEPLER_C = 0.1
KEPLER_RATIO = (16.0 / 1.25, 16.0 * 1.25)


@_settings(40)
@given(compact_cases(), orbits())
def test_compact_com_follows_kepler_to_rk4_truncation(case, oe):
    sc, init = case
    orbit = KeplerOrbit(MU_EARTH, oe)
    n_mean = orbit.mean_motion
    n_peri = n_mean * (1.0 + oe.e) ** 2 / (1.0 - oe.e**2) ** 1.5  # [rad/s] angular rate at periapsis
    dt = min(10.0, 0.01 / n_peri)  # [s] n_p dt <= 0.01
    n = int(round(0.2 * orbit.period / (2 * dt)))  # a fifth of an orbit at 2 dt
    r0, v0 = elements_to_rv(MU_EARTH, oe)
    errors = {}
    finals = {}
    orbiting = dataclasses.replace(init, r_CN_N=r0, v_CN_N=v0)
    for name, make in (("bsm", BsmEngine), ("mujoco", MujocoMultibodyEngine)):
        for h, steps in ((2 * dt, n), (dt, 2 * n)):
            traj = make(make_case(sc, orbiting, h, steps, steps // 4, mu=MU_EARTH)).propagate(compiled=COMPILED)
            truth, _ = orbit.states(traj.t_s)
            errors[name, h] = np.linalg.norm(traj.r_CN_N - truth, axis=1).max()
            finals[name, h] = traj.r_CN_N[-1]
    scale = oe.a * (n_peri * dt) ** 4  # [m] the RK4 truncation scale
    bound = KEPLER_C * scale
    note(f"dt={dt!r} n={n} errors={errors} scale={scale!r}")
    for name in ("bsm", "mujoco"):
        fine, coarse = errors[name, dt], errors[name, 2 * dt]
        assert fine <= bound, f"{name}: CoM {fine:.3e} m from Kepler > {bound:.3e} m"
        assert KEPLER_RATIO[0] <= coarse / fine <= KEPLER_RATIO[1], f"{name}: error ratio {coarse / fine:.2f} is not ~16"
    # same translational ODE in both: agreement far below the truncation error
    assert np.linalg.norm(finals["bsm", dt] - finals["mujoco", dt]) <= 1e-3 * errors["bsm", dt] + 1e-6


# ---------------------------------------------------------------------------- model finding


def test_mujoco_reproduces_a_general_hub_inertia_tensor():
    # MuJoCo's own diagonalization of `fullinertia` (mju_eig3) reproduces a general tensor
    # only to ~1e-7 relative; engines/mujoco/model.py therefore passes numpy's eigh as
    # `inertia` + `iquat` for non-diagonal tensors (2e-15).
    R = _dcm_from_quaternion([0.3, -0.5, 0.7, 0.4])
    inertia = R @ np.diag([450.0, 380.0, 300.0]) @ R.T  # [kg m^2]
    m = multibody_model(Spacecraft(Hub(600.0, inertia)))
    q = np.empty(9)
    mujoco.mju_quat2Mat(q, m.body_iquat[1])
    q = q.reshape(3, 3)
    rebuilt = q @ np.diag(m.body_inertia[1]) @ q.T
    assert np.abs(rebuilt - inertia).max() <= 1e-12 * np.abs(inertia).max()


def test_mujoco_builds_a_thin_disc_wheel_on_a_skewed_axis():
    # a thin disc (2 jt = js) on a skewed axis: eigh's principal moments miss A + B >= C by
    # an ulp; engines.mujoco.model._principal clamps them so MuJoCo compiles it
    wheel = ReactionWheel("rw", [1.0, 1.0, 1.0], js=0.08, jt=0.04)  # the description accepts it
    multibody_model(Spacecraft(Hub(600.0, np.diag([400.0, 380.0, 360.0])), [wheel]))


@pytest.mark.xfail(strict=True, reason=(
    "MuJoCo marks an inertial frame 'sameframe' with its body frame (body_sameframe) when the CoM "
    "offset is below ~1e-6 m, or the principal axes are a few 1e-8 rad off the body axes, and then "
    "uses the body frame; the BSM keeps the exact values, so the engines differ (measured 1e-8 rad "
    "in the hinge angle over 10 s for a 1.2e-7 m offset, 5e-10 rad/s for a 2e-8 rad axis tilt). "
    "The description should snap such offsets/tilts for both engines, or reject them"))
def test_mujoco_keeps_a_sub_micron_hub_com_offset():
    hub = Hub(1000.0, np.diag([600.0, 450.0, 330.0]), r_BcB_B=[1e-7, 0.0, 0.0])  # [m]
    sc = Spacecraft(hub)
    engine = MujocoMultibodyEngine(make_case(sc, InitialState(np.zeros(3), np.zeros(3)), 0.02, 1, 1))
    c_mujoco, _ = engine.initial_com_B()
    np.testing.assert_allclose(c_mujoco, sc.system_com_B([], include_wheels=True), rtol=0, atol=1e-15)
