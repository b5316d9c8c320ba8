"""Elementary rotation matrices and vector helpers, vectorised over a leading batch axis.

Conventions (pytransform3d style): right-handed active rotations, angles in radians,
``rot_x(a)`` rotates by ``a`` about +x. Every function accepts scalars or arrays of
shape ``(n,)`` and returns ``(..., 3, 3)`` matrices.
"""

from __future__ import annotations

import numpy as np


def _cos_sin(angle: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a = np.asarray(angle, dtype=np.float64)
    return np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)


def rot_x(angle: np.ndarray | float) -> np.ndarray:
    """Rotation about +x.

    Parameters
    ----------
    angle : float or array-like, shape (n,), radians

    Returns
    -------
    ndarray, shape (3, 3) or (n, 3, 3)
    """
    c, s, z, o = _cos_sin(angle)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(c.shape + (3, 3))


def rot_y(angle: np.ndarray | float) -> np.ndarray:
    """Rotation about +y (positive angle turns +z towards +x). Shapes as :func:`rot_x`."""
    c, s, z, o = _cos_sin(angle)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(c.shape + (3, 3))


def rot_z(angle: np.ndarray | float) -> np.ndarray:
    """Rotation about +z (positive angle turns +x towards +y). Shapes as :func:`rot_x`."""
    c, s, z, o = _cos_sin(angle)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(c.shape + (3, 3))


def matrix_from_axis_angle(axis: np.ndarray, angle: np.ndarray | float) -> np.ndarray:
    """Rodrigues' formula.

    Parameters
    ----------
    axis : array-like, shape (..., 3)
        Unit rotation axes.
    angle : float or array-like, shape (...,), radians

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    k = np.asarray(axis, dtype=np.float64)
    a = np.broadcast_to(np.asarray(angle, dtype=np.float64), k.shape[:-1])
    c, s = np.cos(a)[..., None, None], np.sin(a)[..., None, None]
    kx, ky, kz = k[..., 0], k[..., 1], k[..., 2]
    zero = np.zeros_like(kx)
    cross = np.stack([zero, -kz, ky, kz, zero, -kx, -ky, kx, zero], axis=-1).reshape(
        k.shape[:-1] + (3, 3)
    )
    outer = k[..., :, None] * k[..., None, :]
    return c * np.eye(3) + s * cross + (1.0 - c) * outer


def apply(rotation: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """Rotate vectors: ``rotation @ vector`` over the batch axis.

    Parameters
    ----------
    rotation : ndarray, shape (..., 3, 3)
    vector : array-like, shape (..., 3) or (3,)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    v = np.asarray(vector, dtype=np.float64)
    return np.einsum("...ij,...j->...i", rotation, v)


def unit(v: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Return unit vectors along the last axis (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, eps)
