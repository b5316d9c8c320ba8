"""Human body frames and link vectors (reference/mapping.md §1.3–§1.5).

* Upper-torso frame **T** (arms, head): up = SpineShoulder − SpineMid, left =
  ShoulderLeft − ShoulderRight orthogonalised, forward = left × up.
* Pelvis frame **P** (legs): up = SpineMid − SpineBase, left = HipLeft − HipRight.
  ``pelvis_up="SpineShoulder"`` (chosen automatically for Kinect v1 input) uses the whole trunk (SpineShoulder − SpineBase)
  instead: needed for Kinect v1 sources, whose ``Spine`` joint (mapped to SpineMid)
  sits only ~7 cm above HipCenter and ~35° behind the trunk axis, which would tilt
  P back and read standing as ~0.6 rad of hip extension (docs/PREPROCESS.md).

A frame is returned as an array ``R`` of shape (n, 3, 3) whose **rows** are the
frame's x, y, z axes expressed in Kinect camera space K, i.e. ``R = Tᵀ``; the
coordinates of a K-vector ``v`` in the frame are ``R @ v``.

Everything is vectorised over frames and never uses the sign of K's x axis, so
any right-handed, non-mirrored source works; :func:`is_mirrored` catches the rest.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from pipeline.joints import JOINT_INDEX
from pipeline.options import PelvisUp, options_of

#: Shortest usable vector, metres (mapping.md §6: below this a frame is invalid).
MIN_NORM = 1e-9

#: Joints that define each body frame: (up_from, up_to, left_from, left_to).
TORSO_FRAME_JOINTS = ("SpineMid", "SpineShoulder", "ShoulderRight", "ShoulderLeft")
PELVIS_FRAME_JOINTS = ("SpineBase", "SpineMid", "HipRight", "HipLeft")
#: Joints the pelvis up axis may point to (from SpineBase).
PELVIS_UP_JOINTS = options_of(PelvisUp)


def detect_pelvis_up(positions: np.ndarray, valid: np.ndarray | None = None) -> str:
    """Resolve ``pelvis_up="auto"`` from the positions alone.

    A Kinect v1 source after the ingest correspondence has ``Neck`` equal to
    ``SpineShoulder`` (both are v1 ShoulderCenter); then the whole trunk
    ("SpineShoulder") defines P, otherwise "SpineMid" (mapping.md §1.4).

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres
    valid : array-like, shape (n, 25), bool, optional

    Returns
    -------
    {"SpineMid", "SpineShoulder"}
    """
    p = np.asarray(positions, dtype=np.float64)
    neck, top = p[:, JOINT_INDEX["Neck"]], p[:, JOINT_INDEX["SpineShoulder"]]
    both = np.isfinite(neck).all(axis=1) & np.isfinite(top).all(axis=1)
    if valid is not None:
        both &= (
            np.asarray(valid)[:, JOINT_INDEX["Neck"]]
            & np.asarray(valid)[:, JOINT_INDEX["SpineShoulder"]]
        )
    same = np.linalg.norm(neck[both] - top[both], axis=1) < MIN_NORM
    return "SpineShoulder" if both.any() and same.all() else "SpineMid"


def pelvis_frame_joints(pelvis_up: str = "SpineMid") -> tuple[str, str, str, str]:
    """Joints of the pelvis frame P with the up axis SpineBase → ``pelvis_up``."""
    if pelvis_up not in PELVIS_UP_JOINTS:
        raise ValueError(f"pelvis_up must be one of {PELVIS_UP_JOINTS}, got {pelvis_up!r}")
    return ("SpineBase", pelvis_up, "HipRight", "HipLeft")


#: Link vectors: name → (frame, from joint, to joint, unit?). Arms/head in T, legs in P.
LINKS: dict[str, tuple[str, str, str, bool]] = {
    "head": ("T", "Neck", "Head", True),
    "upper_arm_L": ("T", "ShoulderLeft", "ElbowLeft", True),
    "forearm_L": ("T", "ElbowLeft", "WristLeft", True),
    "upper_arm_R": ("T", "ShoulderRight", "ElbowRight", True),
    "forearm_R": ("T", "ElbowRight", "WristRight", True),
    "thumb_L": ("T", "HandLeft", "ThumbLeft", False),
    "thumb_R": ("T", "HandRight", "ThumbRight", False),
    "thigh_L": ("P", "HipLeft", "KneeLeft", True),
    "shank_L": ("P", "KneeLeft", "AnkleLeft", True),
    "foot_L": ("P", "AnkleLeft", "FootLeft", True),
    "thigh_R": ("P", "HipRight", "KneeRight", True),
    "shank_R": ("P", "KneeRight", "AnkleRight", True),
    "foot_R": ("P", "AnkleRight", "FootRight", True),
}


@dataclass(frozen=True)
class LinkVector:
    """One link vector over all frames.

    Attributes
    ----------
    vector : ndarray, shape (n, 3)
        In its body frame (T or P); unit length unless the link is a raw offset
        (the thumb). NaN where not ``ok``.
    ok : ndarray, shape (n,), bool
        Both joints valid, the body frame valid and the length ≥ ``MIN_NORM``.
    """

    vector: np.ndarray
    ok: np.ndarray


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def unit_vectors(v: np.ndarray, min_norm: float = MIN_NORM) -> tuple[np.ndarray, np.ndarray]:
    """Normalise vectors along the last axis.

    Parameters
    ----------
    v : ndarray, shape (..., 3)
    min_norm : float
        Vectors shorter than this (or non-finite) are not normalisable.

    Returns
    -------
    unit : ndarray, shape (..., 3)
        NaN where not ``ok``.
    ok : ndarray, shape (...), bool
    """
    norm = np.linalg.norm(v, axis=-1)
    ok = norm >= min_norm  # False for NaN
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = v / norm[..., None]
    unit[~ok] = np.nan
    return unit, ok


def _frame_from_axes(up: np.ndarray, lateral: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    z, ok_z = unit_vectors(up)
    y_raw = lateral - _dot(lateral, z)[:, None] * z
    y, ok_y = unit_vectors(y_raw)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=1), ok_z & ok_y


def _joint_valid(valid: np.ndarray | None, n: int, names: tuple[str, ...]) -> np.ndarray:
    if valid is None:
        return np.ones(n, dtype=bool)
    return np.all(valid[:, [JOINT_INDEX[j] for j in names]], axis=1)


def body_frame(
    positions: np.ndarray, joints: tuple[str, str, str, str], valid: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Return a body frame from an up vector (primary) and a left vector (orthogonalised).

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres, Kinect camera space
    joints : (up_from, up_to, left_from, left_to)
        Kinect v2 joint names, e.g. :data:`TORSO_FRAME_JOINTS`.
    valid : ndarray, shape (n, 25), bool, optional
        Joint validity; all valid when omitted (NaN positions still fail).

    Returns
    -------
    rows : ndarray, shape (n, 3, 3)
        Rows are the frame's x (forward), y (left), z (up) axes in K.
    ok : ndarray, shape (n,), bool
    """
    p = np.asarray(positions, dtype=np.float64)
    a, b, c, d = (JOINT_INDEX[j] for j in joints)
    rows, ok = _frame_from_axes(p[:, b] - p[:, a], p[:, d] - p[:, c])
    return rows, ok & _joint_valid(valid, p.shape[0], joints)


