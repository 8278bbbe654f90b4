"""Unit quaternions q = (w, x, y, z), body -> world, and the rotation matrices they stand for.

Kernels here are scalar numba functions used inside other kernels; R is a (3,3) array the caller owns.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def to_matrix(q, R):
    """Fill R (3,3) with the rotation of unit quaternion q (4,): world = R @ body."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def matrices(q):
    """Rotation matrices (n,3,3) of quaternions q (n,4)."""
    n = q.shape[0]
    R = np.empty((n, 3, 3))
    for i in range(n):
        to_matrix(q[i], R[i])
    return R


def random_unit(rng, n: int) -> np.ndarray:
    """n quaternions uniform on SO(3) (normalised Gaussian 4-vectors, w >= 0), shape (n,4)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    q[q[:, 0] < 0] *= -1.0
    return q


def from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (4,) (w, x, y, z), w >= 0, of a rotation matrix R (3,3) (Shepperd's method)."""
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = np.array([(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s])
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = np.array([(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s])
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = np.array([(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton products p q of quaternions (..., 4) (w, x, y, z)."""
    pw, px, py, pz = np.moveaxis(np.asarray(p, float), -1, 0)
    qw, qx, qy, qz = np.moveaxis(np.asarray(q, float), -1, 0)
    return np.stack([pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw], axis=-1)


def conjugate(q: np.ndarray) -> np.ndarray:
    """The conjugates (w, -x, -y, -z) of quaternions (..., 4): a unit quaternion's inverse rotation."""
    return np.asarray(q, float) * np.array([1.0, -1.0, -1.0, -1.0])


def principal_frame(inertia_tensor: np.ndarray):
    """Principal moments (3,) ascending and the right-handed rotation P (3,3) whose columns are the
    principal axes, of a symmetric inertia tensor: I = P diag(moments) P^T."""
    moments, P = np.linalg.eigh(inertia_tensor)
    if np.linalg.det(P) < 0:
        P[:, 2] *= -1.0
    return moments, P
