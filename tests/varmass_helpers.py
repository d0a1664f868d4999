"""Helpers of the variable-mass tests: the series.md initial state and a Basilisk run."""

from __future__ import annotations

import math

import numpy as np

from dyncompare.attitude import dcm_to_quaternion, quaternion_to_mrp
from dyncompare.orbits import ClassicalElements, elements_to_rv


def series_initial_state(mu: float):
    """CoM position [m], velocity [m/s], sigma_BN, omega_BN_B [rad/s] of series.md: circular
    a 7000 km, i 33.3, RAAN 48.2, argument of latitude 85.3 deg; body z along v, y along
    r x v, x = y x z; omega = (0, n, 0)."""
    d = math.radians
    r, v = elements_to_rv(mu, ClassicalElements(7.0e6, 0.0, d(33.3), d(48.2), 0.0, d(85.3)))
    z = v / np.linalg.norm(v)
    h = np.cross(r, v)
    y = h / np.linalg.norm(h)
    x = np.cross(y, z)
    BN = np.vstack([x, y, z])
    sigma = quaternion_to_mrp(dcm_to_quaternion(BN))
    n = math.sqrt(mu / 7.0e6**3)
    return r, v, sigma, np.array([0.0, n, 0.0])

def run_basilisk(sc, r_CN_N, v_CN_N, sigma0, omega0, mu, dt, n_steps, record_every, update_only=True, thruster_priority=2,
                 record=True, slosh_history=False):
    """Basilisk 2.12.1's BSM of ``sc``: records (every ``record_every`` steps, when ``record``),
    the final effector states, the slosh states every record (``slosh_history``) and the wall
    time of ``ExecuteSimulation`` [s] (``out["wall_s"]``; build and initialization excluded)."""
    import time
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeThruster
    from Basilisk.simulation import spacecraft, fuelTank, sphericalPendulum, linearSpringMassDamper, thrusterDynamicEffector
    from Basilisk.architecture import messaging
    from Basilisk.simulation import gravityEffector
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("p")
    dt_ns = int(round(dt * 1e9))
    proc.addTask(sim.CreateNewTask("t", dt_ns))
    scObj = spacecraft.Spacecraft()
    scObj.hub.mHub = sc.dry_mass
    scObj.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    scObj.hub.IHubPntBc_B = np.diag(sc.dry_inertia_B).tolist()
    keep = []
    tank = fuelTank.FuelTank()
    model = fuelTank.FuelTankModelConstantVolume()
    model.propMassInit = sc.load_mass
    model.r_TcT_TInit = [[0.0], [0.0], [0.0]]
    model.radiusTankInit = sc.tank.radius
    tank.setTankModel(model)
    tank.setR_TB_B([[x] for x in sc.tank.r_TB_B])
    tank.setUpdateOnly(update_only)
    keep += [model]
    slosh = []
    if sc.pendulum is not None:
        p = sc.pendulum
        sp = sphericalPendulum.SphericalPendulum()
        sp.pendulumRadius = p.length
        sp.d = [[x] for x in sc.tank.r_TB_B]
        sp.D = (p.damping * np.eye(3)).tolist()
        assert p.phi0 == 0.0 and p.theta0 == 0.0, "Basilisk 2.12.1 exposes no initial pendulum angles"
        sp.phiDotInit, sp.thetaDotInit = p.phi_dot0, p.theta_dot0
        sp.massInit = p.mass
        sp.pHat_01 = [[x] for x in p.p01]
        sp.pHat_02 = [[x] for x in p.p02]
        sp.pHat_03 = [[x] for x in p.p03]
        sp.nameOfPhiState, sp.nameOfThetaState = "phi", "theta"
        sp.nameOfPhiDotState, sp.nameOfThetaDotState, sp.nameOfMassState = "phiDot", "thetaDot", "mPend"
        slosh.append(sp)
    for i, s in enumerate(sc.smds):
        d = linearSpringMassDamper.LinearSpringMassDamper()
        d.k, d.c = s.k, s.c
        d.r_PB_B = [[x] for x in sc.tank.r_TB_B]
        d.pHat_B = [[x] for x in s.axis]
        d.rhoInit, d.rhoDotInit, d.massInit = s.rho0, s.rho_dot0, s.mass
        d.nameOfRhoState, d.nameOfRhoDotState, d.nameOfMassState = f"rho{i}", f"rhoDot{i}", f"mSmd{i}"
        slosh.append(d)
    for x in slosh:
        tank.pushFuelSloshParticle(x)
    scObj.addStateEffector(tank)
    for x in slosh:
        scObj.addStateEffector(x)
    th = sc.thruster
    thrEff = None
    if th is not None and sc.use_thruster:
        thrEff = thrusterDynamicEffector.ThrusterDynamicEffector()
        fac = simIncludeThruster.thrusterFactory()
        fac.create("Blank_Thruster", list(th.r_ThB_B), list(th.direction_B), MaxThrust=th.force, steadyIsp=th.isp,
                   MinOnTime=0.0)
        fac.addToSpacecraft("thr", thrEff, scObj)
        tank.addThrusterSet(thrEff)
        cmd = messaging.THRArrayOnTimeCmdMsgPayload()
        cmd.OnTimeRequest = [1.0e6]
        cmdMsg = messaging.THRArrayOnTimeCmdMsg().write(cmd)
        thrEff.cmdsInMsg.subscribeTo(cmdMsg)
        keep += [fac, cmd, cmdMsg]
    elif th is not None:
        tank.setFuelLeakRate(th.mass_flow)
    if mu != 0.0:
        grav = gravityEffector.GravBodyData()
        grav.planetName = "earth"
        grav.mu = mu
        grav.isCentralBody = True
        scObj.gravField.gravBodies = spacecraft.GravBodyVector([grav])
        keep.append(grav)
    scObj.hub.r_CN_NInit = [[x] for x in r_CN_N]
    scObj.hub.v_CN_NInit = [[x] for x in v_CN_N]
    scObj.hub.sigma_BNInit = [[x] for x in sigma0]
    scObj.hub.omega_BN_BInit = [[x] for x in omega0]
    if thrEff is not None:
        sim.AddModelToTask("t", thrEff, thruster_priority)
    sim.AddModelToTask("t", tank, 1)
    sim.AddModelToTask("t", scObj, 0)
    rec_ns = dt_ns * record_every
    names = ["phi", "theta", "phiDot", "thetaDot", "mPend"] if sc.pendulum is not None else []
    for i in range(len(sc.smds)):
        names += [f"rho{i}", f"rhoDot{i}", f"mSmd{i}"]
    if record:
        log = scObj.scStateOutMsg.recorder(rec_ns)
        sim.AddModelToTask("t", log)
        mlog = tank.fuelTankOutMsg.recorder(rec_ns)
        sim.AddModelToTask("t", mlog)
    if slosh_history:
        from Basilisk.utilities import pythonVariableLogger

        def getter(name):
            return lambda _: scObj.dynManager.getStateObject(name).getState()[0][0]

        def com(i):
            return lambda _: np.asarray(scObj.dynManager.getPropertyReference("centerOfMassSC")).ravel()[i]

        spec = {n: getter(n) for n in names}
        spec.update({f"c_B{i}": com(i) for i in range(3)})
        spec["m_tank"] = getter(tank.getNameOfMassState())
        spec["m_SC"] = lambda _: np.asarray(scObj.dynManager.getPropertyReference("m_SC")).ravel()[0]
        slog = pythonVariableLogger.PythonVariableLogger(spec, rec_ns)
        sim.AddModelToTask("t", slog)
    sim.InitializeSimulation()
    dm = scObj.dynManager
    sim.ConfigureStopTime(dt_ns * n_steps)
    t0 = time.perf_counter()
    sim.ExecuteSimulation()
    wall = time.perf_counter() - t0
    final = {n: float(np.asarray(dm.getStateObject(n).getState()).ravel()[0]) for n in names}
    m_tank = float(np.asarray(dm.getStateObject(tank.getNameOfMassState()).getState()).ravel()[0])
    if not record:
        return {"final": final, "m_tank_final": m_tank, "wall_s": wall}
    out = {
        "t": log.times() * 1e-9,
        "r_CN_N": np.array(log.r_CN_N), "v_CN_N": np.array(log.v_CN_N),
        "r_BN_N": np.array(log.r_BN_N), "v_BN_N": np.array(log.v_BN_N),
        "sigma_BN": np.array(log.sigma_BN), "omega_BN_B": np.array(log.omega_BN_B),
        "m_tank": np.array(mlog.fuelMass),
        "final": final,
        "m_tank_final": m_tank,
        "wall_s": wall,
    }
    if slosh_history:
        out["slosh"] = {n: np.array(getattr(slog, n)) for n in names}
        out["c_B"] = np.column_stack([np.array(getattr(slog, f"c_B{i}")) for i in range(3)])
        out["m_SC"] = np.array(slog.m_SC)
        out["m_tank_state"] = np.array(slog.m_tank)
    return out


def basilisk_history(out, sc):
    """A :class:`~dyncompare.varmass_metrics.VarMassHistory` of a :func:`run_basilisk` run made
    with ``slosh_history=True`` (masses and CoM from Basilisk's own ``m_SC`` and
    ``centerOfMassSC`` properties, the tank load from its state: the ``fuelTankOutMsg``
    recorded here lags one step, the tank module running before the spacecraft)."""
    from dyncompare.varmass_metrics import VarMassHistory

    sl = out["slosh"]
    k = len(out["t"])
    rho = np.column_stack([sl[f"rho{i}"] for i in range(len(sc.smds))]) if sc.smds else np.zeros((k, 0))
    phi = sl["phi"] if sc.pendulum is not None else np.zeros(k)
    theta = sl["theta"] if sc.pendulum is not None else np.zeros(k)
    return VarMassHistory(out["t"], out["r_BN_N"], out["v_BN_N"], out["r_CN_N"], out["v_CN_N"], out["sigma_BN"],
                          out["omega_BN_B"], out["m_tank_state"], out["m_SC"], out["c_B"], rho, phi, theta)
