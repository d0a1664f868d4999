"""MuJoCo models generated in code (``MjSpec``) from the one spacecraft description.

Every number comes from the arguments (:class:`~dyncompare.spacecraft.Spacecraft` or the
point-mass mass and inertia); nothing is retyped here. The models follow physics.md
section 7.1: gravity off, contact and constraint disabled, no geoms, explicit inertials.

Names (kept predictable for the engine and the tests):

* point mass: body ``"body"``, slide joints ``"x"``, ``"y"``, ``"z"``;
* multibody: body ``"hub"`` with free joint ``"hub_free"``; one body per wheel named after
  the wheel, hinge joint ``"<wheel>_spin"``, motor actuator ``"<wheel>_motor"``; one body
  per panel named after the panel, hinge joint ``"<panel>_hinge"``; per hinged chain the
  nested bodies ``"<chain>_seg<i>"`` with joints ``"<chain>_hinge<i>"`` (:mod:`.chain_model`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ...spacecraft import Spacecraft

HUB_BODY = "hub"
HUB_JOINT = "hub_free"
POINT_MASS_BODY = "body"
POINT_MASS_JOINTS = ("x", "y", "z")


def wheel_joint_name(wheel_name: str) -> str:
    """Name of the spin hinge of a wheel body."""
    return f"{wheel_name}_spin"


def wheel_motor_name(wheel_name: str) -> str:
    """Name of the motor actuator of a wheel."""
    return f"{wheel_name}_motor"


def panel_joint_name(panel_name: str) -> str:
    """Name of the spring-damper hinge of a panel body."""
    return f"{panel_name}_hinge"


def _full_inertia(inertia: np.ndarray) -> list[float]:
    """MJCF ``fullinertia`` order ``(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)`` of a 3x3 tensor [kg m^2]."""
    i = np.asarray(inertia, dtype=float)
    return [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]


def _principal(moments: np.ndarray) -> np.ndarray:
    """Principal moments with the triangle inequality made exact: the description accepts
    a tensor within 1e-12 relative of ``I1 + I2 = I3`` (a thin disc, a flat panel), MuJoCo's
    compiler only an exact one; the largest moment is clamped by at most that tolerance."""
    m = np.array(moments, dtype=float)
    order = np.argsort(m)
    small, mid, big = m[order]
    if small + mid < big:
        m[order[2]] = small + mid
    return m


def set_body_inertia(body, inertia: np.ndarray) -> None:
    """Give a spec body the inertia tensor ``inertia`` (about its CoM, body axes) [kg m^2].

    A diagonal tensor goes in as ``fullinertia``, as the Basilisk scenario scripts write it
    (as principal moments if it needs the triangle clamp of :func:`_principal`). A general
    tensor is diagonalised here, in double precision (``numpy.linalg.eigh``), and given as
    principal moments + inertial frame quaternion: MuJoCo's own compile-time
    diagonalisation of ``fullinertia`` reproduces a non-principal tensor only to ~1e-7
    relative, which would be a model difference between the engines.
    """
    i = np.asarray(inertia, dtype=float)
    if np.array_equal(i, np.diag(np.diag(i))):
        moments = _principal(np.diag(i))
        if np.array_equal(moments, np.diag(i)):
            body.fullinertia = _full_inertia(i)
        else:
            body.inertia = moments.tolist()
        return
    moments, axes = np.linalg.eigh(i)
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes).ravel())  # principal -> body axes
    body.inertia = _principal(moments).tolist()
    body.iquat = (quat if quat[0] >= 0 else -quat).tolist()


def dcm_to_mujoco_quat(dcm_HB: np.ndarray) -> np.ndarray:
    """Body-to-parent quaternion ``(w, x, y, z)`` of a child frame H with ``[HB]`` given.

    MuJoCo's ``quat`` rotates child coordinates into parent coordinates, i.e. it is the
    quaternion of ``[HB]^T`` (``x_B = [HB]^T x_H``). Exact for the axis-aligned DCMs used
    here (``diag(-1,-1,1)`` gives ``(0, 0, 0, 1)``).

    Parameters
    ----------
    dcm_HB : ndarray, shape (3, 3)
        Proper rotation mapping B components to H components.

    Returns
    -------
    ndarray, shape (4,)
        Unit quaternion with ``w >= 0``.
    """
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(np.asarray(dcm_HB, float).T).ravel())
    return quat if quat[0] >= 0 else -quat


def _new_spec(model_name: str) -> mujoco.MjSpec:
    """Spec with gravity zero and contact and constraint disabled (physics.md 7.1)."""
    spec = mujoco.MjSpec()
    spec.modelname = model_name
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.disableflags = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    return spec


def point_mass_model(mass: float, inertia_diag) -> mujoco.MjModel:
    """One body on three orthogonal slide joints (scenarioCompareOrbit's MuJoCo side).

    Parameters
    ----------
    mass : float
        Body mass [kg].
    inertia_diag : array_like, shape (3,)
        Principal inertia about the body origin [kg m^2] (irrelevant to translation).

    Returns
    -------
    mujoco.MjModel
        ``qpos`` = position [m], ``qvel`` = velocity [m/s] of the body, world axes.
    """
    inertia_diag = np.asarray(inertia_diag, dtype=float)
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass must be finite and > 0 [kg], got {mass!r}")
    if inertia_diag.shape != (3,) or not np.all(inertia_diag > 0):
        raise ValueError(f"inertia_diag must be 3 positive principal moments [kg m^2], got {inertia_diag!r}")
    spec = _new_spec("point_mass")
    body = spec.worldbody.add_body(name=POINT_MASS_BODY)
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = inertia_diag.tolist()
    for name, axis in zip(POINT_MASS_JOINTS, np.eye(3)):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis.tolist())
    return spec.compile()


def multibody_spec(sc: Spacecraft) -> mujoco.MjSpec:
    """The uncompiled spec of :func:`multibody_model` (for inspection or extension)."""
    spec = _new_spec("multibody")
    hub = spec.worldbody.add_body(name=HUB_BODY)
    hub.add_freejoint(name=HUB_JOINT)
    hub.explicitinertial = True
    hub.mass = sc.hub.mass
    hub.ipos = sc.hub.r_BcB_B.tolist()
    set_body_inertia(hub, sc.core_inertia)

    for w in sc.wheels:
        body = hub.add_body(name=w.name, pos=[0.0, 0.0, 0.0])
        body.explicitinertial = True
        body.mass = w.mass
        body.ipos = [0.0, 0.0, 0.0]
        set_body_inertia(body, w.inertia_B)
        joint = wheel_joint_name(w.name)
        body.add_joint(name=joint, type=mujoco.mjtJoint.mjJNT_HINGE, axis=w.spin_axis_B.tolist())
        motor = spec.add_actuator(name=wheel_motor_name(w.name), target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        motor.set_to_motor()  # gain 1, no bias: ctrl is the torque [N m]
        motor.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        motor.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE

    for p in sc.panels:
        body = hub.add_body(name=p.name, pos=p.r_HB_B.tolist(), quat=dcm_to_mujoco_quat(p.dcm_HB).tolist())
        body.explicitinertial = True
        body.mass = p.mass
        body.ipos = [-p.d, 0.0, 0.0]
        body.inertia = _principal(p.inertia_S).tolist()  # the panel body frame is S at theta = 0
        body.add_joint(
            name=panel_joint_name(p.name),
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 1.0, 0.0],
            stiffness=[p.k, 0.0, 0.0],
            damping=[p.c, 0.0, 0.0],
            springref=0.0,
        )

    if sc.chains:
        from .chain_model import add_chain  # noqa: PLC0415  (chain_model builds on this module)

        for chain in sc.chains:
            add_chain(hub, chain)
    return spec


def multibody_model(sc: Spacecraft) -> mujoco.MjModel:
    """Hub on a free joint, wheels and spring-damper panels as child bodies.

    Parameters
    ----------
    sc : Spacecraft
        The description; the hub carries only its core inertia ``sc.hub.inertia_Bc_B``
        (not the BSM folded inertia), each wheel is a body of mass ``w.mass`` with tensor
        ``w.inertia_B`` at the hub origin, each panel a body at ``p.r_HB_B`` rotated by
        ``[HB]^T`` with its CoM at local ``(-d, 0, 0)``.

    Returns
    -------
    mujoco.MjModel
        Compiled model (names in the module docstring).
    """
    return multibody_spec(sc).compile()
