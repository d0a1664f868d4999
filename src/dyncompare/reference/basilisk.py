"""Basilisk reference adapter: Basilisk's own engines, built from our spacecraft description.

Basilisk (PyPI ``bsk==2.12.1``) is the *reference* the project validates against; it is
never one of the two compared engines. This module builds, from one
:class:`~dyncompare.spacecraft.description.Spacecraft`,

* Basilisk's back-substitution ``spacecraft.Spacecraft`` (:func:`run_spacecraft`), with
  balanced ``reactionWheelStateEffector`` wheels, one ``hingedRigidBodyStateEffector`` per
  panel, an optional ``extForceTorque`` torque and point-mass gravity;
* Basilisk's MuJoCo scene ``MJScene`` (:func:`run_mjscene`) from the MJCF of our own
  MuJoCo engine's model (the ``MjSpec`` of :mod:`dyncompare.engines.mujoco.model`,
  exported by :func:`mjcf_from_spacecraft`: one model, compiled bit-identically on both
  sides, with the engine's names), with per-body ``NBodyGravity`` and the
  ``MJSystemCoM`` system centre of mass;
* the point-mass orbit of scenarioCompareOrbit on ``MJScene`` (:func:`run_mjscene_point_mass`,
  MJCF of :func:`mjcf_point_mass`).

Each is stepped by the Basilisk integrator of the case's scheme (:data:`INTEGRATORS`:
``svIntegratorEuler``, ``svIntegratorRK2``, ``svIntegratorRK4``, ``svIntegratorRKF45``,
``svIntegratorRKF78``; the adaptive pairs with ``relTol = absTol = case.tol``; see
:func:`check_integrator` for what Basilisk cannot do) with a task period of ``dt`` (integer
nanoseconds, ``int(dt*1e9 + 0.5)`` as ``macros.sec2nano``; the macro step of an adaptive
pair), recording every
``record_every`` ticks including t = 0 (0: only the final state, no recorders), and
returns our
:class:`~dyncompare.engines.base.Trajectory` (system CoM, hub attitude as the short MRP
set, wheel speeds, hinge angles). ``runtime_s`` is the wall time of
``ExecuteSimulation`` alone (setup excluded). Each ``build_*`` function returns a
:class:`BasiliskRun` (built and initialized, not propagated) for runtime protocols; the
``run_*`` functions are ``build_*(...).execute()``.

**One process, two libmujoco.** bsk bundles its own libmujoco. If another libmujoco is
already loaded into the process's *global* symbol scope (our MuJoCo engine's numba C-API
bridge keeps the ``mujoco`` package's library ``RTLD_LOCAL`` precisely to avoid this, but
other code might not), importing Basilisk's MuJoCo module aborts the whole process (``ERROR: resource decoder 'model/obj' is already
registered``, a hard exit). This module therefore imports Basilisk's MuJoCo support
eagerly when that is still safe (then a later global load is harmless: both engines give
bit-identical results either way); if it is no longer safe, every MJScene run is executed
in a fresh Python subprocess (``dyncompare.reference._basilisk_worker``) with identical
results, ``runtime_s`` still measured around ``ExecuteSimulation`` inside it. See
:func:`mjscene_in_process`; ``DYNCOMPARE_BASILISK_ISOLATE=1`` forces the subprocess.

Units are SI throughout (m, m/s, kg, kg m^2, rad, rad/s, N m, s). Initial attitude is
the identity (``sigma_BN = 0``), as in every scenario. See the :doc:`equations </book/equations>` for
what Basilisk does with these inputs.
"""

from __future__ import annotations

import ctypes
import math
import os
import pickle
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import warnings

import numpy as np

try:
    with warnings.catch_warnings():
        # Basilisk's utilities import tqdm.auto, which warns inside Jupyter without ipywidgets
        warnings.filterwarnings("ignore", message="IProgress not found")
        from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody, simIncludeRW
    import Basilisk as _bsk
    from Basilisk.architecture import messaging
    from Basilisk.simulation import (
        extForceTorque,
        hingedRigidBodyStateEffector,
        nHingedRigidBodyStateEffector,
        reactionWheelStateEffector,
        spacecraft,
        spinningBodyNDOFStateEffector,
        svIntegrators,
    )
except ImportError as _exc:  # pragma: no cover - exercised only without bsk
    raise ImportError(
        "dyncompare.reference.basilisk needs Basilisk, the reference implementation: "
        "pip install -e .[basilisk] (PyPI bsk==2.12.1, which bundles MJScene and its own "
        f"libmujoco 3.11); import failed with: {_exc}"
    ) from _exc

from ..attitude import mrp_shadow
from ..case import Case, TimeGrid, hub_origin_state
from ..engines.base import Trajectory
from ..spacecraft.description import Spacecraft


def _libmujoco_in_global_scope() -> bool:
    """True if some libmujoco's symbols are visible in the process's global scope."""
    try:
        return hasattr(ctypes.CDLL(None), "mj_version")
    except OSError:  # pragma: no cover - no dlopen(NULL) on this platform
        return False


_MJ_MODULES = None  # (Basilisk.simulation.mujoco, Basilisk.simulation.MJSystemCoM)
_MJ_UNAVAILABLE = ""  # why they could not be imported in this process
try:
    from Basilisk import hasBuildFeature as _has_build_feature

    _HAS_MJ = bool(_has_build_feature("mujoco"))
except ImportError:  # pragma: no cover - very old Basilisk
    _HAS_MJ = True
if not _HAS_MJ:  # pragma: no cover - PyPI bsk 2.12.1 has it
    _MJ_UNAVAILABLE = "this Basilisk build has no MuJoCo support (MJScene); install PyPI bsk==2.12.1"
elif _libmujoco_in_global_scope():
    _MJ_UNAVAILABLE = (
        "another libmujoco is loaded in this process's global symbol scope (e.g. by "
        "dyncompare.engines.mujoco.capi); importing Basilisk's MuJoCo here would abort the process"
    )
else:
    from Basilisk.simulation import MJSystemCoM as _MJSystemCoM
    from Basilisk.simulation import mujoco as _bsk_mujoco

    _MJ_MODULES = (_bsk_mujoco, _MJSystemCoM)

# our MuJoCo engine's model builders (the ``mujoco`` package keeps its libmujoco RTLD_LOCAL)
import mujoco  # noqa: E402

from ..engines.mujoco.chain_model import chain_body_name, chain_joint_name  # noqa: E402
from ..engines.mujoco.model import (  # noqa: E402
    HUB_BODY,
    POINT_MASS_BODY,
    model_differences,
    multibody_model,
    multibody_spec,
    panel_joint_name,
    point_mass_model,
    point_mass_spec,
    spec_to_xml,
    wheel_joint_name,
    wheel_motor_name,
)

