"""What a case costs before it runs, and whether its step is stable for its fastest mode.

Both checks run when a :class:`~dyncompare.case.Case` is built, so a run that cannot fit
in memory, would take days, or would blow up at its second step is refused with a
``ValueError`` naming the parameter and the numbers, before any kernel starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: measured cost per RK4 step [s] on the 2-core reference machine (dyncompare bench,
#: scenarioCompareOrbit and scenarioCompareOrbitMultibody): fixed part + per wheel + per panel
STEP_COST_S = {
    "bsm": (0.60e-6, 0.05e-6, 0.40e-6),
    "mujoco": (5.0e-6, 1.1e-6, 1.1e-6),
    "basilisk_bsm": (14.0e-6, 1.0e-6, 8.0e-6),
    "basilisk_mjscene": (20.0e-6, 2.5e-6, 2.5e-6),
}
#: translation-only point mass [s per step]
POINT_MASS_STEP_COST_S = {"bsm": 0.2e-6, "mujoco": 4.0e-6, "basilisk_bsm": 5.0e-6, "basilisk_mjscene": 10.0e-6}
#: turning one recorded state into outputs (Python) [s per sample]
SAMPLE_COST_S = 40.0e-6
#: bytes per recorded sample and state component: records + the output arrays
BYTES_PER_COMPONENT = 8 * 3

#: |R(z)| <= 1 of classic RK4 along the imaginary axis: h |omega| <= 2 sqrt(2)
RK4_IMAGINARY_LIMIT = 2.0 * math.sqrt(2.0)


@dataclass(frozen=True)
class Cost:
    """Estimated cost of a case on its engines.

    Attributes
    ----------
    n_samples : int
    memory_bytes : int
        Recorded samples of every engine [bytes].
    wall_s : float
        Estimated propagation + output time of every engine [s].
    per_engine_s : dict
        The wall-time estimate per engine [s].
    """

    n_samples: int
    memory_bytes: int
    wall_s: float
    per_engine_s: dict


def estimate(case) -> Cost:
    """:class:`Cost` of ``case`` on ``case.engines`` from the measured per-step costs."""
    sc, g = case.spacecraft, case.grid
    n_w, n_p = len(sc.wheels), len(sc.panels)
    n_p += sum(c.n_segments for c in sc.chains)  # a chain segment costs about what a panel does
    sizes = case.state_size
    per = {}
    memory = 0
    for e in case.engines:
        if case.translational_only:
            step = POINT_MASS_STEP_COST_S[e]
        else:
            fixed, wheel, panel = STEP_COST_S[e]
            step = fixed + wheel * n_w + panel * n_p
        per[e] = g.n_steps * step + g.n_samples * SAMPLE_COST_S
        memory += g.n_samples * sizes.get(e.replace("basilisk_", "").replace("mjscene", "mujoco"), 20) * BYTES_PER_COMPONENT
    return Cost(g.n_samples, int(memory), float(sum(per.values())), per)


def check_budget(case) -> None:
    """``ValueError`` naming the sampling or horizon parameter when ``case`` exceeds its budget."""
    c = estimate(case)
    g, b = case.grid, case.budget
    gib = c.memory_bytes / 2**30
    if gib > b.max_memory_gib:
        raise ValueError(
            f"parameter {g.record_name!r} (or {g.horizon_name!r}) gives {c.n_samples:.4g} samples per engine, "
            f"{gib:.3g} GiB of records for {len(case.engines)} engines; the limit is {b.max_memory_gib:g} GiB "
            f"(Budget.max_memory_gib): sample less often or shorten the horizon"
        )
    if c.wall_s > b.max_wall_s:
        raise ValueError(
            f"parameter {g.horizon_name!r} (or 'dt') gives {g.n_steps:.4g} steps, an estimated {c.wall_s:.3g} s "
            f"({c.wall_s / 3600:.3g} h) of propagation on {', '.join(case.engines)}; the limit is {b.max_wall_s:g} s "
            f"(Budget.max_wall_s): shorten the horizon or lengthen dt"
        )


@dataclass(frozen=True)
class Mode:
    """One eigenmode of the linearized motion at t = 0.

    Attributes
    ----------
    name : str
    eigenvalue : complex
        [1/s].
    dt_limit : float
        Largest RK4 step for which the mode is not amplified [s].
    """

    name: str
    eigenvalue: complex
    dt_limit: float

    @property
    def period_s(self) -> float:
        """``2 pi / |Im lambda|`` [s] (inf for a non-oscillating mode)."""
        im = abs(self.eigenvalue.imag)
        return 2.0 * math.pi / im if im > 0 else math.inf


def _rk4_gain(z: complex) -> float:
    return abs(1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0)


def rk4_step_limit(lam: complex) -> float:
    """Largest ``h`` with ``|R(h lam)| <= 1`` for classic RK4 (bisection along the ray) [s]."""
    r = abs(lam)
    if r == 0.0:
        return math.inf
    lo, hi = 0.0, 4.0 / r  # RK4's region lies inside |z| < 3
    if _rk4_gain(hi * lam) <= 1.0:
        return hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if _rk4_gain(mid * lam) <= 1.0:
            lo = mid
        else:
            hi = mid
    return lo


def periapsis_rate(mu: float, r_N, v_N) -> float:
    """Angular rate ``v_p / r_p`` of the orbit through ``(r_N, v_N)`` at its periapsis
    [rad/s]: the fastest rotation of the orbital motion (``sqrt(mu (1 + e) / r_p^3)``)."""
    r = np.asarray(r_N, float)
    v = np.asarray(v_N, float)
    h = np.cross(r, v)
    e = np.linalg.norm(np.cross(v, h) / mu - r / np.linalg.norm(r))
    r_p = float(h @ h) / (mu * (1.0 + e))
    if r_p <= 0.0:  # rectilinear: the fall passes through the centre
        return math.inf
    return math.sqrt(mu * (1.0 + e) / r_p**3)


def modes(case) -> list[Mode]:
    """Eigenmodes of the hinge springs and dampers, linearized at the initial configuration
    with the system's full mass matrix (MuJoCo's ``mj_fullM`` of the same description),
    the hub's rotation at its initial rate (the attitude kinematics, ``lambda = i |omega|``)
    and, in a gravity field, the orbit's rotation at periapsis (:func:`periapsis_rate`)."""
    out = []
    if case.mu > 0:
        rate = periapsis_rate(case.mu, case.initial.r_CN_N, case.initial.v_CN_N)
        out.append(Mode("orbit at periapsis", complex(0.0, rate), rk4_step_limit(complex(0.0, rate))))
    w = float(np.linalg.norm(case.initial.omega_BN_B))
    if w > 0 and not case.translational_only:
        out.append(Mode("hub rotation", complex(0.0, w), rk4_step_limit(complex(0.0, w))))
    sc = case.spacecraft
    if not any(p.k > 0 or p.c > 0 for p in sc.panels) and not sc.chains:
        return out
    import mujoco  # noqa: PLC0415

    from ..engines.mujoco.chain_model import chain_joint_name  # noqa: PLC0415
    from ..engines.mujoco.model import multibody_model, panel_joint_name  # noqa: PLC0415

    model = multibody_model(sc)
    data = mujoco.MjData(model)
    for p, th in zip(sc.panels, case.initial.hinge_theta):
        data.qpos[model.jnt_qposadr[model.joint(panel_joint_name(p.name)).id]] = th
    joints = [(panel_joint_name(p.name), p.name) for p in sc.panels]
    for k, ch in enumerate(sc.chains):
        for i, th in enumerate(case.chain_initial(k)[0]):
            data.qpos[model.jnt_qposadr[model.joint(chain_joint_name(ch.name, i)).id]] = th
            joints.append((chain_joint_name(ch.name, i), f"{ch.name} joint {i}"))
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    K = np.zeros((model.nv, model.nv))
    C = np.diag(model.dof_damping.copy())
    names = [""] * model.nv
    for joint, label in joints:
        j = model.joint(joint).id
        dof = model.jnt_dofadr[j]
        K[dof, dof] = model.jnt_stiffness[j]
        names[dof] = label
    n = model.nv
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam, vec = np.linalg.eig(A)
    for i, li in enumerate(lam):
        if abs(li) < 1e-12 * max(1.0, np.abs(lam).max()):
            continue
        dof = int(np.argmax(np.abs(vec[:n, i]) + np.abs(vec[n:, i])))
        label = f"hinge mode of {names[dof]}" if names[dof] else "coupled hinge mode"
        out.append(Mode(label, complex(li), rk4_step_limit(complex(li))))
    return out


def check_stability(case) -> None:
    """``ValueError`` naming ``dt`` when the RK4 step amplifies the fastest mode of ``case``."""
    h = case.grid.h
    bad = [m for m in modes(case) if h > m.dt_limit]
    if bad:
        m = min(bad, key=lambda m: m.dt_limit)
        raise ValueError(
            f"parameter 'dt' = {case.grid.dt!r} s is beyond RK4's stability limit for the {m.name} "
            f"(eigenvalue {m.eigenvalue.real:.4g}{m.eigenvalue.imag:+.4g}j 1/s, period {m.period_s:.4g} s): "
            f"expected dt <= {m.dt_limit:.4g} s"
        )