def torso_frame(
    positions: np.ndarray, valid: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Upper-torso frame T (mapping.md §1.3); see :func:`body_frame`."""
    return body_frame(positions, TORSO_FRAME_JOINTS, valid)


def pelvis_frame(
    positions: np.ndarray, valid: np.ndarray | None = None, pelvis_up: str = "SpineMid"
) -> tuple[np.ndarray, np.ndarray]:
    """Pelvis frame P (mapping.md §1.4); see :func:`body_frame` and :func:`pelvis_frame_joints`."""
    return body_frame(positions, pelvis_frame_joints(pelvis_up), valid)


def link_vectors(
    positions: np.ndarray,
    valid: np.ndarray | None = None,
    names: tuple[str, ...] | None = None,
    pelvis_up: str = "auto",
) -> dict[str, LinkVector]:
    """Return the link vectors of mapping.md §1.5, each in its body frame.

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres, Kinect camera space
        Joints in ``KINECT_V2_JOINTS`` order.
    valid : array-like, shape (n, 25), bool, optional
        Joint validity (e.g. ``Resampled.valid``); default: finite positions.
    names : tuple of str, optional
        Subset of :data:`LINKS` to compute (default all).
    pelvis_up : {"auto", "SpineMid", "SpineShoulder"}
        Up axis of the pelvis frame P (from SpineBase); "SpineShoulder" for Kinect v1.
        "auto" (default): :func:`detect_pelvis_up`.

    Returns
    -------
    dict
        Link name → :class:`LinkVector`.
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (25, 3):
        raise ValueError(f"positions must have shape (n, 25, 3), got {p.shape}")
    v = np.isfinite(p).all(axis=2) if valid is None else np.asarray(valid, dtype=bool)
    if pelvis_up == "auto":
        pelvis_up = detect_pelvis_up(p, v)
    frames: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    out: dict[str, LinkVector] = {}
    for name in names or tuple(LINKS):
        frame_name, j0, j1, make_unit = LINKS[name]
        if frame_name not in frames:
            joints = TORSO_FRAME_JOINTS if frame_name == "T" else pelvis_frame_joints(pelvis_up)
            frames[frame_name] = body_frame(p, joints, v)
        rows, frame_ok = frames[frame_name]
        i0, i1 = JOINT_INDEX[j0], JOINT_INDEX[j1]
        local = np.einsum("nij,nj->ni", rows, p[:, i1] - p[:, i0])
        ok = frame_ok & v[:, i0] & v[:, i1]
        if make_unit:
            local, norm_ok = unit_vectors(local)
            ok &= norm_ok
        else:
            ok &= np.isfinite(local).all(axis=1)
        local[~ok] = np.nan
        out[name] = LinkVector(local, ok)
    return out


def is_mirrored(positions: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """Mirror / handedness check of mapping.md §1.5.

    For a user facing the sensor, the torso's forward axis x_T expressed in K must
    have a negative z component (forward points towards the sensor). A positive one
    means the input is mirrored (x flipped or left/right labels swapped).

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres, Kinect camera space
    valid : array-like, shape (n, 25), bool, optional

    Returns
    -------
    ndarray, shape (n,), bool
        True where the frame looks mirrored; False where T cannot be built.
    """
    rows, ok = torso_frame(np.asarray(positions, dtype=np.float64), valid)
    return ok & (rows[:, 0, 2] > 0)


def stack_links(links: Mapping[str, LinkVector], names: tuple[str, ...]) -> np.ndarray:
    """Stack link vectors into one array of shape (n, len(names), 3) (NaN where not ok)."""
    return np.stack([links[k].vector for k in names], axis=1)
