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
    """Basilisk 2.12.1's BSM of ``sc`` through the library's build
    (:func:`dyncompare.reference.basilisk_varmass.build_varmass`): records every
    ``record_every`` steps (when ``record``), the final effector states by name, the tank load,
    the wall time of ``ExecuteSimulation`` [s] (``out["wall_s"]``) and, recorded, the history
    (``out["history"]``). ``thruster_priority`` < 0 runs the thruster after the spacecraft
    (Basilisk's script: the first-stage zero flow); ``slosh_history`` is kept for the callers
    (every recorded run has the history)."""
    from dyncompare.case import InitialState, TimeGrid, as_gravity
    from dyncompare.case.varmass import VarMassCase
    from dyncompare.reference.basilisk_varmass import build_varmass

    case = VarMassCase(sc, InitialState(np.asarray(r_CN_N, float), np.asarray(v_CN_N, float), np.asarray(sigma0, float),
                                        np.asarray(omega0, float)),
                       TimeGrid(dt, n_steps, record_every if record else 0), as_gravity(mu),
                       first_stage_zero_flow=thruster_priority < 0, update_only=update_only)
    run = build_varmass(case)
    traj = run.execute()
    dm = run.handles["spacecraft"].dynManager
    names = run.handles["state_names"]
    out = {
        "final": {n: float(np.asarray(dm.getStateObject(n).getState()).ravel()[0]) for n in names},
        "m_tank_final": float(np.asarray(dm.getStateObject(run.handles["tank"].getNameOfMassState()).getState())
                              .ravel()[0]),
        "wall_s": run.runtime_s,
    }
    if record:
        h = traj.extras["history"]
        out.update(t=h.t, r_CN_N=h.r_CN_N, v_CN_N=h.v_CN_N, r_BN_N=h.r_BN_N, v_BN_N=h.v_BN_N, sigma_BN=h.sigma_BN,
                   omega_BN_B=h.omega_BN_B, m_tank=h.m_tank, history=h)
    return out


def basilisk_history(out, sc):
    """The :class:`~dyncompare.varmass_metrics.VarMassHistory` of a recorded :func:`run_basilisk`
    run (masses and CoM from Basilisk's own ``m_SC`` and ``centerOfMassSC`` properties, the
    tank load from its state)."""
    return out["history"]
