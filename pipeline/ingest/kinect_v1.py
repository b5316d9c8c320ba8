"""Kinect v1 (20 joints) → the canonical Kinect v2 joint set (25 joints)."""

from __future__ import annotations

import numpy as np

from pipeline.joints import (
    JOINT_INDEX,
    KINECT_V1_JOINTS,
    KINECT_V2_JOINTS,
    NOT_TRACKED,
    TRACKED,
    V1_NECK_SOURCE,
    V1_TO_V2,
)

#: For each v1 joint (in ``KINECT_V1_JOINTS`` order) the index of its v2 joint.
_V2_INDEX_OF_V1 = np.array([JOINT_INDEX[V1_TO_V2[j]] for j in KINECT_V1_JOINTS])
_NECK_FROM = KINECT_V1_JOINTS.index(V1_NECK_SOURCE)


def v1_coordinate_columns(suffixes: tuple[str, str, str] = ("X", "Y", "Z")) -> list[str]:
    """Column names ``<Joint>X, <Joint>Y, <Joint>Z`` for the 20 v1 joints, in order."""
    return [f"{j}{s}" for j in KINECT_V1_JOINTS for s in suffixes]


def v2_from_v1(xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map Kinect v1 joint positions onto the Kinect v2 joint set.

    A v1 sample is tracked (state 2) unless one of its coordinates is missing
    (NaN) or all three are exactly 0 (how v1 tools write a lost joint): then it
    is not tracked (state 0) and holds NaN. ``Neck`` (absent in v1) copies
    ``ShoulderCenter``; ``HandTip*``/``Thumb*`` are not tracked. Non-finite
    values other than NaN (``inf``) are kept as tracked so that validation
    reports them.

    Parameters
    ----------
    xyz : array-like, shape (n_frames, 20, 3), metres
        v1 positions, joints in ``KINECT_V1_JOINTS`` order.

    Returns
    -------
    positions : ndarray, shape (n_frames, 25, 3), float64, metres
        Joints in ``KINECT_V2_JOINTS`` order, NaN where not tracked.
    states : ndarray, shape (n_frames, 25), int8
    """
    xyz = np.asarray(xyz, dtype=np.float64)
    n = xyz.shape[0]
    lost = np.isnan(xyz).any(axis=-1) | (xyz == 0).all(axis=-1)
    v1_states = np.where(lost, NOT_TRACKED, TRACKED).astype(np.int8)
    v1_pos = np.where(lost[..., None], np.nan, xyz)

    positions = np.full((n, len(KINECT_V2_JOINTS), 3), np.nan)
    states = np.full((n, len(KINECT_V2_JOINTS)), NOT_TRACKED, dtype=np.int8)
    positions[:, _V2_INDEX_OF_V1] = v1_pos
    states[:, _V2_INDEX_OF_V1] = v1_states
    positions[:, JOINT_INDEX["Neck"]] = v1_pos[:, _NECK_FROM]
    states[:, JOINT_INDEX["Neck"]] = v1_states[:, _NECK_FROM]
    return positions, states
