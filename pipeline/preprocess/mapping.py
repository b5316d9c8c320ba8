"""Human skeleton → NAO joint angles: the analytical link-vector / virtual-joint mapping.

Implements reference/mapping.md §1–§3 (the project's "GA-LVVJ" replacement, tagged
[R] there): link vectors in the upper-torso frame T (arms, head) and the pelvis frame
P (legs); each NAO revolute joint is a *virtual joint* and every child link is
expressed in the virtual frame of its parent, so NAO forward kinematics of the
angles reproduces every human link direction (tests T9, T10).

Conventions (NAO): ShoulderPitch + = arm down, ShoulderRoll + = towards the robot's
left, LElbowRoll ≤ 0 ≤ RElbowRoll when bent, HipPitch − = thigh forward, HipRoll + =
leg to the left, KneePitch + = bent, AnklePitch + = toes down.

Invalid frames (a joint an angle needs is invalid, or a frame/link cannot be built)
give NaN for that angle. Singular cases hold the previous frame's value (0 at the
start), vectorised as a forward fill (:func:`~pipeline.preprocess.holds.hold_previous`).
Raw angles are clamped to the joint limits only when ``clamp=True``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TypedDict, Unpack

import numpy as np
import pandas as pd

from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.options import AnkleMode, HipYawPitchMode, options_of
from pipeline.preprocess.frames import LinkVector, link_vectors, pelvis_frame_joints
from pipeline.preprocess.frames import is_mirrored as is_mirrored  # re-export (mapping.md §1.5)
from pipeline.preprocess.holds import hold_previous
from pipeline.preprocess.nao_directions import (
    E_X,
    HIP_YAW_PITCH_AXIS,
    rotate_about_axis,
    rotate_x,
    rotate_y,
)

#: ShoulderPitch is singular when √(u_x² + u_z²) is below this (arm ≈ 6° from lateral).
SHOULDER_PITCH_SINGULAR = 0.10
#: ElbowYaw is singular when sin(bend) is below this (arm within 8° of straight).
ELBOW_YAW_SINGULAR = float(np.sin(np.deg2rad(8.0)))
#: WristYaw is singular when the thumb offset's component ⟂ the forearm is below this (m).
WRIST_YAW_SINGULAR_M = 1e-3
#: HipYawPitch estimate: minimum |k| (sin 15°) for a usable knee-axis normal.
HIP_YAW_PITCH_MIN_SIN = float(np.sin(np.deg2rad(15.0)))

#: Angles whose values come from atan2 and can wrap at ±π (unwrap before smoothing).
CIRCULAR_JOINTS: tuple[str, ...] = (
    "HeadPitch", "LShoulderPitch", "RShoulderPitch", "LElbowYaw", "RElbowYaw",
    "LWristYaw", "RWristYaw", "LHipRoll", "RHipRoll", "LAnklePitch", "RAnklePitch",
    "LAnkleRoll", "RAnkleRoll",
)  # fmt: skip

HIP_YAW_PITCH_MODES = options_of(HipYawPitchMode)
ANKLE_MODES = options_of(AnkleMode)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def _clip1(x: np.ndarray) -> np.ndarray:
    return np.clip(x, -1.0, 1.0)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """``wrap(a) = atan2(sin a, cos a)``, into (−π, π] (NaN preserved)."""
    return np.arctan2(np.sin(a), np.cos(a))


def input_joints(
    hip_yaw_pitch: str = "zero",
    ankle_mode: str = "flat",
    wrist_yaw: bool = False,
    pelvis_up: str = "SpineMid",
) -> dict[str, tuple[str, ...]]:
    """Return the Kinect v2 joints each NAO angle needs (its validity gate, mapping.md §3.1).

    Parameters
    ----------
    hip_yaw_pitch, ankle_mode, wrist_yaw, pelvis_up
        As :func:`nao_angles_from_positions`.

    Returns
    -------
    dict
        NAO joint name → Kinect joint names. Constant angles (HeadYaw, WristYaw when
        not mapped, HipYawPitch in "zero" mode) need none. WristYaw in the optional
        mode lists only the arm: a thumb that is not tracked makes it *hold*.
    """
    torso = ("SpineMid", "SpineShoulder", "ShoulderLeft", "ShoulderRight")
    pelvis: tuple[str, ...]
    if pelvis_up == "auto":  # either up joint may be used
        pelvis = ("SpineBase", "SpineMid", "SpineShoulder", "HipRight", "HipLeft")
    else:
        pelvis = pelvis_frame_joints(pelvis_up)
    out: dict[str, tuple[str, ...]] = {"HeadYaw": (), "HeadPitch": torso + ("Neck", "Head")}
    for s, side in (("L", "Left"), ("R", "Right")):
        arm = torso + (f"Shoulder{side}", f"Elbow{side}")
        out[f"{s}ShoulderPitch"] = arm
        out[f"{s}ShoulderRoll"] = arm
        out[f"{s}ElbowYaw"] = arm + (f"Wrist{side}",)
        out[f"{s}ElbowRoll"] = arm + (f"Wrist{side}",)
        out[f"{s}WristYaw"] = arm + (f"Wrist{side}",) if wrist_yaw else ()
        hip = pelvis + (f"Hip{side}", f"Knee{side}")
        knee = hip + (f"Ankle{side}",)
        out[f"{s}HipYawPitch"] = () if hip_yaw_pitch == "zero" else pelvis
        out[f"{s}HipRoll"] = hip
        out[f"{s}HipPitch"] = hip
        out[f"{s}KneePitch"] = knee
        out[f"{s}AnklePitch"] = knee if ankle_mode == "flat" else knee + (f"Foot{side}",)
        out[f"{s}AnkleRoll"] = hip
    return {k: tuple(dict.fromkeys(out[k])) for k in NAO_JOINTS}


# --------------------------------------------------------------------------- arms


def arm_angles(
    side: str,
    upper_arm: LinkVector,
    forearm: LinkVector,
    thumb: LinkVector | None = None,
) -> dict[str, np.ndarray]:
    """ShoulderPitch/Roll, ElbowYaw/Roll (and optionally WristYaw) of one arm, raw.

    Parameters
    ----------
    side : {"L", "R"}
    upper_arm, forearm : LinkVector
        Unit link vectors u and f in the torso frame T, shape (n, 3).
    thumb : LinkVector, optional
        Hand → thumb offset τ in T (metres). When given, WristYaw is mapped
        (mapping.md §2.4); otherwise it is 0.

    Returns
    -------
    dict
        ``"<S>ShoulderPitch"``, ... → ndarray, shape (n,), radians (NaN where invalid).
    """
    u, f = upper_arm.vector, forearm.vector
    ok_u = upper_arm.ok
    ok_uf = ok_u & forearm.ok
    # Shoulder: invert u = (cos SP cos SR, sin SR, −sin SP cos SR).
    sr = np.arcsin(_clip1(u[:, 1]))
    r = np.hypot(u[:, 0], u[:, 2])
    sp = hold_previous(np.arctan2(-u[:, 2], u[:, 0]), ~(ok_u & (r >= SHOULDER_PITCH_SINGULAR)))
    # Virtual shoulder frame R_S = [u, a, b]: b is the pitched z axis (orthogonalised
    # against u, which only matters while SP is held), a = b × u.
    b = np.stack([np.sin(sp), np.zeros_like(sp), np.cos(sp)], axis=1)
    b = b - _dot(b, u)[:, None] * u
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    a = np.cross(b, u)
    fx, fy, fz = _dot(u, f), _dot(a, f), _dot(b, f)
    bend = np.arccos(_clip1(fx))
    sign = 1.0 if side == "L" else -1.0  # L: sin ER < 0, R: sin ER > 0
    er = -sign * bend
    ey_raw = np.arctan2(-sign * fz, -sign * fy)
    ey = hold_previous(ey_raw, ~(ok_uf & (np.sin(bend) >= ELBOW_YAW_SINGULAR)))
    if thumb is not None:
        wy = _wrist_yaw(side, u, a, b, ey, er, thumb)
        wy[~ok_uf] = np.nan
    else:
        wy = np.zeros(u.shape[0])
    sp[~ok_u] = np.nan
    sr[~ok_u] = np.nan
    er[~ok_uf] = np.nan
    ey[~ok_uf] = np.nan
    return {
        f"{side}ShoulderPitch": sp,
        f"{side}ShoulderRoll": sr,
        f"{side}ElbowYaw": ey,
        f"{side}ElbowRoll": er,
        f"{side}WristYaw": wy,
    }


def _wrist_yaw(
    side: str,
    u: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    ey: np.ndarray,
    er: np.ndarray,
    thumb: LinkVector,
) -> np.ndarray:
    """WristYaw of mapping.md §2.4: τ' = R_Fᵀ τ with R_F = R_S·Rx(EY)·Rz(ER)."""
    tau = thumb.vector
    w = np.stack([_dot(u, tau), _dot(a, tau), _dot(b, tau)], axis=1)  # R_Sᵀ τ
    v = rotate_x(w, -ey)  # Rx(EY)ᵀ
    ty = -np.sin(er) * v[:, 0] + np.cos(er) * v[:, 1]  # (Rz(ER)ᵀ v)_y
    tz = v[:, 2]
    phi = np.arctan2(tz, ty)
    wy = wrap_angle(phi - np.pi) if side == "L" else wrap_angle(phi)
    usable = thumb.ok & (np.hypot(ty, tz) >= WRIST_YAW_SINGULAR_M)
    return hold_previous(wy, ~usable)


