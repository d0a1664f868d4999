"""Modified Rodrigues parameters, quaternions and principal-angle comparison.

Conventions (Schaub & Junkins): ``sigma_BN`` describes B relative to N; ``[BN]`` maps
N components to B components. MuJoCo quaternions ``(w, x, y, z)`` rotate body to world,
``x_N = R(q) x_B``, so ``[BN] = R(q)^T``.
"""

from __future__ import annotations

import numpy as np


def skew(a: np.ndarray) -> np.ndarray:
    """Skew matrix ``[a~]`` with ``[a~] b = a x b``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def mrp_to_dcm(sigma: np.ndarray) -> np.ndarray:
    """``[BN](sigma) = I + (8 s~^2 - 4 (1 - s) s~) / (1 + s)^2`` with ``s = sigma.sigma``."""
    sigma = np.asarray(sigma, float)
    s2 = float(sigma @ sigma)
    st = skew(sigma)
    return np.eye(3) + (8.0 * st @ st - 4.0 * (1.0 - s2) * st) / (1.0 + s2) ** 2


def mrp_rate_matrix(sigma: np.ndarray) -> np.ndarray:
    """``[B(sigma)]`` with ``sigma_dot = [B] omega / 4``, ``[B] = (1-s) I + 2 s~ + 2 s s^T``."""
    sigma = np.asarray(sigma, float)
    s2 = float(sigma @ sigma)
    return (1.0 - s2) * np.eye(3) + 2.0 * skew(sigma) + 2.0 * np.outer(sigma, sigma)


def mrp_shadow(sigma: np.ndarray) -> np.ndarray:
    """The short MRP set: ``-sigma / |sigma|^2`` where ``|sigma| > 1`` (rows of an array)."""
    sigma = np.array(sigma, float, copy=True)
    s2 = np.sum(sigma * sigma, axis=-1, keepdims=True)
    long_set = np.broadcast_to(s2 > 1.0, sigma.shape)
    return np.where(long_set, -np.divide(sigma, s2, out=np.zeros_like(sigma), where=long_set), sigma)


def dcm_to_quaternion(C: np.ndarray) -> np.ndarray:
    """Quaternion ``(q0, q1, q2, q3)`` of the DCM ``C`` (Shepperd's method, ``q0 >= 0``).

    For ``C = [BN]`` the vector part is along the rotation axis of B relative to N.
    """
    C = np.asarray(C, float)
    tr = np.trace(C)
    b2 = np.array([(1 + tr) / 4, (1 + 2 * C[0, 0] - tr) / 4, (1 + 2 * C[1, 1] - tr) / 4, (1 + 2 * C[2, 2] - tr) / 4])
    k = int(np.argmax(b2))
    q = np.empty(4)
    if k == 0:
        q[0] = np.sqrt(b2[0])
        q[1] = (C[1, 2] - C[2, 1]) / (4 * q[0])
        q[2] = (C[2, 0] - C[0, 2]) / (4 * q[0])
        q[3] = (C[0, 1] - C[1, 0]) / (4 * q[0])
    elif k == 1:
        q[1] = np.sqrt(b2[1])
        q[0] = (C[1, 2] - C[2, 1]) / (4 * q[1])
        q[2] = (C[0, 1] + C[1, 0]) / (4 * q[1])
        q[3] = (C[2, 0] + C[0, 2]) / (4 * q[1])
    elif k == 2:
        q[2] = np.sqrt(b2[2])
        q[0] = (C[2, 0] - C[0, 2]) / (4 * q[2])
        q[1] = (C[0, 1] + C[1, 0]) / (4 * q[2])
        q[3] = (C[1, 2] + C[2, 1]) / (4 * q[2])
    else:
        q[3] = np.sqrt(b2[3])
        q[0] = (C[0, 1] - C[1, 0]) / (4 * q[3])
        q[1] = (C[2, 0] + C[0, 2]) / (4 * q[3])
        q[2] = (C[1, 2] + C[2, 1]) / (4 * q[3])
    return q if q[0] >= 0 else -q


def quaternion_to_dcm(q: np.ndarray) -> np.ndarray:
    """``[BN]`` of a MuJoCo body quaternion ``(w, x, y, z)`` (body to world), i.e. ``R(q)^T``."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return R.T


def quaternion_to_mrp(q: np.ndarray) -> np.ndarray:
    """``sigma_BN`` (short set) of MuJoCo body quaternions ``(w, x, y, z)``, shape (..., 4).

    A body-to-world quaternion ``q`` is the Euler parameter set of B relative to N, so
    ``sigma = q_v / (1 + q_w)`` after choosing ``q_w >= 0``.
    """
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    sign = np.where(q[..., :1] < 0, -1.0, 1.0)
    q = q * sign
    return q[..., 1:] / (1.0 + q[..., :1])


def principal_angle_between(C_a: np.ndarray, C_b: np.ndarray) -> float:
    """Principal rotation angle [rad] of ``[C_a][C_b]^T``, as ``4 atan(|sigma_rel|)``.

    Never ``arccos((trace - 1)/2)``, which loses all digits below ~1e-8 rad.
    """
    q = dcm_to_quaternion(np.asarray(C_a) @ np.asarray(C_b).T)
    sigma_rel = q[1:] / (1.0 + q[0])
    return float(4.0 * np.arctan(np.linalg.norm(sigma_rel)))


def relative_principal_angle(sigma_a: np.ndarray, sigma_b: np.ndarray) -> np.ndarray:
    """Principal angle [rad] between MRP attitudes, per row for arrays of shape (N, 3)."""
    sa = np.atleast_2d(np.asarray(sigma_a, float))
    sb = np.atleast_2d(np.asarray(sigma_b, float))
    out = np.array([principal_angle_between(mrp_to_dcm(a), mrp_to_dcm(b)) for a, b in zip(sa, sb)])
    return out if np.ndim(sigma_a) > 1 else out[0]


def mrp_to_quaternion(sigma: np.ndarray) -> np.ndarray:
    """MuJoCo body quaternion ``(w, x, y, z)`` (body to world) of ``sigma_BN``:
    ``(1 - |s|^2, 2 s) / (1 + |s|^2)`` (the Euler parameters of B relative to N)."""
    s = np.asarray(sigma, dtype=float)
    q2 = float(s @ s)
    return np.concatenate([[1.0 - q2], 2.0 * s]) / (1.0 + q2)
