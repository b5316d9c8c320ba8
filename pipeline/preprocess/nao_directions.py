"""NAO direction-only forward kinematics (reference/mapping.md §1.2).

Link *directions* (unit vectors, no link lengths) in the NAO torso frame
(x forward, y to the robot's left, z up) as functions of the joint angles.
Everything is vectorised over a leading frame axis: angles have shape ``(n,)``,
vectors ``(n, 3)``. These are used by the mapping (virtual frames), by the
similarity scores and by the round-trip tests.
"""

from __future__ import annotations

import numpy as np

SQRT_HALF = float(np.sqrt(0.5))

#: HipYawPitch axes in the torso frame [N]: left (0, 1/√2, −1/√2), right (0, 1/√2, +1/√2).
HIP_YAW_PITCH_AXIS: dict[str, np.ndarray] = {
    "L": np.array([0.0, SQRT_HALF, -SQRT_HALF]),
    "R": np.array([0.0, SQRT_HALF, SQRT_HALF]),
}

E_X = np.array([1.0, 0.0, 0.0])
E_Z = np.array([0.0, 0.0, 1.0])


def _as_vectors(v: np.ndarray, n: int) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return np.broadcast_to(v, (n, 3)) if v.ndim == 1 else v


def rotate_x(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Apply ``Rx(angle)`` to vectors.

    Parameters
    ----------
    v : array-like, shape (n, 3) or (3,)
        Vectors.
    angle : array-like, shape (n,), radians
        Right-handed rotation angle about x.

    Returns
    -------
    ndarray, shape (n, 3)
    """
    angle = np.asarray(angle, dtype=np.float64)
    v = _as_vectors(v, angle.shape[0])
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([v[:, 0], c * v[:, 1] - s * v[:, 2], s * v[:, 1] + c * v[:, 2]], axis=1)


def rotate_y(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Apply ``Ry(angle)`` to vectors (shapes as :func:`rotate_x`)."""
    angle = np.asarray(angle, dtype=np.float64)
    v = _as_vectors(v, angle.shape[0])
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[:, 0] + s * v[:, 2], v[:, 1], -s * v[:, 0] + c * v[:, 2]], axis=1)


def rotate_z(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Apply ``Rz(angle)`` to vectors (shapes as :func:`rotate_x`)."""
    angle = np.asarray(angle, dtype=np.float64)
    v = _as_vectors(v, angle.shape[0])
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]], axis=1)


def rotate_about_axis(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Apply the rotation ``R_axis(angle)`` (Rodrigues) to vectors.

    Parameters
    ----------
    v : array-like, shape (n, 3) or (3,)
        Vectors.
    axis : array-like, shape (3,)
        Unit rotation axis (shared by all frames).
    angle : array-like, shape (n,), radians

    Returns
    -------
    ndarray, shape (n, 3)
    """
    angle = np.asarray(angle, dtype=np.float64)
    v = _as_vectors(v, angle.shape[0])
    k = np.asarray(axis, dtype=np.float64)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(k, v) * s + np.outer(v @ k, k) * (1.0 - c)


def upper_arm_direction(shoulder_pitch: np.ndarray, shoulder_roll: np.ndarray) -> np.ndarray:
    """Upper-arm direction ``u = Ry(SP)·Rz(SR)·e_x``.

    Parameters
    ----------
    shoulder_pitch, shoulder_roll : array-like, shape (n,), radians

    Returns
    -------
    ndarray, shape (n, 3), unit vectors in the torso frame
    """
    return rotate_y(rotate_z(E_X, shoulder_roll), shoulder_pitch)


def forearm_direction(
    shoulder_pitch: np.ndarray,
    shoulder_roll: np.ndarray,
    elbow_yaw: np.ndarray,
    elbow_roll: np.ndarray,
) -> np.ndarray:
    """Forearm direction ``f = Ry(SP)·Rz(SR)·Rx(EY)·Rz(ER)·e_x``.

    Parameters
    ----------
    shoulder_pitch, shoulder_roll, elbow_yaw, elbow_roll : array-like, shape (n,), radians

    Returns
    -------
    ndarray, shape (n, 3), unit vectors in the torso frame
    """
    v = rotate_z(E_X, elbow_roll)
    v = rotate_x(v, elbow_yaw)
    return rotate_y(rotate_z(v, shoulder_roll), shoulder_pitch)


def _leg_chain(
    v: np.ndarray, side: str, hip_yaw_pitch: np.ndarray, hip_roll: np.ndarray
) -> np.ndarray:
    return rotate_about_axis(rotate_x(v, hip_roll), HIP_YAW_PITCH_AXIS[side], hip_yaw_pitch)


def thigh_direction(
    side: str, hip_yaw_pitch: np.ndarray, hip_roll: np.ndarray, hip_pitch: np.ndarray
) -> np.ndarray:
    """Thigh direction ``t = R_n(γ)·Rx(HR)·Ry(HP)·(−e_z)``.

    Parameters
    ----------
    side : {"L", "R"}
        Selects the HipYawPitch axis ``n``.
    hip_yaw_pitch, hip_roll, hip_pitch : array-like, shape (n,), radians

    Returns
    -------
    ndarray, shape (n, 3), unit vectors in the torso frame
    """
    return _leg_chain(rotate_y(-E_Z, hip_pitch), side, hip_yaw_pitch, hip_roll)


def shank_direction(
    side: str,
    hip_yaw_pitch: np.ndarray,
    hip_roll: np.ndarray,
    hip_pitch: np.ndarray,
    knee_pitch: np.ndarray,
) -> np.ndarray:
    """Shank direction ``s = R_n(γ)·Rx(HR)·Ry(HP+KP)·(−e_z)`` (shapes as :func:`thigh_direction`)."""
    hp = np.asarray(hip_pitch, dtype=np.float64) + np.asarray(knee_pitch, dtype=np.float64)
    return _leg_chain(rotate_y(-E_Z, hp), side, hip_yaw_pitch, hip_roll)


def head_up_direction(head_yaw: np.ndarray, head_pitch: np.ndarray) -> np.ndarray:
    """Head-up axis ``Rz(HY)·Ry(HPh)·e_z`` (shapes as :func:`upper_arm_direction`)."""
    return rotate_z(rotate_y(E_Z, head_pitch), head_yaw)
