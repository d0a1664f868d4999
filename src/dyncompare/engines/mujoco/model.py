"""MuJoCo models generated in code (``MjSpec``) from the one spacecraft description.

Every number comes from the arguments (:class:`~dyncompare.spacecraft.Spacecraft` or the
point-mass mass and inertia); nothing is retyped here. The models follow the
:ref:`MuJoCo model <equations-mujoco-model>`: gravity off, contact and constraint disabled, no geoms, explicit inertials.

Names (kept predictable for the engine and the tests):

* point mass: body ``"body"``, slide joints ``"x"``, ``"y"``, ``"z"``;
* multibody: body ``"hub"`` with free joint ``"hub_free"``; one body per wheel named after
  the wheel, hinge joint ``"<wheel>_spin"``, motor actuator ``"<wheel>_motor"``; one body
  per panel named after the panel, hinge joint ``"<panel>_hinge"``; per hinged chain the
  nested bodies ``"<chain>_seg<i>"`` with joints ``"<chain>_hinge<i>"`` (:mod:`.chain_model`).

The specs (:func:`point_mass_spec`, :func:`multibody_spec`) are what the models compile;
:func:`spec_to_xml` exports one as MJCF text that compiles back to the bit-identical
model (Basilisk's ``MJScene`` is built from that text, see
:mod:`dyncompare.reference.basilisk`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ...spacecraft import Spacecraft
from .chain_model import add_chain
from .spec_parts import (HUB_BODY, HUB_JOINT, _new_spec, _principal, dcm_to_mujoco_quat, free_hub_spec,  # noqa: F401
                         frame_values, set_body_inertia)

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


def point_mass_spec(mass: float, inertia_diag) -> mujoco.MjSpec:
    """The uncompiled spec of :func:`point_mass_model` (for inspection, export or extension).

    Parameters and checks are those of :func:`point_mass_model`.
    """
    inertia_diag = np.asarray(inertia_diag, dtype=float)
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass must be finite and > 0 [kg], got {mass!r}")
    if inertia_diag.shape != (3,) or not np.all(np.isfinite(inertia_diag) & (inertia_diag > 0)):
        raise ValueError(f"inertia_diag must be 3 positive principal moments [kg m^2], got {inertia_diag!r}")
    spec = _new_spec("point_mass")
    body = spec.worldbody.add_body(name=POINT_MASS_BODY)
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = inertia_diag.tolist()
    for name, axis in zip(POINT_MASS_JOINTS, np.eye(3)):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis.tolist())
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
    return point_mass_spec(mass, inertia_diag).compile()


def multibody_spec(sc: Spacecraft) -> mujoco.MjSpec:
    """The uncompiled spec of :func:`multibody_model` (for inspection, export or extension)."""
    spec, hub = free_hub_spec("multibody", sc.hub.mass, sc.hub.r_BcB_B.tolist())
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
        body = hub.add_body(name=p.name, pos=frame_values(p.r_HB_B), quat=frame_values(dcm_to_mujoco_quat(p.dcm_HB)))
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


# --------------------------------------------------------------------------------------
# export: MJCF text that compiles back to the same model
# --------------------------------------------------------------------------------------

#: decimal digits that make every double round-trip through text (``%.17g``)
_ROUND_TRIP_DIGITS = 17

def model_differences(a: mujoco.MjModel, b: mujoco.MjModel) -> list[str]:
    """Where two compiled models differ: every numeric array of ``mjModel`` (masses,
    inertias and their frames, body poses, joints, springs, dampers, actuators, sizes and
    addresses, ...) compared bitwise (``numpy.array_equal``), and the options ``gravity``,
    ``disableflags``, ``timestep``, ``integrator``.

    Returns
    -------
    list of str
        One entry per differing item (with its largest absolute difference); [] if none.
    """
    out = []
    for name in dir(a):
        x = getattr(a, name) if not name.startswith("_") else None
        if not isinstance(x, np.ndarray) or x.dtype == object:
            continue
        y = np.asarray(getattr(b, name))
        if x.shape != y.shape:
            out.append(f"{name}: shape {x.shape} vs {y.shape}")
        elif not np.array_equal(x, y):
            out.append(f"{name}: max |diff| {np.abs(x.astype(float) - y.astype(float)).max():.3g}")
    for name in ("gravity", "disableflags", "timestep", "integrator"):
        if not np.array_equal(getattr(a.opt, name), getattr(b.opt, name)):
            out.append(f"opt.{name}")
    return out


def _xml_precision_hook():
    """``(get, set)`` of libmujoco's XML number precision, or None.

    ``MjSpec.to_xml`` prints numbers with 6 significant digits (MuJoCo's default), which
    rounds e.g. a mass of 537.28190... kg to 537.282 kg. libmujoco exports a thread-local
    precision setting for its own tests (``_mjPRIVATE__get/set_xml_precision``, int
    digits in MuJoCo 3.11, src/xml/xml_numeric_format.h); the Python bindings do not
    expose it, so it is called through ``ctypes`` on the library the bindings already
    hold (``RTLD_LOCAL``). None if the symbols are missing or the getter does not return
    a digit count (another signature): then :func:`spec_to_xml` prints MuJoCo's default.
    """
    import ctypes

    from .capi import mujoco_library_path

    try:
        lib = ctypes.CDLL(mujoco_library_path(), mode=ctypes.RTLD_LOCAL)
        get, set_ = lib._mjPRIVATE__get_xml_precision, lib._mjPRIVATE__set_xml_precision
    except (OSError, AttributeError):  # pragma: no cover - other MuJoCo builds
        return None
    get.restype, get.argtypes = ctypes.c_int, []
    set_.restype, set_.argtypes = None, [ctypes.c_int]
    if not 1 <= get() <= _ROUND_TRIP_DIGITS:  # pragma: no cover - a char* format in other versions
        return None
    return get, set_


def spec_to_xml(spec: mujoco.MjSpec, full_precision: bool = True) -> str:
    """MJCF text of ``spec`` (``MjSpec.to_xml`` of a copy), every double printed with 17
    significant digits so that the text compiles back to the bit-identical model.

    ``to_xml`` writes the *compiled* inertial of each body (``fullinertia`` becomes
    principal moments ``diaginertia`` + ``quat``). With MuJoCo's default 6 digits the
    text is a different model: measured on randomized spacecraft, up to 3e-4 kg in
    ``body_mass``, 4e-4 kg m^2 in ``body_inertia``, 5e-7 in ``body_iquat`` / ``body_quat``
    and 3e-4 N m/rad in ``jnt_stiffness``. With 17 digits every numeric array of the
    compiled model is bit-identical (:func:`model_differences`; the Basilisk adapter
    checks it on every export).

    Parameters
    ----------
    spec : mujoco.MjSpec
        Not modified (``to_xml`` compiles; a copy is written).
    full_precision : bool
        False: MuJoCo's default 6 digits (for comparison only).
    """
    copy = spec.copy()
    hook = _xml_precision_hook() if full_precision else None
    if hook is None:
        return copy.to_xml()
    get, set_ = hook
    previous = get()
    set_(_ROUND_TRIP_DIGITS)
    try:
        return copy.to_xml()
    finally:
        set_(previous)