# --------------------------------------------------------------------------- legs


def _fold_half_pi(g: np.ndarray) -> np.ndarray:
    """Fold an angle in (−π, π] into (−π/2, π/2] by ±π."""
    g = np.where(g > np.pi / 2, g - np.pi, g)
    return np.where(g <= -np.pi / 2, g + np.pi, g)


def hip_yaw_pitch_estimate(
    legs: Mapping[str, tuple[LinkVector, LinkVector, LinkVector | None]],
    limits: tuple[float, float] = NAO_V5_LIMITS["LHipYawPitch"],
) -> tuple[np.ndarray, np.ndarray]:
    """Return the shared HipYawPitch γ that lines NAO's knee axis up with the human's (§2.5).

    Parameters
    ----------
    legs : mapping
        ``{"L": (thigh, shank, foot), "R": (...)}`` unit link vectors in the pelvis
        frame P, shape (n, 3); ``foot`` may be None (no straight-knee fallback).
    limits : (float, float)
        HipYawPitch range, radians; the mean γ is clamped to it.

    Returns
    -------
    gamma : ndarray, shape (n,), radians
        Same value for both legs. Held (0 at start) where no leg gives an estimate.
    estimated : ndarray, shape (n,), bool
        True where at least one leg gave an estimate.
    """
    total = None
    count = None
    for side, (t, s, p) in legs.items():
        k1 = np.cross(t.vector, s.vector)
        n1 = np.linalg.norm(k1, axis=1)
        use1 = t.ok & s.ok & (n1 >= HIP_YAW_PITCH_MIN_SIN)
        k = np.where(use1[:, None], k1 / np.where(use1, n1, 1.0)[:, None], np.nan)
        avail = use1
        if p is not None:
            k2 = np.cross(p.vector, s.vector)
            n2 = np.linalg.norm(k2, axis=1)
            use2 = ~use1 & p.ok & s.ok & (n2 >= HIP_YAW_PITCH_MIN_SIN)
            k = np.where(use2[:, None], k2 / np.where(use2, n2, 1.0)[:, None], k)
            avail = use1 | use2
        n_cross_x = np.cross(HIP_YAW_PITCH_AXIS[side], E_X)
        g = _fold_half_pi(np.arctan2(-k[:, 0], k @ n_cross_x))
        g = np.where(avail, g, 0.0)
        total = g if total is None else total + g
        count = avail.astype(np.int64) if count is None else count + avail
    assert total is not None and count is not None
    estimated = count > 0
    mean = np.where(estimated, total / np.maximum(count, 1), 0.0)
    gamma = hold_previous(mean, ~estimated)
    return np.clip(gamma, limits[0], limits[1]), estimated