__all__ = [
    "BASILISK_VERSION",
    "mjscene_in_process",
    "EXPECTED_BASILISK_VERSION",
    "BasiliskRun",
    "build_mjscene",
    "build_mjscene_point_mass",
    "build_spacecraft",
    "check_integrator",
    "INTEGRATORS",
    "mjcf_from_spacecraft",
    "mjcf_point_mass",
    "mjscene_initial_hub_state",
    "run_mjscene",
    "run_mjscene_point_mass",
    "run_spacecraft",
    "sec2nano",
]

#: Installed Basilisk version.
BASILISK_VERSION: str = str(getattr(_bsk, "__version__", "unknown"))
#: The version the reference figures of Basilisk's documentation were measured with.
EXPECTED_BASILISK_VERSION = "2.12.1"

_TASK = "dynTask"
_PROCESS = "dyn"


# --------------------------------------------------------------------------------------
# time grid
# --------------------------------------------------------------------------------------


def sec2nano(t: float) -> int:
    """Seconds to integer nanoseconds exactly as Basilisk's ``macros.sec2nano``
    (``int(t*1e9 + 0.5)``)."""
    return int(macros.sec2nano(float(t)))


@dataclass(frozen=True)
class _Grid:
    dt_ns: int
    n_steps: int
    record_every: int

    @property
    def stop_ns(self) -> int:
        return self.n_steps * self.dt_ns

    @property
    def record_ns(self) -> int:
        return self.record_every * self.dt_ns


def _grid(dt: float, n_steps: int, record_every: int) -> _Grid:
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number > 0 [s], got {dt!r}")
    dt_ns = sec2nano(dt)
    if dt_ns < 1:
        raise ValueError(f"dt must be at least 1 ns, got {dt!r} s")
    if isinstance(n_steps, bool) or int(n_steps) != n_steps or n_steps < 0:
        raise ValueError(f"n_steps must be an integer >= 0, got {n_steps!r}")
    if isinstance(record_every, bool) or int(record_every) != record_every or record_every < 0:
        raise ValueError(f"record_every must be an integer >= 0 (0: final state only), got {record_every!r}")
    return _Grid(dt_ns, int(n_steps), int(record_every))


#: the engine options each Basilisk build models (only their defaults: Basilisk has no switches)
_MODELLED_OPTIONS = {"basilisk_mjscene": ("mujoco_gravity", "mujoco_frame"),
                     "basilisk_bsm": ("bsm_gravity_gradient",), "basilisk_nhinged": ("bsm_gravity_gradient",),
                     "basilisk_ndof": ("bsm_gravity_gradient",)}


def _case_grid(case: Case, grid: TimeGrid | None, engine: str) -> _Grid:
    """The grid of a Basilisk build of ``case`` (``grid`` or the case's), in nanoseconds.
    Every builder starts here, so a case whose options for this kind of engine are not the
    defaults is refused here: Basilisk's engines have no such switches (the MuJoCo options do
    not concern its BSM, nor the BSM's its MJScene)."""
    default = type(case.options)()
    changed = [f"{n}={getattr(case.options, n)}" for n in _MODELLED_OPTIONS[engine]
               if getattr(case.options, n) != getattr(default, n)]
    if changed:
        raise ValueError(f"options = ({', '.join(changed)}) is invalid for {engine}: Basilisk models only the "
                         f"defaults ({', '.join(f'{n}={getattr(default, n)}' for n in _MODELLED_OPTIONS[engine])})")
    g = case.grid if grid is None else grid
    return _grid(g.dt, g.n_steps, g.record_every)


#: our scheme name -> Basilisk's state-vector integrator of the same tableau
INTEGRATORS = {"euler": "svIntegratorEuler", "rk2": "svIntegratorRK2", "rk4": "svIntegratorRK4",
               "rkf45": "svIntegratorRKF45", "rkf78": "svIntegratorRKF78"}


def check_integrator(case: Case, engine: str) -> None:
    """``ValueError`` (naming the option) for an integrator setting of ``case`` that
    Basilisk's ``engine`` cannot reproduce: a scheme outside :data:`INTEGRATORS`, local
    extrapolation (Basilisk's adaptive pairs always propagate the lower-order solution), or
    ``error_norm = "components"`` on Basilisk's BSM (it takes one norm per registered state
    vector; on ``MJScene`` one norm per component *is* Basilisk's grouping, so it is
    accepted there)."""
    if case.integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {case.integrator!r} is invalid for Basilisk's engines: expected one of "
                         f"{', '.join(map(repr, INTEGRATORS))}")
    if case.extrapolate:
        raise ValueError(f"extrapolate = True is invalid for {engine}: Basilisk's adaptive integrators propagate the "
                         "lower-order solution only (expected extrapolate = False)")
    if case.error_norm != "basilisk" and engine != "basilisk_mjscene":
        raise ValueError(f"error_norm = {case.error_norm!r} is invalid for {engine}: Basilisk's spacecraft takes one "
                         "error norm per registered state vector (expected 'basilisk')")


def _set_integrator(case: Case, dynamics) -> Any:
    """Basilisk's integrator of the case's scheme on ``dynamics`` (a ``spacecraft`` or an
    ``MJScene``), ``relTol = absTol = case.tol`` for an adaptive pair. Returns it (Basilisk
    keeps a raw pointer: the caller keeps it alive)."""
    integrator = getattr(svIntegrators, INTEGRATORS[case.integrator])(dynamics)
    if case.tol is not None:
        integrator.relTol = float(case.tol)
        integrator.absTol = float(case.tol)
    dynamics.setIntegrator(integrator)
    return integrator


def _constant_inputs(case: Case, engine: str, hinge_torque: bool = True) -> np.ndarray:
    """The case's inputs as one row (wheel torques, hinge torques, force, torque_B);
    ``ValueError`` for what this adapter cannot give Basilisk (chains take no inputs)."""
    inputs = case.inputs
    if not inputs.is_constant:
        raise ValueError(f"{engine}: the Basilisk adapter takes constant inputs only (the case has a schedule)")
    if not hinge_torque and not inputs.hinge_torque.is_zero:
        raise ValueError(f"{engine}: hinge motor torques are not wired into Basilisk's MJScene by this adapter")
    return inputs.packed()[1][0]


def _col(v) -> list[list[float]]:
    return [[float(x)] for x in v]


# --------------------------------------------------------------------------------------
# recording: a recorder per output message, or (record_every == 0) the final message
# --------------------------------------------------------------------------------------


@dataclass
class _Channel:
    """An output message and, when recording, its recorder (else a subscribed reader:
    some modules, e.g. the hinged rigid body, only write messages that are linked)."""

    msg: Any
    recorder: Any = None
    reader: Any = None

    def field(self, name: str, final: bool = False) -> np.ndarray:
        """Recorded values of payload field ``name``, first axis = samples; ``final``: the
        message as written at the last tick (one sample)."""
        if self.recorder is not None and not final:
            return np.asarray(getattr(self.recorder, name), dtype=float)
        return np.asarray([getattr(self.msg.read(), name)], dtype=float)

    def times(self, stop_ns: int, final: bool = False) -> np.ndarray:
        if self.recorder is not None and not final:
            return np.asarray(self.recorder.times(), dtype=np.int64)
        return np.asarray([stop_ns], dtype=np.int64)


