"""Basilisk's variable-mass BSM, built from a :class:`~dyncompare.case.varmass.VarMassCase`.

Basilisk (PyPI ``bsk==2.12.1``) models scenarioCompareVariableMass with its ``spacecraft``
hub, a ``fuelTank`` (``FuelTankModelConstantVolume``, centred load), a
``sphericalPendulum`` and ``linearSpringMassDamper`` slosh particles pushed into the tank,
and a ``thrusterDynamicEffector`` tied to the tank (or, with ``use_thruster=False``, the
tank's fuel leak). This is the reference of our two variable-mass engines; Basilisk has no
MuJoCo model of it (its script's MJScene side raises ``NotImplementedError``).

**The first-stage mass flow.** In Basilisk's script the thruster module runs after the
spacecraft in the task, so in the first RK4 stage of the first step the tank sees no mass
flow yet (total used about ``mdot dt / 6`` below ``mdot T``); the case option
``first_stage_zero_flow`` reproduces that (thruster priority below the spacecraft's),
``False`` runs the thruster first. ``update_only`` is the tank's ``updateOnly``.

:func:`build_varmass` returns a :class:`~dyncompare.reference.basilisk.BasiliskRun`, whose
trajectory carries ``extras["history"]``, a :class:`~dyncompare.varmass_metrics.VarMassHistory`
from Basilisk's own ``m_SC``, ``centerOfMassSC`` and effector states (recorded runs only),
so the scenario's metrics are computed the same way for Basilisk and for ours.
"""

from __future__ import annotations

import numpy as np

from ..case import TimeGrid
from ..engines.base import Trajectory
from ..spacecraft.propulsion import VarMassSpacecraft
from ..varmass_metrics import VarMassHistory
from . import basilisk as B

#: task priorities (higher runs first): the spacecraft, the tank, the thruster before or after them
PRIORITY_SPACECRAFT = 0
PRIORITY_TANK = 1
PRIORITY_THRUSTER_FIRST = 2
PRIORITY_THRUSTER_LAST = -1


def _col(v) -> list[list[float]]:
    return [[float(x)] for x in v]


def _tank(sc: VarMassSpacecraft, update_only: bool, handles: dict):
    from Basilisk.simulation import fuelTank  # noqa: PLC0415

    tank = fuelTank.FuelTank()
    model = fuelTank.FuelTankModelConstantVolume()
    model.propMassInit = sc.load_mass
    model.r_TcT_TInit = _col((0.0, 0.0, 0.0))
    model.radiusTankInit = sc.tank.radius
    tank.setTankModel(model)
    tank.setR_TB_B(_col(sc.tank.r_TB_B))
    tank.setUpdateOnly(bool(update_only))
    handles.update(tank=tank, tank_model=model)
    return tank


def _slosh(sc: VarMassSpacecraft, handles: dict) -> tuple[list, list[str]]:
    """The slosh particles and the names of their states (pendulum first, then each SMD)."""
    from Basilisk.simulation import linearSpringMassDamper, sphericalPendulum  # noqa: PLC0415

    particles, names = [], []
    if sc.pendulum is not None:
        p = sc.pendulum
        if p.phi0 != 0.0 or p.theta0 != 0.0:
            raise ValueError(f"pendulum phi0 = {p.phi0!r}, theta0 = {p.theta0!r} are invalid for Basilisk 2.12.1's "
                             "sphericalPendulum: it exposes no initial angles (expected 0)")
        sp = sphericalPendulum.SphericalPendulum()
        sp.pendulumRadius = p.length
        sp.d = _col(sc.tank.r_TB_B)
        sp.D = (p.damping * np.eye(3)).tolist()
        sp.phiDotInit, sp.thetaDotInit = p.phi_dot0, p.theta_dot0
        sp.massInit = p.mass
        sp.pHat_01, sp.pHat_02, sp.pHat_03 = _col(p.p01), _col(p.p02), _col(p.p03)
        sp.nameOfPhiState, sp.nameOfThetaState = "phi", "theta"
        sp.nameOfPhiDotState, sp.nameOfThetaDotState, sp.nameOfMassState = "phiDot", "thetaDot", "mPend"
        particles.append(sp)
        names += ["phi", "theta", "phiDot", "thetaDot", "mPend"]
    for i, s in enumerate(sc.smds):
        d = linearSpringMassDamper.LinearSpringMassDamper()
        d.k, d.c = s.k, s.c
        d.r_PB_B = _col(sc.tank.r_TB_B)
        d.pHat_B = _col(s.axis)
        d.rhoInit, d.rhoDotInit, d.massInit = s.rho0, s.rho_dot0, s.mass
        d.nameOfRhoState, d.nameOfRhoDotState, d.nameOfMassState = f"rho{i}", f"rhoDot{i}", f"mSmd{i}"
        particles.append(d)
        names += [f"rho{i}", f"rhoDot{i}", f"mSmd{i}"]
    handles["slosh"] = particles
    return particles, names