def _foot_ankle_pitch(
    foot: LinkVector | None,
    n_axis: np.ndarray,
    gamma: np.ndarray,
    hip_roll: np.ndarray,
    hip_knee_pitch: np.ndarray,
    ok: np.ndarray,
    offset: float | None,
    calibration_frames: int,
) -> np.ndarray:
    """AnklePitch of ``ankle_mode="foot"``: the foot vector's pitch in the shank frame − AP0.

    Parameters
    ----------
    foot : LinkVector
        Unit ankle → foot vectors in the pelvis frame P, shape (n, 3).
    n_axis : numpy.ndarray, shape (3,)
        HipYawPitch axis of the side.
    gamma, hip_roll, hip_knee_pitch : numpy.ndarray, shape (n,)
        HipYawPitch, HipRoll and HipPitch + KneePitch, radians.
    ok : numpy.ndarray, shape (n,), bool
        Frames whose thigh and shank are valid.
    offset : float or None
        AP0, radians; None: the median raw angle over the first ``calibration_frames``
        valid frames (0 when there are none).
    calibration_frames : int

    Returns
    -------
    numpy.ndarray, shape (n,)
        Radians; NaN where the thigh, shank or foot is invalid.

    Raises
    ------
    ValueError
        ``foot`` is None.
    """
    if foot is None:
        raise ValueError("ankle_mode='foot' needs the foot link vector")
    ok = ok & foot.ok
    pp = rotate_y(
        rotate_x(rotate_about_axis(foot.vector, n_axis, -gamma), -hip_roll), -hip_knee_pitch
    )
    ap_raw = np.arctan2(-pp[:, 2], pp[:, 0])
    if offset is None:
        first = np.flatnonzero(ok)[: max(int(calibration_frames), 1)]
        offset = float(np.median(ap_raw[first])) if first.size else 0.0
    return np.where(ok, ap_raw - offset, np.nan)


