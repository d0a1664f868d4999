"""Building blocks of the MuJoCo specs: names, inertials, frames and the bare spec
(gravity off, contact and constraint disabled). Shared by :mod:`.model` and
:mod:`.chain_model`."""

from __future__ import annotations

import mujoco
import numpy as np

HUB_BODY = "hub"
HUB_JOINT = "hub_free"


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

    The body's ``ipos`` must be set first: MuJoCo 3.11's compiler keeps the principal-axes
    rotation it finds for ``fullinertia`` only when ``ipos`` is given; with ``ipos`` unset
    (``nan``, the MjSpec default) it keeps the sorted moments with an identity ``iquat``,
    so ``diag(1200, 2000, 1900)`` would compile as ``diag(2000, 1900, 1200)``.

    Raises
    ------
    ValueError
        If ``body.ipos`` is not set (not finite).
    """
    if not np.all(np.isfinite(body.ipos)):
        raise ValueError(f"body {body.name!r}: ipos = {list(body.ipos)} is unset; set the CoM position (ipos) before "
                         "the inertia (MuJoCo drops fullinertia's principal axes for a body without ipos)")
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


#: MuJoCo's XML writer prints a number below this magnitude as 0; frame entries that small
#: are set to 0 in the spec itself, so the exported MJCF compiles to the same model
FRAME_ZERO = 1e-15


def frame_values(values) -> list[float]:
    """A body position or quaternion for the spec, entries below :data:`FRAME_ZERO` in
    magnitude set to exactly 0 (e.g. ``sin(pi)`` = 1.2e-16 from a computed frame)."""
    return [0.0 if abs(float(v)) < FRAME_ZERO else float(v) for v in values]


def _new_spec(model_name: str) -> mujoco.MjSpec:
    """Spec with gravity zero and contact and constraint disabled (:ref:`MuJoCo model <equations-mujoco-model>`)."""
    spec = mujoco.MjSpec()
    spec.modelname = model_name
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.disableflags = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    return spec


def free_hub_spec(model_name: str, mass: float, ipos: list[float]):
    """A :func:`_new_spec` holding the free-floating hub body :data:`HUB_BODY` (free joint
    :data:`HUB_JOINT`, explicit inertial of ``mass`` [kg] at ``ipos`` [m], body axes); the
    caller sets the hub's inertia and adds its children.

    Returns
    -------
    tuple
        ``(spec, hub)``: the ``mujoco.MjSpec`` and the hub's ``mujoco.MjsBody``.
    """
    spec = _new_spec(model_name)
    hub = spec.worldbody.add_body(name=HUB_BODY)
    hub.add_freejoint(name=HUB_JOINT)
    hub.explicitinertial = True
    hub.mass = mass
    hub.ipos = ipos
    return spec, hub
