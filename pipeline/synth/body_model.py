"""Kinematic human skeleton producing the 25 Kinect v2 joints from joint-space channels.

World frame W (metres): floor at z = 0, x forward (the direction the subject faces at
rest), y to the subject's left, z up. The pelvis ("hip centre", the midpoint of the hip
joint centres) carries the trunk chain (SpineBase → SpineMid → SpineShoulder → Neck →
Head, shoulders) and the two legs.

Legs are solved from the feet: every foot stands at a fixed spot on the floor, and the
planted posture of each leg is found by analytic two-link inverse kinematics from the
hip to that spot (knee pointing over the toes). The leg channels of
:mod:`pipeline.synth.channels` are *changes* of hip, knee and ankle angles on top of that
planted posture, so a stance leg (all changes zero) keeps its foot exactly where it
stands, and a swing leg lifts off and lands on the same spot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.joints import JOINT_INDEX, KINECT_V2_JOINTS
from pipeline.synth.anthropometry import SEGMENT_MASS, BodyDimensions
from pipeline.synth.channels import CH, LUMBAR_SHARE
from pipeline.synth.rotations import apply, matrix_from_axis_angle, rot_x, rot_y, rot_z, unit

J = JOINT_INDEX
#: Shoulder elevation (shrug) with the arm raised above 60°, fraction of stature.
SHRUG_FRACTION = 0.018
#: Smallest knee flexion of a planted leg (the knee never locks), rad.
KNEE_MIN_FLEX = np.deg2rad(1.0)
#: Smoothing of the reach limit of the pelvis height, metres.
REACH_SOFTNESS_M = 0.002
_E_DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class Stance:
    """Where the feet stand and how the subject stands (world frame W).

    Attributes
    ----------
    ankle_left, ankle_right : ndarray, shape (3,), metres
        Ankle joint positions of the planted feet.
    toe_out_left, toe_out_right : float, rad
        Outward turn of each foot (+ = toes outwards).
    knee_flex : float, rad
        Knee flexion when standing at rest.
    com_forward : float, metres
        Where the CoM is held, forward of the ankles.
    """

    ankle_left: np.ndarray
    ankle_right: np.ndarray
    toe_out_left: float
    toe_out_right: float
    knee_flex: float
    com_forward: float

    def ankle(self, side: str) -> np.ndarray:
        """Ankle position of ``side`` ("L" or "R") on the floor, shape (3,), metres."""
        return self.ankle_left if side == "L" else self.ankle_right

    def foot_yaw(self, side: str) -> float:
        """Heading of the foot, rad (+ = towards +y)."""
        return self.toe_out_left if side == "L" else -self.toe_out_right


@dataclass
class BodyState:
    """Output of the body model for ``n`` frames (world frame W, metres).

    Attributes
    ----------
    positions : ndarray, shape (n, 25, 3)
        Kinect v2 joints in ``KINECT_V2_JOINTS`` order.
    heels : ndarray, shape (n, 2, 3)
        Heel points (left, right); not Kinect joints, used for floor and balance checks.
    com : ndarray, shape (n, 3)
        Whole-body centre of mass.
    com_target : ndarray, shape (n, 2)
        Where the balance solver held the CoM (x, y).
    """

    positions: np.ndarray
    heels: np.ndarray
    com: np.ndarray
    com_target: np.ndarray


def _com_weights() -> np.ndarray:
    """Weights (25,) such that ``CoM = Σ_j w_j · p_j`` (Dempster segments)."""
    w = np.zeros(len(KINECT_V2_JOINTS))

    def seg(prox: str, dist: str, key: str) -> None:
        m, r = SEGMENT_MASS[key]
        w[J[prox]] += m * (1.0 - r)
        w[J[dist]] += m * r

    seg("Neck", "Head", "head_neck")
    m_trunk = SEGMENT_MASS["trunk"][0]
    w[J["SpineBase"]] += 0.25 * m_trunk
    w[J["SpineMid"]] += 0.5 * m_trunk
    w[J["SpineShoulder"]] += 0.25 * m_trunk
    for side in ("Left", "Right"):
        seg(f"Shoulder{side}", f"Elbow{side}", "upper_arm")
        seg(f"Elbow{side}", f"Wrist{side}", "forearm")
        w[J[f"Hand{side}"]] += SEGMENT_MASS["hand"][0]
        seg(f"Hip{side}", f"Knee{side}", "thigh")
        seg(f"Knee{side}", f"Ankle{side}", "shank")
        seg(f"Ankle{side}", f"Foot{side}", "foot")
    return w


COM_WEIGHTS = _com_weights()


def whole_body_com(positions: np.ndarray) -> np.ndarray:
    """Whole-body centre of mass from Kinect joints (Dempster segment masses).

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres

    Returns
    -------
    ndarray, shape (n, 3), metres
    """
    return np.tensordot(positions, COM_WEIGHTS, axes=([1], [0]))


def pelvis_rotation(channels: np.ndarray) -> np.ndarray:
    """Pelvis orientation ``Rz(yaw)·Ry(pitch)·Rx(roll)``, shape (n, 3, 3)."""
    return (
        rot_z(channels[:, CH["pelvis_yaw"]])
        @ rot_y(channels[:, CH["pelvis_pitch"]])
        @ rot_x(channels[:, CH["pelvis_roll"]])
    )


def standing_hip_height(dims: BodyDimensions, stance: Stance) -> float:
    """Height of the hip centre when standing at rest (knees flexed ``stance.knee_flex``), m."""
    t, s = dims.thigh, dims.shank
    reach = np.sqrt(t * t + s * s + 2 * t * s * np.cos(stance.knee_flex))
    half_width = 0.5 * abs(stance.ankle_left[1] - stance.ankle_right[1])
    lateral = half_width - 0.5 * dims.hip_spacing
    return float(
        0.5 * (stance.ankle_left[2] + stance.ankle_right[2]) + np.sqrt(reach**2 - lateral**2)
    )


def _smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    return np.minimum(a, b) - k * np.log1p(np.exp(-np.abs(a - b) / k))


def leg_ik(
    hip: np.ndarray, ankle_target: np.ndarray, forward: np.ndarray, thigh: float, shank: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two-link leg inverse kinematics, knee bending towards ``forward``.

    Parameters
    ----------
    hip : ndarray, shape (n, 3), metres
    ankle_target : ndarray, shape (3,), metres
    forward : ndarray, shape (3,)
        Unit direction the knee points to (the foot's heading).
    thigh, shank : float, metres

    Returns
    -------
    knee, ankle : ndarray, shape (n, 3), metres
        The ankle equals the target where it is reachable; otherwise the leg is as
        long as it can be (knee at ``KNEE_MIN_FLEX``) and points at the target.
    knee_axis : ndarray, shape (n, 3)
        Unit flexion axis of the knee (``thigh × shank`` direction).
    """
    d = ankle_target[None, :] - hip
    dist = np.linalg.norm(d, axis=1)
    d_hat = d / dist[:, None]
    l_max = np.sqrt(thigh**2 + shank**2 + 2 * thigh * shank * np.cos(KNEE_MIN_FLEX))
    l_min = abs(thigh - shank) + 1e-3
    dist_c = np.clip(dist, l_min, l_max)
    cos_hip = np.clip((thigh**2 + dist_c**2 - shank**2) / (2 * thigh * dist_c), -1.0, 1.0)
    n_perp = unit(forward[None, :] - (d_hat @ forward)[:, None] * d_hat)
    knee = hip + thigh * (cos_hip[:, None] * d_hat + np.sqrt(1 - cos_hip**2)[:, None] * n_perp)
    ankle = hip + dist_c[:, None] * d_hat
    knee_axis = np.cross(n_perp, d_hat)
    return knee, ankle, knee_axis