def leg_angles(
    side: str,
    thigh: LinkVector,
    shank: LinkVector,
    foot: LinkVector | None = None,
    gamma: np.ndarray | None = None,
    ankle_mode: str = "flat",
    ankle_pitch_offset: float | None = None,
    foot_calibration_frames: int = 10,
) -> dict[str, np.ndarray]:
    """HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll of one leg, raw (§2.6).

    Parameters
    ----------
    side : {"L", "R"}
    thigh, shank : LinkVector
        Unit link vectors t, s in the pelvis frame P, shape (n, 3).
    foot : LinkVector, optional
        Unit ankle → foot vector p in P; needed for ``ankle_mode="foot"``.
    gamma : ndarray, shape (n,), optional
        HipYawPitch, radians (default 0): HipRoll/Pitch come from t' = R_n(γ)ᵀ t.
    ankle_mode : {"flat", "foot"}
        "flat": AP = −(HP + KP), sole parallel to the torso base. "foot": AP from
        the foot vector, minus the calibration offset AP0.
    ankle_pitch_offset : float, optional
        AP0 of "foot" mode, radians. Default: the median raw foot angle over the
        first ``foot_calibration_frames`` valid frames (assumed neutral standing).
    foot_calibration_frames : int
        Frames used for the default AP0.

    Returns
    -------
    dict
        ``"<S>HipRoll"``, ... → ndarray, shape (n,), radians (NaN where invalid).
    """
    t, s = thigh.vector, shank.vector
    ok_t, ok_ts = thigh.ok, thigh.ok & shank.ok
    n_axis = HIP_YAW_PITCH_AXIS[side]
    g = np.zeros(t.shape[0]) if gamma is None else np.asarray(gamma, dtype=np.float64)
    tp = t if gamma is None else rotate_about_axis(t, n_axis, -g)
    hr = np.arctan2(tp[:, 1], -tp[:, 2])
    hp = np.arctan2(-tp[:, 0], np.hypot(tp[:, 1], tp[:, 2]))
    kp = np.arccos(_clip1(_dot(t, s)))
    if ankle_mode == "flat":
        ap = np.where(ok_ts, -(hp + kp), np.nan)
    elif ankle_mode == "foot":
        ap = _foot_ankle_pitch(
            foot, n_axis, g, hr, hp + kp, ok_ts, ankle_pitch_offset, foot_calibration_frames
        )
    else:
        raise ValueError(f"ankle_mode must be one of {ANKLE_MODES}, got {ankle_mode!r}")
    hr[~ok_t], hp[~ok_t], kp[~ok_ts] = np.nan, np.nan, np.nan
    ar = -hr
    return {
        f"{side}HipRoll": hr,
        f"{side}HipPitch": hp,
        f"{side}KneePitch": kp,
        f"{side}AnklePitch": ap,
        f"{side}AnkleRoll": ar,
    }