def _channel(sim, msg, grid: _Grid, priority: int | None = None) -> _Channel:
    if grid.record_every == 0:
        return _Channel(msg, reader=msg.addSubscriber())
    rec = msg.recorder(grid.record_ns)
    if priority is None:
        sim.AddModelToTask(_TASK, rec)
    else:
        sim.AddModelToTask(_TASK, rec, priority)
    return _Channel(msg, rec)


def _seconds(t_ns: np.ndarray) -> np.ndarray:
    """Integer nanoseconds to seconds, correctly rounded (``t_ns / 1e9``)."""
    return np.asarray(t_ns, dtype=np.int64) / 1.0e9


def _short_mrp(sigma: np.ndarray) -> np.ndarray:
    """Short MRP set of each row (``mrp_shadow`` without the 0/0 warning at sigma = 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return mrp_shadow(sigma)


def _columns(values: np.ndarray, n_samples: int) -> np.ndarray:
    return np.asarray(values, dtype=float).reshape(n_samples, -1)[:, :1].reshape(n_samples)


@dataclass
class BasiliskRun:
    """A Basilisk simulation built and initialized, not yet propagated.

    Attributes
    ----------
    engine : str
        ``"basilisk_bsm"`` or ``"basilisk_mjscene"``.
    sim : SimulationBaseClass.SimBaseClass
    stop_ns : int
        Stop time [ns] (``n_steps * dt_ns``).
    handles : dict
        Every Basilisk object and stand-alone message created (kept alive here: Basilisk
        holds raw pointers to them).
    collect : callable
        ``collect(run) -> Trajectory`` after propagation.
    """

    engine: str
    sim: Any
    stop_ns: int
    handles: dict
    collect: Callable[["BasiliskRun"], Trajectory]
    executed: bool = False
    runtime_s: float = float("nan")
    info: dict = field(default_factory=dict)

    def execute(self) -> Trajectory:
        """Propagate to ``stop_ns`` (timed: ``ExecuteSimulation`` alone) and return the
        :class:`Trajectory`. A run executes once."""
        if self.executed:
            raise RuntimeError("a BasiliskRun executes once; build a new one")
        self.sim.ConfigureStopTime(self.stop_ns)
        start = time.perf_counter()
        self.sim.ExecuteSimulation()
        self.runtime_s = time.perf_counter() - start
        self.executed = True
        traj = self.collect(self)
        traj.runtime_s = self.runtime_s
        return traj


def _with_final(collect_one: Callable[[BasiliskRun, bool], Trajectory]) -> Callable[[BasiliskRun], Trajectory]:
    """The :attr:`BasiliskRun.collect` of a builder: ``collect_one(run, False)`` (the recorded
    samples) with ``.final`` set to ``collect_one(run, True)`` (the final state)."""

    def collect(run: BasiliskRun) -> Trajectory:
        traj = collect_one(run, False)
        traj.final = collect_one(run, True)
        return traj

    return collect


def _new_sim(grid: _Grid):
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess(_PROCESS)
    proc.addTask(sim.CreateNewTask(_TASK, grid.dt_ns))
    return sim


def _earth(mu: float):
    """A gravity factory with one point-mass central Earth of parameter ``mu``."""
    factory = simIncludeGravBody.gravBodyFactory()
    earth = factory.createEarth()
    earth.mu = mu
    earth.isCentralBody = True
    return factory, earth


# --------------------------------------------------------------------------------------
# Basilisk spacecraft (BSM)
# --------------------------------------------------------------------------------------


#: Basilisk BSM engine name -> the state effector that carries each hinged chain
CHAIN_EFFECTORS = {"basilisk_bsm": "nHingedRigidBodyStateEffector",
                   "basilisk_nhinged": "nHingedRigidBodyStateEffector",
                   "basilisk_ndof": "spinningBodyNDOFStateEffector"}


def _chain_nhinged(chain, index: int, theta0, theta_dot0):
    """One ``nHingedRigidBodyStateEffector`` for a chain: its ``r_HB_B`` and ``dcm_HB`` are
    the chain's root hinge; one ``HingedPanel`` per segment (mass, ``IPntS_S`` the segment
    tensor about its CoM in S axes, ``d``, ``k``, ``c``, rest angle ``theta_0 = 0``, the
    segment's initial relative angle and rate). Basilisk's effector places panel ``i`` at
    ``r_HB_B + sum_{l<i} -2 d s1_l - d s1_i`` with ``[S_i B] = M2(theta_0 + ... + theta_i)
    [HB]``: the angles are relative to the parent, as ours (its equations assume equal
    panels, which a chain's segments are). Returns the effector, the panels and each
    segment's ``HingedRigidBodyMsgPayload`` output message (root first)."""
    eff = nHingedRigidBodyStateEffector.NHingedRigidBodyStateEffector()
    eff.ModelTag = f"nHinged_{chain.name}"
    # explicit state names: the default ones count a class-wide ID that a destructor resets
    eff.nameOfThetaState = f"{chain.name}_nHingedTheta{index}"
    eff.nameOfThetaDotState = f"{chain.name}_nHingedThetaDot{index}"
    eff.r_HB_B = _col(chain.r_HB_B)
    eff.dcm_HB = np.asarray(chain.dcm_HB, float).tolist()
    panels = []
    for i in range(chain.n_segments):
        panel = nHingedRigidBodyStateEffector.HingedPanel()
        panel.mass = float(chain.mass)
        panel.IPntS_S = np.diag(np.asarray(chain.inertia_S, float)).tolist()
        panel.d = float(chain.d)
        panel.k = float(chain.k)
        panel.c = float(chain.c)
        panel.theta_0 = 0.0
        panel.thetaInit = float(theta0[i])
        panel.thetaDotInit = float(theta_dot0[i])
        eff.addHingedPanel(panel)  # copied into the effector
        panels.append(panel)
    return eff, panels, [eff.nHingedRigidBodyOutMsgs[i] for i in range(chain.n_segments)]


def _chain_ndof(chain, index: int, theta0, theta_dot0):
    """One ``spinningBodyNDOFStateEffector`` for a chain, one ``SpinningBody`` link per
    segment: spin axis ``sHat_S = (0, 1, 0)`` (the hinge axis, segment y), ``r_ScS_S =
    (-d, 0, 0)`` (CoM from the link's hinge), ``ISPntSc_S`` the segment tensor, ``k``, ``c``,
    the initial relative angle and rate (``theta0``, ``theta_dot0``: the case's, per segment); link 0 hangs from the hub at ``r_SP_P = r_HB_B``
    with ``dcm_S0P = [HB]``, link ``i > 0`` from link ``i - 1`` at ``r_SP_P = (-2 d, 0, 0)``
    with ``dcm_S0P = I``. Basilisk rotates link ``i`` from its zero frame by ``+theta_i``
    about ``sHat`` (``[S0 S] = PRV2C(-theta sHat)``), so ``[S_i B] = M2(theta_i) [S_{i-1} B]``,
    ours. Returns the effector, the links and each link's output message (root first)."""
    eff = spinningBodyNDOFStateEffector.SpinningBodyNDOFStateEffector()
    eff.ModelTag = f"NDOF_{chain.name}"
    eff.setNameOfThetaState(f"{chain.name}_ndofTheta{index}")
    eff.setNameOfThetaDotState(f"{chain.name}_ndofThetaDot{index}")
    links = []
    for i in range(chain.n_segments):
        link = spinningBodyNDOFStateEffector.SpinningBody()
        link.setMass(float(chain.mass))
        link.setISPntSc_S(np.diag(np.asarray(chain.inertia_S, float)).tolist())
        link.setSHat_S([[0.0], [1.0], [0.0]])
        link.setR_ScS_S([[-float(chain.d)], [0.0], [0.0]])
        if i == 0:
            link.setR_SP_P(_col(chain.r_HB_B))
            link.setDCM_S0P(np.asarray(chain.dcm_HB, float).tolist())
        else:
            link.setR_SP_P([[-2.0 * float(chain.d)], [0.0], [0.0]])
            link.setDCM_S0P(np.eye(3).tolist())
        link.setK(float(chain.k))
        link.setC(float(chain.c))
        link.setThetaInit(float(theta0[i]))
        link.setThetaDotInit(float(theta_dot0[i]))
        eff.addSpinningBody(link)  # shared: kept alive in the run's handles
        links.append(link)
    return eff, links, [eff.spinningBodyOutMsgs[i] for i in range(chain.n_segments)]


def build_spacecraft(case: Case, grid: TimeGrid | None = None, *, wheel_transverse: str = "factory",
                     engine: str = "basilisk_bsm") -> BasiliskRun:
    """Build Basilisk's back-substitution ``spacecraft.Spacecraft`` of a case.

    Parameters
    ----------
    case : Case
        Hub: ``mHub = hub.mass``, ``IHubPntBc_B = sc.bsm_hub_inertia`` (core + every
        wheel tensor; the balanced wheels add no mass or inertia of their own),
        ``r_BcB_B``; ``r_CN_NInit``, ``v_CN_NInit`` = the case's system-CoM state (Basilisk
        moves the hub origin by the initial CoM offset itself), ``sigma_BNInit``,
        ``omega_BN_BInit``. Wheels: balanced ``reactionWheelStateEffector`` via
        ``simIncludeRW.rwFactory`` (axis, ``Js = js``, the case's initial speed, a finite
        ``wheel_torque_max`` as ``useMaxTorque``/``maxTorque``, no friction), driven by one
        constant ``ArrayMotorTorqueMsg`` written before start (the torque acts from t = 0).
        Panels: one ``hingedRigidBodyStateEffector`` each (initial angle and rate of the
        case; a hinge motor torque through its ``motorTorqueInMsg``). External force and
        torque: ``extForceTorque`` (``extForce_N`` or ``extForce_B``, ``extTorquePntB_B``).
        Point-mass gravity at the origin (``gravBodyFactory`` Earth with ``mu``
        overridden) when the case has gravity. ``translational_only``: Basilisk's
        ``pointMassTranslationalOnly``. Hinged chains: one state effector per chain, by
        ``engine`` (:data:`CHAIN_EFFECTORS`: :func:`_chain_nhinged` or :func:`_chain_ndof`).
    grid : TimeGrid, optional
        Steps and sampling (default the case's): task period = the step (an adaptive
        pair's macro step) in integer
        nanoseconds, ``n_steps`` ticks, a sample every ``record_every`` ticks with t = 0
        included; 0 records only the final state (no recorders: the runtime protocol).
    wheel_transverse : {"factory", "description"}
        Wheel transverse inertia handed to Basilisk: the factory's ``Jt = Jg = Js/2``
        (what the reference scripts use) or each wheel's ``jt``. The balanced wheel model
        never uses it; both give bit-identical trajectories (tested).
    engine : {"basilisk_bsm", "basilisk_nhinged", "basilisk_ndof"}
        The name of the build (the trajectory's ``engine``) and the effector of the
        chains: ``nHingedRigidBodyStateEffector`` for the first two (the same build),
        ``spinningBodyNDOFStateEffector`` (N links) for ``basilisk_ndof``.

    Returns
    -------
    BasiliskRun
        ``execute()`` gives a :class:`Trajectory` with ``engine`` as given; with chains its
        ``extras`` hold ``chain_theta``, ``chain_theta_dot`` (every joint, chains in order,
        root first: the effectors' per-segment output messages).
    """
    if engine not in CHAIN_EFFECTORS:
        raise ValueError(f"engine = {engine!r} is invalid: expected one of {', '.join(CHAIN_EFFECTORS)}")
    check_integrator(case, engine)
    grid = _case_grid(case, grid, engine)
    sc, mu, init = case.spacecraft, case.mu, case.initial
    translational_only = case.translational_only
    if wheel_transverse not in ("factory", "description"):
        raise ValueError(f"wheel_transverse must be 'factory' or 'description', got {wheel_transverse!r}")
    u = _constant_inputs(case, engine)
    n_w, n_p = len(sc.wheels), len(sc.panels)
    torque = u[n_w + n_p + 3 : n_w + n_p + 6]
    force = u[n_w + n_p : n_w + n_p + 3]
    if len(sc.wheels) > len(messaging.ArrayMotorTorqueMsgPayload().motorTorque):
        raise ValueError("too many reaction wheels for Basilisk's motor-torque message")
    r0, v0, w0 = init.r_CN_N, init.v_CN_N, init.omega_BN_B

    sim = _new_sim(grid)
    h: dict[str, Any] = {}

    sco = spacecraft.Spacecraft()
    sco.ModelTag = "bsm"
    if translational_only:
        sco.pointMassTranslationalOnly = True
    sco.hub.mHub = float(sc.hub.mass)
    sco.hub.r_BcB_B = _col(sc.hub.r_BcB_B)
    sco.hub.IHubPntBc_B = np.asarray(sc.bsm_hub_inertia, float).tolist()
    sco.hub.r_CN_NInit = _col(r0)
    sco.hub.v_CN_NInit = _col(v0)
    sco.hub.sigma_BNInit = _col(init.sigma_BN)
    sco.hub.omega_BN_BInit = _col(w0)
    sim.AddModelToTask(_TASK, sco)  # first: the dynamics integrate before the other modules run
    integrator = _set_integrator(case, sco)
    h.update(spacecraft=sco, integrator=integrator)

    rw_effector = None
    if sc.wheels:
        rw_effector = reactionWheelStateEffector.ReactionWheelStateEffector()
        factory = simIncludeRW.rwFactory()
        limits = case.inputs.wheel_torque_max
        for w, omega0, limit in zip(sc.wheels, init.wheel_speeds, limits):
            rw = factory.create(
                "custom",
                [float(x) for x in w.spin_axis_B],
                Js=float(w.js),
                Omega=0.0,  # the factory takes RPM; the exact rad/s value is set below
                rWB_B=[0.0, 0.0, 0.0],
                useMaxTorque=bool(np.isfinite(limit)),
                useMinTorque=False,
            )
            if np.isfinite(limit):
                rw.u_max = float(limit)
            rw.Omega = float(omega0)  # [rad/s] relative to the hub
            if wheel_transverse == "description":
                rw.Jt = float(w.jt)
                rw.Jg = float(w.jt)
        factory.addToSpacecraft("rw", rw_effector, sco)
        sim.AddModelToTask(_TASK, rw_effector)
        n_max = len(messaging.ArrayMotorTorqueMsgPayload().motorTorque)
        u_w = [float(x) for x in case.inputs.wheel_torque.values[0]]  # Basilisk clamps with useMaxTorque
        cmd = messaging.ArrayMotorTorqueMsg()
        cmd.write(messaging.ArrayMotorTorqueMsgPayload(motorTorque=u_w + [0.0] * (n_max - len(u_w))))
        rw_effector.rwMotorCmdInMsg.subscribeTo(cmd)
        h.update(rw_effector=rw_effector, rw_factory=factory, rw_cmd_msg=cmd)

    if mu > 0:
        grav_factory, earth = _earth(mu)
        grav_factory.addBodiesTo(sco)
        h.update(grav_factory=grav_factory, earth=earth)

    panels = []
    hinge_msgs = []
    for k, p in enumerate(sc.panels):
        hp = hingedRigidBodyStateEffector.HingedRigidBodyStateEffector()
        hp.ModelTag = f"panel{len(panels)}"
        hp.mass = float(p.mass)
        hp.IPntS_S = np.diag(np.asarray(p.inertia_S, float)).tolist()
        hp.d = float(p.d)
        hp.k = float(p.k)
        hp.c = float(p.c)
        hp.r_HB_B = _col(p.r_HB_B)
        hp.dcm_HB = np.asarray(p.dcm_HB, float).tolist()
        hp.thetaInit = float(init.hinge_theta[k])
        hp.thetaDotInit = float(init.hinge_theta_dot[k])
        if u[n_w + k] != 0.0:
            msg = messaging.ArrayMotorTorqueMsg()
            msg.write(messaging.ArrayMotorTorqueMsgPayload(motorTorque=[float(u[n_w + k])]))
            hp.motorTorqueInMsg.subscribeTo(msg)
            hinge_msgs.append(msg)
        sco.addStateEffector(hp)
        sim.AddModelToTask(_TASK, hp)
        panels.append(hp)
    h["panels"] = panels
    h["hinge_msgs"] = hinge_msgs

    chain_outputs = []  # per chain: the output message of each segment, root first
    chain_parts = []
    add_chain = _chain_ndof if engine == "basilisk_ndof" else _chain_nhinged
    for index, chain in enumerate(sc.chains):
        eff, segments, msgs = add_chain(chain, index, *case.chain_initial(index))
        sco.addStateEffector(eff)
        sim.AddModelToTask(_TASK, eff)
        chain_parts.append((eff, segments))
        chain_outputs.append(msgs)
    h["chains"] = chain_parts

    if np.any(torque != 0) or np.any(force != 0):
        ext = extForceTorque.ExtForceTorque()
        ext.ModelTag = "externalTorque"
        if np.any(torque != 0):
            ext.extTorquePntB_B = _col(torque)
        if np.any(force != 0):
            if case.inputs.force_frame == "N":
                ext.extForce_N = _col(force)
            else:
                ext.extForce_B = _col(force)
        sco.addDynamicEffector(ext)
        sim.AddModelToTask(_TASK, ext)
        h["ext_torque"] = ext

    ch_state = _channel(sim, sco.scStateOutMsg, grid)
    ch_rw = _channel(sim, rw_effector.rwSpeedOutMsg, grid) if rw_effector is not None else None
    ch_panels = [_channel(sim, hp.hingedRigidBodyOutMsg, grid) for hp in panels]
    ch_chains = [_channel(sim, msg, grid) for msgs in chain_outputs for msg in msgs]
    h["channels"] = (ch_state, ch_rw, ch_panels, ch_chains)

    sim.InitializeSimulation()
    n_wheels = len(sc.wheels)

    def collect_one(run: BasiliskRun, final: bool) -> Trajectory:
        t_ns = ch_state.times(run.stop_ns, final)
        n = t_ns.size
        sigma = omega = None
        if not translational_only:
            sigma = ch_state.field("sigma_BN", final).reshape(n, 3)
            omega = ch_state.field("omega_BN_B", final).reshape(n, 3)
        wheels = (
            ch_rw.field("wheelSpeeds", final).reshape(n, -1)[:, :n_wheels].copy()
            if ch_rw is not None
            else np.zeros((n, 0))
        )
        theta = (
            np.column_stack([_columns(c.field("theta", final), n) for c in ch_panels]) if ch_panels else np.zeros((n, 0))
        )
        theta_dot = (
            np.column_stack([_columns(c.field("thetaDot", final), n) for c in ch_panels])
            if ch_panels
            else np.zeros((n, 0))
        )
        switches = int(sco.scStateOutMsg.read().MRPSwitchCount) if not translational_only else 0
        chain_extras = {}
        if ch_chains:
            chain_extras = {
                "chain_theta": np.column_stack([_columns(c.field("theta", final), n) for c in ch_chains]),
                "chain_theta_dot": np.column_stack([_columns(c.field("thetaDot", final), n) for c in ch_chains]),
            }
        return Trajectory(
            engine=engine,
            t_s=_seconds(t_ns),
            r_CN_N=ch_state.field("r_CN_N", final).reshape(n, 3),
            v_CN_N=ch_state.field("v_CN_N", final).reshape(n, 3),
            sigma_BN=sigma,
            omega_BN_B=omega,
            wheel_speeds=wheels,
            panel_theta=theta,
            panel_theta_dot=theta_dot,
            mrp_switches=switches,
            extras={
                "r_BN_N": ch_state.field("r_BN_N", final).reshape(n, 3),
                "v_BN_N": ch_state.field("v_BN_N", final).reshape(n, 3),
                "t_ns": t_ns,
                "basilisk_version": BASILISK_VERSION,
                **chain_extras,
            },
        )

    return BasiliskRun(engine, sim, grid.stop_ns, h, _with_final(collect_one),
                       info={"dt_ns": grid.dt_ns, "chain_effector": CHAIN_EFFECTORS[engine] if sc.chains else None})


def run_spacecraft(case: Case, grid: TimeGrid | None = None, **kwargs) -> Trajectory:
    """Propagate a case with Basilisk's ``spacecraft.Spacecraft`` (BSM) and return the
    :class:`Trajectory` (``engine="basilisk_bsm"``).

    Parameters are those of :func:`build_spacecraft`. Outputs: ``r_CN_N``/``v_CN_N``
    are the spacecraft's system-CoM outputs, ``sigma_BN`` the hub MRP (Basilisk keeps the
    short set, switching after each step), ``omega_BN_B`` [rad/s], ``wheel_speeds``
    [rad/s] relative to the hub, ``panel_theta`` [rad], ``panel_theta_dot`` [rad/s],
    ``mrp_switches``; ``extras["r_BN_N"]``, ``extras["v_BN_N"]`` hub origin;
    ``final`` the one-sample trajectory at the end of the grid (also when that is off the
    sampling grid). Sample times are ``t_ns / 1e9``. ``translational_only`` gives
    ``sigma_BN = omega_BN_B = None``.
    """
    return build_spacecraft(case, grid, **kwargs).execute()


# --------------------------------------------------------------------------------------
# MJCF: the specs of our MuJoCo engine, exported
# --------------------------------------------------------------------------------------


def _mjcf(spec, model) -> str:
    """MJCF text of ``spec`` for ``MJScene``, checked to compile to ``model`` bitwise."""
    xml = spec_to_xml(spec)
    diff = model_differences(mujoco.MjModel.from_xml_string(xml), model)
    if diff:  # pragma: no cover - only if MuJoCo's XML writer loses digits again
        raise RuntimeError(f"the exported MJCF compiles to a different model than our engine's: {diff}")
    return xml


def mjcf_from_spacecraft(sc: Spacecraft) -> str:
    """The MJCF of ``sc`` for ``MJScene``: our MuJoCo engine's own spec
    (:func:`~dyncompare.engines.mujoco.model.multibody_spec`, :ref:`MuJoCo model <equations-mujoco-model>`)
    written by :func:`~dyncompare.engines.mujoco.model.spec_to_xml`.

    The text compiles to a model bit-identical to
    :func:`~dyncompare.engines.mujoco.model.multibody_model` in every
    numeric array (masses, inertias and their frames, body poses, joints, springs,
    dampers, actuators); checked here on every call (``RuntimeError`` otherwise). Names
    are the engine's: body ``hub`` (free joint ``hub_free``), each wheel's body, hinge
    ``<wheel>_spin`` and motor ``<wheel>_motor``, each panel's body and hinge
    ``<panel>_hinge``. ``MJScene`` adds the sites it needs itself (``<body>_com`` at each
    body's CoM, ``<body>_origin``), so nothing is added to the spec.
    """
    return _mjcf(multibody_spec(sc), multibody_model(sc))


def mjcf_point_mass(mass: float, inertia_diag) -> str:
    """MJCF of scenarioCompareOrbit for ``MJScene``: our engine's point-mass spec
    (:func:`~dyncompare.engines.mujoco.model.point_mass_spec`: body ``body`` on slide
    joints ``x``, ``y``, ``z``), checked as in :func:`mjcf_from_spacecraft`."""
    return _mjcf(point_mass_spec(mass, inertia_diag), point_mass_model(mass, inertia_diag))


def mjscene_initial_hub_state(case: Case):
    """Hub-origin state of the MuJoCo free joint for the case's system-CoM state
    (:ref:`free joint <equations-mujoco-free-joint>`), by :func:`dyncompare.case.hub_origin_state`.

    ``c`` is the system CoM from the hub origin with the MuJoCo masses (wheels included)
    at the initial deflections (chain segments at their initial angles); ``c'`` its
    hub-frame rate from the initial hinge and joint rates.

    Returns
    -------
    r_BN_N, v_BN_N, c_B : ndarray (3,)
        Hub-origin position [m] and velocity [m/s], and ``c`` [m].
    """
    sc, init = case.spacecraft, case.initial
    c = sc.system_com_B(init.hinge_theta, include_wheels=True)
    m_total = sc.hub.mass + sum(w.mass for w in sc.wheels) + sum(p.mass for p in sc.panels)
    c_prime = np.zeros(3)
    for p, th, thd in zip(sc.panels, init.hinge_theta, init.hinge_theta_dot):
        if thd != 0:
            c_prime = c_prime + p.mass * p.d * thd * p.dcm_SB(th)[2] / m_total
    if sc.chains:  # every segment at its initial angle, with its B-frame velocity
        from ..engines.bsm.chain import chain_kinematics  # noqa: PLC0415

        m_c, mc, mc_prime = m_total, m_total * c, m_total * c_prime
        for k, ch in enumerate(sc.chains):
            kin = chain_kinematics(ch, *case.chain_initial(k))
            m_c += ch.total_mass
            mc = mc + ch.mass * kin.r.sum(axis=0)
            mc_prime = mc_prime + ch.mass * kin.r_prime.sum(axis=0)
        c, c_prime = mc / m_c, mc_prime / m_c
    r_B, v_B = hub_origin_state(init.r_CN_N, init.v_CN_N, init.sigma_BN, init.omega_BN_B, c, c_prime)
    return r_B, v_B, c


# --------------------------------------------------------------------------------------
# Basilisk MJScene
# --------------------------------------------------------------------------------------


def mjscene_in_process() -> bool:
    """Whether MJScene runs happen in this process (True) or in a worker subprocess.

    False when Basilisk's MuJoCo support could not be imported safely at import time of
    this module (another libmujoco already in the global symbol scope) or when the
    environment variable ``DYNCOMPARE_BASILISK_ISOLATE`` is ``1``.
    """
    if os.environ.get("DYNCOMPARE_BASILISK_ISOLATE", "0") == "1":
        return False
    return _MJ_MODULES is not None


def _mujoco_modules():
    if _MJ_MODULES is None:  # pragma: no cover - guarded by mjscene_in_process
        raise ImportError(_MJ_UNAVAILABLE)
    return _MJ_MODULES


@dataclass
class _IsolatedRun:
    """A Basilisk run executed in a fresh Python process (same interface as BasiliskRun)."""

    engine: str
    stop_ns: int
    builder: str
    args: tuple
    kwargs: dict = field(default_factory=dict)
    executed: bool = False
    runtime_s: float = float("nan")
    info: dict = field(default_factory=dict)

    def execute(self) -> Trajectory:
        if self.executed:
            raise RuntimeError("a BasiliskRun executes once; build a new one")
        self.executed = True
        traj = _run_in_worker(self.builder, self.args, self.kwargs)
        self.runtime_s = traj.runtime_s
        return traj


def _run_in_worker(builder: str, args: tuple, kwargs: dict) -> Trajectory:
    """``builder(*args, **kwargs).execute()`` in ``python -m dyncompare.reference._basilisk_worker``."""
    env = dict(os.environ)
    env["DYNCOMPARE_BASILISK_ISOLATE"] = "0"
    path = [p for p in sys.path if p and os.path.isdir(p)]
    env["PYTHONPATH"] = os.pathsep.join(path + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    with tempfile.TemporaryDirectory(prefix="dyncompare_bsk_") as tmp:
        job, result = os.path.join(tmp, "job.pkl"), os.path.join(tmp, "result.pkl")
        with open(job, "wb") as fh:
            pickle.dump((builder, args, kwargs), fh)
        proc = subprocess.run(
            [sys.executable, "-m", "dyncompare.reference._basilisk_worker", job, result],
            env=env,
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0 or not os.path.exists(result):
            raise RuntimeError(
                f"Basilisk worker for {builder} failed (exit {proc.returncode}):\n"
                f"{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
            )
        with open(result, "rb") as fh:
            status, payload = pickle.load(fh)
    if status == "error":
        raise payload
    return payload


def build_mjscene(case: Case, grid: TimeGrid | None = None) -> BasiliskRun | _IsolatedRun:
    """Build Basilisk's ``MJScene`` of a case (MJCF of :func:`mjcf_from_spacecraft`).

    ``extraEoMCall = True`` and ``highOrderAttitudeIntegration = True`` (set before
    initialization), the case's integrator (:func:`check_integrator`); wheel motor torques (clamped to the case's
    limits) through each motor's ``SingleActuatorMsg`` (constant, read inside every
    derivative evaluation); the external torque through a torque actuator and the external
    force through a force actuator at the hub origin site; gravity (when the case has it)
    through ``gravBodyFactory().addBodiesTo(scene)``, which creates one ``NBodyGravity``
    with every body as a target (each body's weight at its own CoM); ``MJSystemCoM`` after
    the scene in the same task for the system CoM. Initial state per
    :func:`mjscene_initial_hub_state`, the case's attitude and rate, hinge angles and rates,
    wheel speeds. Hinge motor torques are not wired (``ValueError``).

    Parameters are those of :func:`build_spacecraft` (no ``translational_only``).

    Returns
    -------
    BasiliskRun
        (or, when :func:`mjscene_in_process` is False, an equivalent run executed in a
        worker subprocess). ``execute()`` gives a :class:`Trajectory` with
        ``engine="basilisk_mjscene"``:
        ``r_CN_N``/``v_CN_N`` from ``MJSystemCoM``, ``sigma_BN`` (short set) and
        ``omega_BN_B`` from the hub CoM site, ``wheel_speeds`` = wheel hinge rates,
        ``panel_theta``/``panel_theta_dot`` = panel hinge angles/rates;
        ``extras``: ``r_BN_N``/``v_BN_N`` of the hub origin site and the MRP as published
        (``sigma_BN_published``, possibly the long set).
    """
    if case.translational_only:
        return build_mjscene_point_mass(case, grid)
    check_integrator(case, "basilisk_mjscene")
    grid_ns = _case_grid(case, grid, "basilisk_mjscene")
    sc, mu, init = case.spacecraft, case.mu, case.initial
    u = _constant_inputs(case, "basilisk_mjscene", hinge_torque=False)
    n_w, n_p = len(sc.wheels), len(sc.panels)
    r_B0, v_B0, c_B = mjscene_initial_hub_state(case)
    w0 = init.omega_BN_B
    xml = mjcf_from_spacecraft(sc)
    if not mjscene_in_process():
        return _IsolatedRun("basilisk_mjscene", grid_ns.stop_ns, "build_mjscene", (case, grid),
                            info={"mjcf": xml, "isolated": True})
    grid = grid_ns
    bsk_mujoco, MJSystemCoM = _mujoco_modules()

    sim = _new_sim(grid)
    h: dict[str, Any] = {}
    scene = bsk_mujoco.MJScene(xml)
    scene.ModelTag = "mjscene"
    scene.extraEoMCall = True
    scene.highOrderAttitudeIntegration = True
    sim.AddModelToTask(_TASK, scene, 1)
    integrator = _set_integrator(case, scene)
    hub = scene.getBody(HUB_BODY)
    h.update(scene=scene, integrator=integrator, hub=hub)

    motor_msgs = []
    for k, w in enumerate(sc.wheels):
        actuator = scene.getSingleActuator(wheel_motor_name(w.name))
        msg = messaging.SingleActuatorMsg()
        msg.write(messaging.SingleActuatorMsgPayload(input=float(u[k])))
        actuator.actuatorInMsg.subscribeTo(msg)
        motor_msgs.append((actuator, msg))
    h["motor_msgs"] = motor_msgs

    torque = u[n_w + n_p + 3 : n_w + n_p + 6]
    if np.any(torque != 0):
        t_act = scene.addTorqueActuator("externalTorque", hub.getOrigin())
        t_msg = messaging.TorqueAtSiteMsg()
        t_msg.write(messaging.TorqueAtSiteMsgPayload(torque_S=[float(x) for x in torque]))
        t_act.torqueInMsg.subscribeTo(t_msg)
        h["ext_torque"] = (t_act, t_msg)
    force = u[n_w + n_p : n_w + n_p + 3]
    if np.any(force != 0):
        if case.inputs.force_frame != "B":
            raise ValueError("basilisk_mjscene: the adapter applies an external force in hub axes (force_frame 'B') only")
        f_act = scene.addForceActuator("externalForce", hub.getOrigin())
        f_msg = messaging.ForceAtSiteMsg()
        f_msg.write(messaging.ForceAtSiteMsgPayload(force_S=[float(x) for x in force]))
        f_act.forceInMsg.subscribeTo(f_msg)
        h["ext_force"] = (f_act, f_msg)

    if mu > 0:
        grav_factory, earth = _earth(mu)
        gravity = grav_factory.addBodiesTo(scene)
        h.update(grav_factory=grav_factory, earth=earth, gravity=gravity)

    com = MJSystemCoM.MJSystemCoM()
    com.ModelTag = "systemCoM"
    com.scene = scene
    sim.AddModelToTask(_TASK, com, 1)  # same priority as the scene, added after it: runs after it
    h["system_com"] = com

    ch_com = _channel(sim, com.comStatesOutMsg, grid, 0)
    ch_hub = _channel(sim, hub.getCenterOfMass().stateOutMsg, grid, 0)
    ch_origin = _channel(sim, hub.getOrigin().stateOutMsg, grid, 0)
    wheel_joints = [scene.getBody(w.name).getScalarJoint(wheel_joint_name(w.name)) for w in sc.wheels]
    panel_joints = [scene.getBody(p.name).getScalarJoint(panel_joint_name(p.name)) for p in sc.panels]
    # the nested chain bodies of our spec: "<chain>_seg<i>" on hinge "<chain>_hinge<i>" (relative angle)
    chain_joints = [scene.getBody(chain_body_name(ch.name, i)).getScalarJoint(chain_joint_name(ch.name, i))
                    for ch in sc.chains for i in range(ch.n_segments)]
    theta0, theta_dot0 = case.chain_state0
    chain_theta0 = [float(x) for x in theta0]
    chain_theta_dot0 = [float(x) for x in theta_dot0]
    ch_wheels = [_channel(sim, j.stateDotOutMsg, grid, 0) for j in wheel_joints]
    ch_theta = [_channel(sim, j.stateOutMsg, grid, 0) for j in panel_joints]
    ch_theta_dot = [_channel(sim, j.stateDotOutMsg, grid, 0) for j in panel_joints]
    ch_chain = [_channel(sim, j.stateOutMsg, grid, 0) for j in chain_joints]
    ch_chain_dot = [_channel(sim, j.stateDotOutMsg, grid, 0) for j in chain_joints]
    h["channels"] = (ch_com, ch_hub, ch_origin, ch_wheels, ch_theta, ch_theta_dot, ch_chain, ch_chain_dot)

    sim.InitializeSimulation()
    # initial conditions after initialization (the compiled qpos0/qvel0 are overwritten)
    for joint, th, thd in zip(panel_joints, init.hinge_theta, init.hinge_theta_dot):
        joint.setPosition(float(th))
        if thd != 0:
            joint.setVelocity(float(thd))
    for joint, omega in zip(wheel_joints, init.wheel_speeds):
        if omega != 0:
            joint.setVelocity(float(omega))
    for joint, th, thd in zip(chain_joints, chain_theta0, chain_theta_dot0):
        joint.setPosition(th)
        if thd != 0:
            joint.setVelocity(thd)
    hub.setPosition([float(x) for x in r_B0])
    hub.setVelocity([float(x) for x in v_B0])
    if np.any(init.sigma_BN != 0):
        hub.setAttitude([float(x) for x in init.sigma_BN])
    hub.setAttitudeRate([float(x) for x in w0])

    def collect_one(run: BasiliskRun, final: bool) -> Trajectory:
        t_ns = ch_com.times(run.stop_ns, final)
        n = t_ns.size
        sigma_pub = ch_hub.field("sigma_BN", final).reshape(n, 3)

        def stack(chs):
            return np.column_stack([_columns(c.field("state", final), n) for c in chs]) if chs else np.zeros((n, 0))

        return Trajectory(
            engine="basilisk_mjscene",
            t_s=_seconds(t_ns),
            r_CN_N=ch_com.field("r_CN_N", final).reshape(n, 3),
            v_CN_N=ch_com.field("v_CN_N", final).reshape(n, 3),
            sigma_BN=_short_mrp(sigma_pub),
            omega_BN_B=ch_hub.field("omega_BN_B", final).reshape(n, 3),
            wheel_speeds=stack(ch_wheels),
            panel_theta=stack(ch_theta),
            panel_theta_dot=stack(ch_theta_dot),
            extras={
                "r_BN_N": ch_origin.field("r_BN_N", final).reshape(n, 3),
                "v_BN_N": ch_origin.field("v_BN_N", final).reshape(n, 3),
                "sigma_BN_published": sigma_pub,
                "t_ns": t_ns,
                "c_B0": c_B,
                "basilisk_version": BASILISK_VERSION,
                **({"chain_theta": stack(ch_chain), "chain_theta_dot": stack(ch_chain_dot)} if ch_chain else {}),
            },
        )

    return BasiliskRun(
        "basilisk_mjscene", sim, grid.stop_ns, h, _with_final(collect_one), info={"dt_ns": grid.dt_ns, "mjcf": xml}
    )


def run_mjscene(case: Case, grid: TimeGrid | None = None) -> Trajectory:
    """Propagate a case with Basilisk's ``MJScene`` and return the :class:`Trajectory`
    (``engine="basilisk_mjscene"``); see :func:`build_mjscene`."""
    return build_mjscene(case, grid).execute()


def build_mjscene_point_mass(case: Case, grid: TimeGrid | None = None) -> BasiliskRun | _IsolatedRun:
    """Build the ``MJScene`` of a ``translational_only`` case: one body on three slide
    joints (:func:`mjcf_point_mass`, the hub's mass and principal inertia),
    ``extraEoMCall = True``, the case's integrator (:func:`check_integrator`), gravity via
    ``gravBodyFactory().addBodiesTo(scene)`` when the case has it, recorded at the body's
    CoM site. Parameters are those of :func:`build_spacecraft`.
    """
    time_grid = grid
    check_integrator(case, "basilisk_mjscene")
    grid = _case_grid(case, time_grid, "basilisk_mjscene")
    mu = case.mu
    r0, v0 = case.initial.r_CN_N, case.initial.v_CN_N
    hub = case.spacecraft.hub
    xml = mjcf_point_mass(hub.mass, np.diag(hub.inertia_Bc_B))
    if not mjscene_in_process():
        return _IsolatedRun("basilisk_mjscene", grid.stop_ns, "build_mjscene_point_mass", (case, time_grid),
                            info={"mjcf": xml, "isolated": True})
    bsk_mujoco, _ = _mujoco_modules()

    sim = _new_sim(grid)
    scene = bsk_mujoco.MJScene(xml)
    scene.ModelTag = "mjscenePointMass"
    scene.extraEoMCall = True
    sim.AddModelToTask(_TASK, scene, 1)
    integrator = _set_integrator(case, scene)
    body = scene.getBody(POINT_MASS_BODY)
    h: dict[str, Any] = dict(scene=scene, integrator=integrator, body=body)
    if mu > 0:
        grav_factory, earth = _earth(mu)
        h.update(grav_factory=grav_factory, earth=earth, gravity=grav_factory.addBodiesTo(scene))
    ch = _channel(sim, body.getCenterOfMass().stateOutMsg, grid, 0)
    h["channels"] = (ch,)
    sim.InitializeSimulation()
    body.setPosition([float(x) for x in r0])
    body.setVelocity([float(x) for x in v0])

    def collect_one(run: BasiliskRun, final: bool) -> Trajectory:
        t_ns = ch.times(run.stop_ns, final)
        n = t_ns.size
        return Trajectory(
            engine="basilisk_mjscene",
            t_s=_seconds(t_ns),
            r_CN_N=ch.field("r_BN_N", final).reshape(n, 3),
            v_CN_N=ch.field("v_BN_N", final).reshape(n, 3),
            extras={"t_ns": t_ns, "basilisk_version": BASILISK_VERSION},
        )

    return BasiliskRun("basilisk_mjscene", sim, grid.stop_ns, h, _with_final(collect_one),
                       info={"dt_ns": grid.dt_ns, "mjcf": xml})


def run_mjscene_point_mass(case: Case, grid: TimeGrid | None = None) -> Trajectory:
    """Propagate a ``translational_only`` case with ``MJScene`` and return the
    :class:`Trajectory` (``engine="basilisk_mjscene"``, no attitude); see
    :func:`build_mjscene_point_mass`."""
    return build_mjscene_point_mass(case, grid).execute()