def _thruster(sim, sc: VarMassSpacecraft, sc_obj, tank, priority: int, handles: dict) -> None:
    from Basilisk.architecture import messaging  # noqa: PLC0415
    from Basilisk.simulation import thrusterDynamicEffector  # noqa: PLC0415
    from Basilisk.utilities import simIncludeThruster  # noqa: PLC0415

    th = sc.thruster
    if th is None:
        return
    if not sc.use_thruster:
        tank.setFuelLeakRate(th.mass_flow)
        return
    eff = thrusterDynamicEffector.ThrusterDynamicEffector()
    factory = simIncludeThruster.thrusterFactory()
    factory.create("Blank_Thruster", list(th.r_ThB_B), list(th.direction_B), MaxThrust=th.force, steadyIsp=th.isp,
                   MinOnTime=0.0)
    factory.addToSpacecraft("thr", eff, sc_obj)
    tank.addThrusterSet(eff)
    cmd = messaging.THRArrayOnTimeCmdMsgPayload()
    cmd.OnTimeRequest = [1.0e6]  # [s]: on for the whole run
    cmd_msg = messaging.THRArrayOnTimeCmdMsg().write(cmd)
    eff.cmdsInMsg.subscribeTo(cmd_msg)
    sim.AddModelToTask(B._TASK, eff, priority)
    handles.update(thruster=eff, thruster_factory=factory, thruster_cmd=cmd, thruster_cmd_msg=cmd_msg)


def _history_logger(sim, sc_obj, tank, names: list[str], rec_ns: int):
    from Basilisk.utilities import pythonVariableLogger  # noqa: PLC0415

    dm = sc_obj.dynManager

    def state(name):
        return lambda _: dm.getStateObject(name).getState()[0][0]

    def com(i):
        return lambda _: np.asarray(dm.getPropertyReference("centerOfMassSC")).ravel()[i]

    spec = {n: state(n) for n in names}
    spec.update({f"c_B{i}": com(i) for i in range(3)})
    spec["m_tank"] = state(tank.getNameOfMassState())
    spec["m_SC"] = lambda _: np.asarray(dm.getPropertyReference("m_SC")).ravel()[0]
    log = pythonVariableLogger.PythonVariableLogger(spec, rec_ns)
    sim.AddModelToTask(B._TASK, log)
    return log