# --------------------------------------------------------------------------- whole body


def limit_arrays(
    limits: Mapping[str, tuple[float, float]] = NAO_V5_LIMITS,
    joints: tuple[str, ...] = NAO_JOINTS,
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) limit vectors, shape (len(joints),), radians."""
    lo = np.array([limits[j][0] for j in joints], dtype=np.float64)
    hi = np.array([limits[j][1] for j in joints], dtype=np.float64)
    return lo, hi


def clamp_angles(
    angles: np.ndarray,
    limits: Mapping[str, tuple[float, float]] = NAO_V5_LIMITS,
    joints: tuple[str, ...] = NAO_JOINTS,
) -> np.ndarray:
    """Clamp angles to the joint limits (NaN preserved).

    Parameters
    ----------
    angles : array-like, shape (n, len(joints)), radians
    limits : mapping
        Joint name → (min, max), radians.
    joints : tuple of str
        Column order of ``angles``.

    Returns
    -------
    ndarray, shape (n, len(joints)), float64
    """
    lo, hi = limit_arrays(limits, joints)
    return np.clip(np.asarray(angles, dtype=np.float64), lo, hi)


def _both_legs(
    links: Mapping[str, LinkVector],
    n: int,
    hip_yaw_pitch: str,
    ankle_mode: str,
    limits: Mapping[str, tuple[float, float]],
    ankle_pitch_offset: tuple[float, float] | None,
    foot_calibration_frames: int,
) -> dict[str, np.ndarray]:
    """HipYawPitch and the :func:`leg_angles` of both legs (arguments as :func:`nao_angle_array`).

    Returns
    -------
    dict
        ``"<S>HipYawPitch"``, ``"<S>HipRoll"``, ... → ndarray, shape (n,), radians.
    """
    out: dict[str, np.ndarray] = {}
    gamma = None
    if hip_yaw_pitch == "estimate":
        legs = {
            side: (links[f"thigh_{side}"], links[f"shank_{side}"], links[f"foot_{side}"])
            for side in ("L", "R")
        }
        gamma, _ = hip_yaw_pitch_estimate(legs, limits["LHipYawPitch"])
    for i, side in enumerate(("L", "R")):
        out[f"{side}HipYawPitch"] = np.zeros(n) if gamma is None else gamma
        out |= leg_angles(
            side,
            links[f"thigh_{side}"],
            links[f"shank_{side}"],
            links.get(f"foot_{side}"),
            gamma,
            ankle_mode,
            None if ankle_pitch_offset is None else ankle_pitch_offset[i],
            foot_calibration_frames,
        )
    return out


def nao_angle_array(
    positions: np.ndarray,
    valid: np.ndarray | None = None,
    hip_yaw_pitch: str = "zero",
    ankle_mode: str = "flat",
    wrist_yaw: bool = False,
    clamp: bool = True,
    limits: Mapping[str, tuple[float, float]] = NAO_V5_LIMITS,
    ankle_pitch_offset: tuple[float, float] | None = None,
    foot_calibration_frames: int = 10,
    pelvis_up: str = "auto",
) -> np.ndarray:
    """As :func:`nao_angles_from_positions`, as a plain array.

    Returns
    -------
    ndarray, shape (n, 24), float64, radians
        Columns in ``NAO_JOINTS`` order; NaN where an angle's inputs are invalid.
    """
    if hip_yaw_pitch not in HIP_YAW_PITCH_MODES:
        raise ValueError(
            f"hip_yaw_pitch must be one of {HIP_YAW_PITCH_MODES}, got {hip_yaw_pitch!r}"
        )
    if ankle_mode not in ANKLE_MODES:
        raise ValueError(f"ankle_mode must be one of {ANKLE_MODES}, got {ankle_mode!r}")
    p = np.asarray(positions, dtype=np.float64)
    names = ["head", "upper_arm_L", "forearm_L", "upper_arm_R", "forearm_R"]
    names += ["thigh_L", "shank_L", "thigh_R", "shank_R"]
    if wrist_yaw:
        names += ["thumb_L", "thumb_R"]
    if hip_yaw_pitch == "estimate" or ankle_mode == "foot":
        names += ["foot_L", "foot_R"]
    with np.errstate(invalid="ignore", divide="ignore"):
        links = link_vectors(p, valid, tuple(names), pelvis_up)
        n = p.shape[0]
        h = links["head"]
        out: dict[str, np.ndarray] = {
            "HeadYaw": np.zeros(n),
            "HeadPitch": np.where(h.ok, np.arctan2(h.vector[:, 0], h.vector[:, 2]), np.nan),
        }
        for side in ("L", "R"):
            thumb = links[f"thumb_{side}"] if wrist_yaw else None
            out |= arm_angles(side, links[f"upper_arm_{side}"], links[f"forearm_{side}"], thumb)
        out |= _both_legs(
            links, n, hip_yaw_pitch, ankle_mode, limits, ankle_pitch_offset, foot_calibration_frames
        )
    angles = np.column_stack([out[j] for j in NAO_JOINTS])
    return clamp_angles(angles, limits) if clamp else angles


class MappingOptions(TypedDict, total=False):
    """Keyword options of the mapping (:func:`nao_angle_array` holds their defaults)."""

    hip_yaw_pitch: str
    ankle_mode: str
    wrist_yaw: bool
    clamp: bool
    limits: Mapping[str, tuple[float, float]]
    ankle_pitch_offset: tuple[float, float] | None
    foot_calibration_frames: int
    pelvis_up: str


def nao_angles_from_positions(
    positions: np.ndarray, valid: np.ndarray | None = None, **options: Unpack[MappingOptions]
) -> pd.DataFrame:
    """NAO joint angles from Kinect joint positions (reference/mapping.md §1–§3).

    Parameters
    ----------
    positions : array-like, shape (n_frames, 25, 3), metres
        Kinect camera-space joint positions in ``KINECT_V2_JOINTS`` order (Kinect v1
        sources after the ingest correspondence, Neck = ShoulderCenter).
    valid : array-like, shape (n_frames, 25), bool, optional
        Joint validity (e.g. ``Resampled.valid``); default: finite positions.
    **options
        :class:`MappingOptions`, with the defaults of :func:`nao_angle_array`:
    hip_yaw_pitch : {"zero", "estimate"}
        "zero" (default, safest for balance) or the knee-axis estimate of §2.5.
    ankle_mode : {"flat", "foot"}
        "flat" (default): sole parallel to the torso base; "foot": from the Kinect
        foot vector with the offset AP0 taken from the first frames (§2.6).
    wrist_yaw : bool
        Map WristYaw from the thumb (§2.4); default False (WristYaw = 0).
    clamp : bool
        Clamp to ``limits`` (default). ``False`` returns the raw angles.
    limits : mapping
        Joint name → (min, max), radians (default NAO V5, reference/nao.md).
    ankle_pitch_offset : (float, float), optional
        AP0 for the left and right foot in "foot" mode, radians.
    foot_calibration_frames : int
        Frames (from the first valid one) whose median foot angle is AP0.
    pelvis_up : {"auto", "SpineMid", "SpineShoulder"}
        Up axis of the pelvis frame P from SpineBase: "SpineMid" (mapping.md §1.4,
        Kinect v2) or the whole trunk, "SpineShoulder" (Kinect v1, whose Spine joint
        is too close to HipCenter and behind the trunk axis to define P). "auto"
        (default): "SpineShoulder" when Neck ≡ SpineShoulder (a v1 source after
        ingest), else "SpineMid" (:func:`~pipeline.preprocess.frames.detect_pelvis_up`).

    Returns
    -------
    pandas.DataFrame, shape (n_frames, 24)
        Columns ``NAO_JOINTS``, radians, float64. NaN where an angle's input joints
        are invalid (see :func:`input_joints`).
    """
    return pd.DataFrame(nao_angle_array(positions, valid, **options), columns=list(NAO_JOINTS))


# --------------------------------------------------------------------------- continuity


def mapping_conditioning(
    positions: np.ndarray,
    valid: np.ndarray | None = None,
    pelvis_up: str = "auto",
) -> np.ndarray:
    """How well each mapped angle is determined at each frame (its singular-pose measure).

    The analytical mapping has poses where an angle is a rotation about the link
    it positions and so cannot be observed (mapping.md §2): ShoulderPitch with the arm
    along the shoulder axis (measure ``√(u_x² + u_z²)``), ElbowYaw with a straight
    elbow (``sin bend = |u × f|``), HipRoll / AnkleRoll with the thigh pointing forward
    in a deep bow (``√(t_y² + t_z²)``, the cosine of the hip flexion) and HeadPitch
    with the head vector along the torso's y axis (``√(h_x² + h_z²)``).

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres
    valid : array-like, shape (n, 25), bool, optional
    pelvis_up : {"auto", "SpineMid", "SpineShoulder"}
        As :func:`nao_angles_from_positions`.

    Returns
    -------
    ndarray, shape (n, 24), in [0, 1]
        ``NAO_JOINTS`` order; 1 for angles without a singular pose; NaN where the links
        are invalid.
    """
    p = np.asarray(positions, dtype=np.float64)
    names = ("head", "upper_arm_L", "forearm_L", "upper_arm_R", "forearm_R", "thigh_L", "thigh_R")
    with np.errstate(invalid="ignore", divide="ignore"):
        links = link_vectors(p, valid, names, pelvis_up)
        out = np.ones((p.shape[0], len(NAO_JOINTS)))
        col = {j: i for i, j in enumerate(NAO_JOINTS)}
        h = links["head"].vector
        out[:, col["HeadPitch"]] = np.hypot(h[:, 0], h[:, 2])
        for side in ("L", "R"):
            u, f = links[f"upper_arm_{side}"].vector, links[f"forearm_{side}"].vector
            lateral = np.hypot(u[:, 0], u[:, 2])
            out[:, col[f"{side}ShoulderPitch"]] = lateral
            # ElbowYaw is measured about the pitched shoulder frame: it also absorbs the
            # twist while ShoulderPitch is held (arm along the shoulder axis).
            out[:, col[f"{side}ElbowYaw"]] = np.minimum(
                np.linalg.norm(np.cross(u, f), axis=1), lateral
            )
            t = links[f"thigh_{side}"].vector
            hip = np.hypot(t[:, 1], t[:, 2])
            out[:, col[f"{side}HipRoll"]] = hip
            out[:, col[f"{side}AnkleRoll"]] = hip
    return np.clip(out, 0.0, 1.0)


def conditioning_weight(conditioning: np.ndarray, low: float, high: float) -> np.ndarray:
    """Blend weight of the measured angle: 0 at or below ``low``, 1 at or above ``high``.

    Parameters
    ----------
    conditioning : ndarray, any shape, in [0, 1] (NaN → 1: nothing to blend)
    low, high : float
        0 ≤ low < high ≤ 1.

    Returns
    -------
    ndarray, same shape, in [0, 1] (a smoothstep between the two, so its slope is 0 at
    both ends)
    """
    if not 0.0 <= low < high:
        raise ValueError(f"need 0 <= low < high, got low={low}, high={high}")
    x = np.clip((np.nan_to_num(conditioning, nan=1.0) - low) / (high - low), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def branch_into_limits(
    angles: np.ndarray,
    circular: np.ndarray,
    limits: Mapping[str, tuple[float, float]] = NAO_V5_LIMITS,
    joints: tuple[str, ...] = NAO_JOINTS,
) -> np.ndarray:
    """Shift each unwrapped circular column by the multiple of 2π nearest its joint range.

    Parameters
    ----------
    angles : ndarray, shape (n, k), radians (circular columns unwrapped, continuous)
    circular : ndarray, shape (k,), bool
    limits, joints
        As :func:`clamp_angles`.

    Returns
    -------
    ndarray, shape (n, k)
        The circular columns moved by 2πm (one m per column) so that their median is
        closest to the middle of the joint range; the others unchanged.
    """
    lo, hi = limit_arrays(limits, joints)
    a = np.asarray(angles, dtype=np.float64).copy()
    if a.shape[0] == 0:
        return a
    median = np.nanmedian(a, axis=0)
    m = np.round((0.5 * (lo + hi) - median) / (2.0 * np.pi))
    a[:, circular] += 2.0 * np.pi * np.nan_to_num(m[circular])
    return a
