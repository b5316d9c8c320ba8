"""Synthetic skeletons in the input convention of reference/mapping.md §7.

Poses are built in a body frame B (origin SpineBase; x forward, y left, z up) and
converted to Kinect space for a user facing the sensor at 2.5 m, turned by yaw ψ:
``K = (−p'_y, p'_z, 2.5 − p'_x)`` with ``p' = Rz(ψ)·p``.
"""

from __future__ import annotations

import numpy as np

from pipeline.joints import JOINT_INDEX

TRUNK_B = {
    "SpineBase": (0.0, 0.0, 0.0),
    "SpineMid": (0.0, 0.0, 0.30),
    "SpineShoulder": (0.0, 0.0, 0.50),
    "Neck": (0.0, 0.0, 0.56),
    "Head": (0.0, 0.0, 0.70),
    "ShoulderLeft": (0.0, 0.18, 0.48),
    "ShoulderRight": (0.0, -0.18, 0.48),
    "HipLeft": (0.0, 0.09, -0.02),
    "HipRight": (0.0, -0.09, -0.02),
}
UPPER_ARM, FOREARM, HAND, HAND_TIP, THUMB = 0.28, 0.25, 0.08, 0.06, 0.04
THIGH, SHANK, FOOT = 0.42, 0.40, 0.13
DOWN = np.array([0.0, 0.0, -1.0])
FOOT_DIR = np.array([0.92, 0.0, -0.38]) / np.hypot(0.92, 0.38)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _dirs(v, n: int, default) -> np.ndarray:
    v = np.asarray(default if v is None else v, dtype=float)
    return _unit(np.broadcast_to(v, (n, 3)).copy())


def skeleton_b(
    n: int = 1,
    *,
    trunk_rotation: np.ndarray | None = None,
    head=None,
    upper_arm_L=None, forearm_L=None, thumb_L=None,
    upper_arm_R=None, forearm_R=None, thumb_R=None,
    thigh_L=None, shank_L=None, foot_L=None,
    thigh_R=None, shank_R=None, foot_R=None,
) -> np.ndarray:  # fmt: skip
    """Joint positions in B, shape (n, 25, 3).

    Link directions (shape (3,) or (n, 3), any length) are in B; the default is the
    neutral standing pose. ``trunk_rotation`` (3, 3) rotates the trunk points about
    SpineBase before the limbs are attached. ``head`` replaces Neck→Head (length 0.14).
    """
    p = np.zeros((n, 25, 3))
    rot = np.eye(3) if trunk_rotation is None else np.asarray(trunk_rotation, dtype=float)
    for name, xyz in TRUNK_B.items():
        p[:, JOINT_INDEX[name]] = rot @ np.asarray(xyz)
    if head is not None:
        p[:, JOINT_INDEX["Head"]] = p[:, JOINT_INDEX["Neck"]] + 0.14 * _dirs(head, n, None)
    thumb_default = {"L": (1.0, 0.0, 0.0), "R": (1.0, 0.0, 0.0)}
    for s, side in (("L", "Left"), ("R", "Right")):
        loc = locals()
        u = _dirs(loc[f"upper_arm_{s}"], n, DOWN)
        f = _dirs(loc[f"forearm_{s}"], n, DOWN)
        tau = _dirs(loc[f"thumb_{s}"], n, thumb_default[s])
        sh = p[:, JOINT_INDEX[f"Shoulder{side}"]]
        el = sh + UPPER_ARM * u
        wr = el + FOREARM * f
        hand = wr + HAND * f
        p[:, JOINT_INDEX[f"Elbow{side}"]] = el
        p[:, JOINT_INDEX[f"Wrist{side}"]] = wr
        p[:, JOINT_INDEX[f"Hand{side}"]] = hand
        p[:, JOINT_INDEX[f"HandTip{side}"]] = hand + HAND_TIP * f
        p[:, JOINT_INDEX[f"Thumb{side}"]] = hand + THUMB * tau
        t = _dirs(loc[f"thigh_{s}"], n, DOWN)
        sk = _dirs(loc[f"shank_{s}"], n, DOWN)
        ft = _dirs(loc[f"foot_{s}"], n, FOOT_DIR)
        hip = p[:, JOINT_INDEX[f"Hip{side}"]]
        knee = hip + THIGH * t
        ankle = knee + SHANK * sk
        p[:, JOINT_INDEX[f"Knee{side}"]] = knee
        p[:, JOINT_INDEX[f"Ankle{side}"]] = ankle
        p[:, JOINT_INDEX[f"Foot{side}"]] = ankle + FOOT * ft
    return p


def rot_z(psi: float | np.ndarray) -> np.ndarray:
    """Rz(ψ), shape (3, 3) or (n, 3, 3)."""
    psi = np.asarray(psi, dtype=float)
    c, s = np.cos(psi), np.sin(psi)
    z, o = np.zeros_like(psi), np.ones_like(psi)
    return np.moveaxis(np.array([[c, -s, z], [s, c, z], [z, z, o]]), (0, 1), (-2, -1))


def rot_y(theta: float) -> np.ndarray:
    """Ry(θ), shape (3, 3)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def to_kinect(p_b: np.ndarray, psi: float | np.ndarray = 0.0) -> np.ndarray:
    """B → Kinect K for a user facing the sensor at 2.5 m turned by yaw ψ (scalar or (n,))."""
    r = rot_z(psi)
    q = p_b @ r.T if r.ndim == 2 else np.einsum("nij,nkj->nki", r, p_b)
    return np.stack([-q[..., 1], q[..., 2], 2.5 - q[..., 0]], axis=-1)