def build_varmass(case, grid: TimeGrid | None = None) -> B.BasiliskRun:
    """Basilisk's BSM of the variable-mass ``case`` on ``grid`` (default the case's), built and
    initialized, not run.

    Raises
    ------
    ValueError
        For a case that is not a variable-mass case, or a pendulum with initial angles.
    """
    from Basilisk.simulation import gravityEffector, spacecraft  # noqa: PLC0415

    from ..case.varmass import VarMassCase  # noqa: PLC0415

    if not isinstance(case, VarMassCase):
        raise ValueError(f"case must be a VarMassCase, got {type(case).__name__}")
    g = B._case_grid(case, grid, "basilisk_bsm")
    sc = case.spacecraft
    sim = B._new_sim(g)
    handles: dict = {}
    sc_obj = spacecraft.Spacecraft()
    sc_obj.hub.mHub = sc.dry_mass
    sc_obj.hub.r_BcB_B = _col((0.0, 0.0, 0.0))
    sc_obj.hub.IHubPntBc_B = np.diag(sc.dry_inertia_B).tolist()
    tank = _tank(sc, case.update_only, handles)
    particles, names = _slosh(sc, handles)
    for x in particles:
        tank.pushFuelSloshParticle(x)
    sc_obj.addStateEffector(tank)
    for x in particles:
        sc_obj.addStateEffector(x)
    priority = PRIORITY_THRUSTER_LAST if case.first_stage_zero_flow else PRIORITY_THRUSTER_FIRST
    _thruster(sim, sc, sc_obj, tank, priority, handles)
    if case.mu != 0.0:
        grav = gravityEffector.GravBodyData()
        grav.planetName = "earth"
        grav.mu = case.mu
        grav.isCentralBody = True
        sc_obj.gravField.gravBodies = spacecraft.GravBodyVector([grav])
        handles["gravity"] = grav
    s = case.initial
    sc_obj.hub.r_CN_NInit = _col(s.r_CN_N)
    sc_obj.hub.v_CN_NInit = _col(s.v_CN_N)
    sc_obj.hub.sigma_BNInit = _col(s.sigma_BN)
    sc_obj.hub.omega_BN_BInit = _col(s.omega_BN_B)
    sim.AddModelToTask(B._TASK, tank, PRIORITY_TANK)
    sim.AddModelToTask(B._TASK, sc_obj, PRIORITY_SPACECRAFT)
    handles.update(spacecraft=sc_obj, state_names=names)
    if g.record_every > 0:
        rec_ns = g.dt_ns * g.record_every
        handles["state_log"] = sc_obj.scStateOutMsg.recorder(rec_ns)
        sim.AddModelToTask(B._TASK, handles["state_log"])
        handles["history_log"] = _history_logger(sim, sc_obj, tank, names, rec_ns)
    sim.InitializeSimulation()
    return B.BasiliskRun("basilisk_bsm", sim, g.dt_ns * g.n_steps, handles, _collect)


def _collect(run: B.BasiliskRun) -> Trajectory:
    h = run.handles
    if "state_log" not in h:  # the runtime protocol: the final time only, no outputs
        nan = np.full((1, 3), np.nan)
        return Trajectory("basilisk_bsm", np.array([run.stop_ns * 1e-9]), nan, nan, nan, nan)
    log, hl = h["state_log"], h["history_log"]
    t = np.asarray(log.times()) * 1e-9
    sigma = np.asarray(log.sigma_BN)
    n_smd = sum(1 for n in h["state_names"] if n.startswith("rhoDot"))
    k = t.size
    rho = np.column_stack([np.asarray(getattr(hl, f"rho{i}")) for i in range(n_smd)]) if n_smd else np.zeros((k, 0))
    has_pendulum = "phi" in h["state_names"]
    history = VarMassHistory(
        t, np.asarray(log.r_BN_N), np.asarray(log.v_BN_N), np.asarray(log.r_CN_N), np.asarray(log.v_CN_N), sigma,
        np.asarray(log.omega_BN_B), np.asarray(hl.m_tank), np.asarray(hl.m_SC),
        np.column_stack([np.asarray(getattr(hl, f"c_B{i}")) for i in range(3)]), rho,
        np.asarray(hl.phi) if has_pendulum else np.zeros(k), np.asarray(hl.theta) if has_pendulum else np.zeros(k))
    return Trajectory("basilisk_bsm", t, history.r_CN_N, history.v_CN_N, sigma, history.omega_BN_B,
                      extras={"history": history})