def _leg_angles(
    r_pel: np.ndarray,
    hip: np.ndarray,
    knee: np.ndarray,
    ankle: np.ndarray,
    knee_axis: np.ndarray,
    r_foot: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """Model joint angles (flex, abd', rot', knee, a, b, c) of a leg posture (inverse of FK)."""
    t_hat = unit(knee - hip)
    s_hat = unit(ankle - knee)
    t_p = np.einsum("nji,nj->ni", r_pel, t_hat)
    flex = np.arcsin(np.clip(t_p[:, 0], -1.0, 1.0))
    abd = np.arctan2(t_p[:, 1], -t_p[:, 2])
    k_p = np.einsum("nji,nj->ni", r_pel, knee_axis)
    k_t = apply(rot_y(flex) @ rot_x(-abd), k_p)
    rot = np.arctan2(-k_t[:, 0], k_t[:, 1])
    kappa = np.arctan2(
        np.linalg.norm(np.cross(t_hat, s_hat), axis=1), np.sum(t_hat * s_hat, axis=1)
    )
    r_shank = r_pel @ rot_x(abd) @ rot_y(-flex) @ rot_z(rot) @ rot_y(kappa)
    m = np.swapaxes(r_shank, 1, 2) @ r_foot
    a = np.arctan2(m[:, 0, 2], m[:, 2, 2])
    b = -np.arcsin(np.clip(m[:, 1, 2], -1.0, 1.0))
    c = np.arctan2(m[:, 1, 0], m[:, 1, 1])
    return flex, abd, rot, kappa, a, b, c


def leg_positions(
    dims: BodyDimensions,
    side: str,
    r_pel: np.ndarray,
    hip: np.ndarray,
    stance: Stance,
    deltas: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Knee, ankle, Kinect foot point and heel of one leg.

    Parameters
    ----------
    dims : BodyDimensions
    side : {"L", "R"}
    r_pel : ndarray, shape (n, 3, 3)
        Pelvis orientation.
    hip : ndarray, shape (n, 3), metres
        Hip joint centre.
    stance : Stance
    deltas : ndarray, shape (n, 5), rad
        ``hip_flex, hip_abd, hip_rot, knee, ankle`` changes from the planted posture.

    Returns
    -------
    knee, ankle, foot, heel : ndarray, shape (n, 3), metres
    """
    s = 1.0 if side == "L" else -1.0
    r_foot_w = rot_z(stance.foot_yaw(side))
    forward = r_foot_w[:, 0]
    foot_vec = np.array([dims.foot_point_forward, 0.0, -dims.foot_point_drop])
    heel_vec = np.array([-dims.heel_back, 0.0, -0.97 * dims.ankle_height])
    knee, ankle, k_axis = leg_ik(hip, stance.ankle(side), forward, dims.thigh, dims.shank)
    if not np.any(deltas):
        return knee, ankle, ankle + r_foot_w @ foot_vec, ankle + r_foot_w @ heel_vec
    n = hip.shape[0]
    flex, abd, rot, kappa, a, b, c = _leg_angles(
        r_pel, hip, knee, ankle, k_axis, np.broadcast_to(r_foot_w, (n, 3, 3))
    )
    flex = flex + deltas[:, 0]
    abd = abd + s * deltas[:, 1]
    rot = rot + s * deltas[:, 2]
    kappa = kappa + deltas[:, 3]
    a = a + deltas[:, 4]
    r_thigh = r_pel @ rot_x(abd) @ rot_y(-flex) @ rot_z(rot)
    r_shank = r_thigh @ rot_y(kappa)
    r_foot = r_shank @ rot_y(a) @ rot_x(b) @ rot_z(c)
    knee = hip + dims.thigh * r_thigh[:, :, 2] * -1.0
    ankle = knee - dims.shank * r_shank[:, :, 2]
    return knee, ankle, ankle + apply(r_foot, foot_vec), ankle + apply(r_foot, heel_vec)


def _arm(
    dims: BodyDimensions,
    side: str,
    r_thorax: np.ndarray,
    shoulder: np.ndarray,
    ch: np.ndarray,
    out: np.ndarray,
) -> None:
    s = 1.0 if side == "L" else -1.0
    sfx = "Left" if side == "L" else "Right"
    elev = ch[:, CH[f"{side}_sh_elev"]]
    plane = ch[:, CH[f"{side}_sh_plane"]]
    axis = np.stack([s * np.sin(plane), -np.cos(plane), np.zeros_like(plane)], axis=1)
    r_up = r_thorax @ matrix_from_axis_angle(axis, elev) @ rot_z(s * ch[:, CH[f"{side}_sh_rot"]])
    r_fore = r_up @ rot_y(-ch[:, CH[f"{side}_elbow"]])
    r_hand = r_fore @ rot_y(-ch[:, CH[f"{side}_wrist"]])
    elbow = shoulder - dims.upper_arm * r_up[:, :, 2]
    wrist = elbow - dims.forearm * r_fore[:, :, 2]
    out[:, J[f"Shoulder{sfx}"]] = shoulder
    out[:, J[f"Elbow{sfx}"]] = elbow
    out[:, J[f"Wrist{sfx}"]] = wrist
    out[:, J[f"Hand{sfx}"]] = wrist - dims.hand_centre * r_hand[:, :, 2]
    out[:, J[f"HandTip{sfx}"]] = wrist - dims.hand_length * r_hand[:, :, 2]
    out[:, J[f"Thumb{sfx}"]] = wrist + apply(r_hand, [dims.thumb_forward, 0.0, -dims.thumb_along])


def _legs(
    dims: BodyDimensions,
    stance: Stance,
    ch: np.ndarray,
    pelvis: np.ndarray,
    r_pel: np.ndarray,
    out: np.ndarray,
) -> np.ndarray:
    """Write the hip, knee, ankle and foot joints of both legs into ``out`` (n, 25, 3), metres.

    Returns
    -------
    numpy.ndarray, shape (n, 2, 3)
        The left and right heel points, metres.
    """
    heels = np.empty((ch.shape[0], 2, 3))
    half_hip = 0.5 * dims.hip_spacing
    for k, (side, sfx) in enumerate((("L", "Left"), ("R", "Right"))):
        s = 1.0 if side == "L" else -1.0
        hip = pelvis + s * half_hip * r_pel[:, :, 1]
        cols = [CH[f"{side}_{d}"] for d in ("hip_flex", "hip_abd", "hip_rot", "knee", "ankle")]
        knee, ankle, foot, heel = leg_positions(dims, side, r_pel, hip, stance, ch[:, cols])
        out[:, J[f"Hip{sfx}"]] = hip
        out[:, J[f"Knee{sfx}"]] = knee
        out[:, J[f"Ankle{sfx}"]] = ankle
        out[:, J[f"Foot{sfx}"]] = foot
        heels[:, k] = heel
    return heels


def _shoulder_offset(dims: BodyDimensions, side: str, ch: np.ndarray) -> np.ndarray:
    """Shoulder joint in the thorax frame, shape (n, 3), metres (shrugged as the arm rises)."""
    n = ch.shape[0]
    s = 1.0 if side == "L" else -1.0
    elev = ch[:, CH[f"{side}_sh_elev"]]
    shrug = SHRUG_FRACTION * dims.stature * np.clip((elev - np.pi / 3) / (2 * np.pi / 3), 0, 1)
    return np.stack(
        [
            np.full(n, dims.shoulder_forward),
            np.full(n, s * 0.5 * dims.shoulder_spacing),
            shrug - dims.shoulder_drop,
        ],
        axis=1,
    )


def skeleton_positions(
    dims: BodyDimensions,
    stance: Stance,
    channels: np.ndarray,
    pelvis: np.ndarray,
    r_pel: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """All 25 Kinect joints for a given pelvis position (forward kinematics).

    Parameters
    ----------
    dims : BodyDimensions
    stance : Stance
    channels : ndarray, shape (n, N_CHANNELS)
        Joint-space channels (:mod:`pipeline.synth.channels`).
    pelvis : ndarray, shape (n, 3), metres
        Hip-centre position in W.
    r_pel : ndarray, shape (n, 3, 3), optional
        Pelvis orientation (computed from the channels when omitted).

    Returns
    -------
    positions : ndarray, shape (n, 25, 3), metres
    heels : ndarray, shape (n, 2, 3), metres
    """
    ch = channels
    n = ch.shape[0]
    if r_pel is None:
        r_pel = pelvis_rotation(ch)
    out = np.empty((n, len(KINECT_V2_JOINTS), 3))
    heels = _legs(dims, stance, ch, pelvis, r_pel, out)
    flex, lat = ch[:, CH["trunk_flex"]], ch[:, CH["trunk_lat"]]
    spine_base = pelvis + dims.spine_base_above_hips * r_pel[:, :, 2]
    r_lumbar = r_pel @ rot_y(LUMBAR_SHARE * flex) @ rot_x(-LUMBAR_SHARE * lat)
    spine_mid = spine_base + dims.lumbar * r_lumbar[:, :, 2]
    r_thorax = r_lumbar @ rot_y((1 - LUMBAR_SHARE) * flex) @ rot_x(-(1 - LUMBAR_SHARE) * lat)
    spine_shoulder = spine_mid + dims.thoracic * r_thorax[:, :, 2]
    neck = spine_shoulder + dims.neck * r_thorax[:, :, 2]
    r_head = r_thorax @ rot_y(ch[:, CH["neck_flex"]])
    out[:, J["SpineBase"]] = spine_base
    out[:, J["SpineMid"]] = spine_mid
    out[:, J["SpineShoulder"]] = spine_shoulder
    out[:, J["Neck"]] = neck
    out[:, J["Head"]] = neck + dims.head * r_head[:, :, 2]
    for side in ("L", "R"):
        shoulder = spine_shoulder + apply(r_thorax, _shoulder_offset(dims, side, ch))
        _arm(dims, side, r_thorax, shoulder, ch, out)
    return out, heels


def _reachable_height(
    z_req: np.ndarray,
    pel_xy: np.ndarray,
    offsets: dict[str, np.ndarray],
    stance: Stance,
    planted: tuple[bool, bool],
    l_max: float,
) -> np.ndarray:
    """Pelvis height, shape (n,), metres: ``z_req`` softly capped so planted legs reach.

    ``pel_xy`` (n, 2) is the pelvis position on the floor, ``offsets`` the hip offsets
    (n, 3) from it per side ("L", "R"), ``l_max`` the longest hip-to-ankle distance, m.
    """
    z = z_req
    for side, is_planted in zip("LR", planted, strict=True):
        if not is_planted:
            continue
        o = offsets[side]
        horiz = np.linalg.norm(pel_xy + o[:, :2] - stance.ankle(side)[None, :2], axis=1)
        z_max = stance.ankle(side)[2] + np.sqrt(np.maximum(l_max**2 - horiz**2, 1e-6)) - o[:, 2]
        z = _smooth_min(z, z_max, REACH_SOFTNESS_M)
    return z


def balanced_skeleton(
    dims: BodyDimensions,
    stance: Stance,
    channels: np.ndarray,
    planted: tuple[bool, bool] = (True, True),
    n_iter: int = 4,
) -> BodyState:
    """Skeleton whose pelvis is placed so the whole-body CoM is where the channels hold it.

    The pelvis height is the standing height lowered by ``pelvis_drop`` and capped so the
    planted legs reach their feet; its horizontal position is solved by fixed-point
    iteration so that the CoM projects onto the target (``com_forward`` + ``com_shift_x``
    in front of the ankles; laterally ``com_shift_y`` between the ankles).

    Parameters
    ----------
    dims : BodyDimensions
    stance : Stance
    channels : ndarray, shape (n, N_CHANNELS)
    planted : (bool, bool)
        Whether the left / right foot stays on the floor for the whole motion (only those
        legs limit the pelvis height).
    n_iter : int
        Balance iterations.

    Returns
    -------
    BodyState
    """
    ch = channels
    n = ch.shape[0]
    r_pel = pelvis_rotation(ch)
    a_l, a_r = stance.ankle_left, stance.ankle_right
    target = np.empty((n, 2))
    target[:, 0] = 0.5 * (a_l[0] + a_r[0]) + stance.com_forward + ch[:, CH["com_shift_x"]]
    target[:, 1] = 0.5 * (a_l[1] + a_r[1]) + ch[:, CH["com_shift_y"]] * 0.5 * (a_l[1] - a_r[1])
    z_req = standing_hip_height(dims, stance) - ch[:, CH["pelvis_drop"]]
    l_max = np.sqrt(
        dims.thigh**2 + dims.shank**2 + 2 * dims.thigh * dims.shank * np.cos(KNEE_MIN_FLEX)
    )
    offsets = {
        side: (1.0 if side == "L" else -1.0) * 0.5 * dims.hip_spacing * r_pel[:, :, 1]
        for side in "LR"
    }
    pel_xy = target.copy()
    pelvis = np.empty((n, 3))
    com = np.zeros((n, 3))
    for it in range(n_iter + 1):
        if it:
            pel_xy = pel_xy + (target - com[:, :2]) / 0.9
        pelvis[:, :2] = pel_xy
        pelvis[:, 2] = _reachable_height(z_req, pel_xy, offsets, stance, planted, l_max)
        positions, heels = skeleton_positions(dims, stance, ch, pelvis, r_pel)
        com = whole_body_com(positions)
    return BodyState(positions=positions, heels=heels, com=com, com_target=target)
