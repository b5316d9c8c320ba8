"""Forward kinematics of NAO by the DH chains of the paper's Table I, vectorised over frames.

Convention (``reference/nao.md``; Kofinas et al.): modified (Craig) DH,
``T(a, α, d, θ) = RotX(α) · TransX(a) · RotZ(θ) · TransZ(d)``, the paper's matrix T. Each
chain starts with the translation ``A(dx, dy, dz)`` of Table I from the torso frame:

* head: A(0, 0, NeckOffsetZ); HeadYaw (0, 0, 0, θ); HeadPitch (0, −π/2, 0, θ − π/2);
* arms: A(0, ±ShoulderOffsetY, ShoulderOffsetZ); ShoulderPitch (0, −π/2, 0, θ);
  ShoulderRoll (0, π/2, 0, θ + π/2); ElbowYaw (±ElbowOffsetY, π/2, UpperArmLength, θ);
  ElbowRoll (0, −π/2, 0, θ); WristYaw (0, π/2, LowerArmLength, θ) (left +, right −);
* legs: A(0, ±HipOffsetY, −HipOffsetZ); HipYawPitch (0, −3π/4 | −π/4, 0, θ − π/2);
  HipRoll (0, −π/2, 0, θ + π/4 | θ − π/4); HipPitch (0, π/2, 0, θ);
  KneePitch (−ThighLength, 0, 0, θ); AnklePitch (−TibiaLength, 0, 0, θ);
  AnkleRoll (0, −π/2, 0, θ) (left | right).

**Frames trap** (``nao.md``): a DH frame sits at the same point as the URDF link frame
of the body that joint moves, but is rotated relative to it, and Table II's local CoMs
are given in the URDF link frames. Equation (1) of the paper is silent on this. Here each
link frame is ``T_DH · R_fix`` with the fixed rotation ``R_fix = R_DH(q = 0)ᵀ``: the URDF
link frames are all parallel to the torso frame at the zero pose (every URDF joint has
``rpy = 0``). The sole is ``FootHeight`` below the ankle-roll axis along the foot link's z;
the hand tip is ``(HandOffsetX, 0, −HandOffsetZ)`` in the wrist link frame.

All functions take angles as described in :mod:`pipeline.robot.angles` and return
arrays with a leading frame axis, metres and radians, in the torso frame (x forward,
y left, z up).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pipeline.robot.angles import AnglesLike, J, joint_matrix
from pipeline.robot.model import Dimensions, RobotModel, robot_model

PI = math.pi


@dataclass(frozen=True)
class DHRow:
    """One row of Table I: the joint, its DH parameters and the link it moves.

    Attributes
    ----------
    joint : str
        NAO joint name; θ = angle(joint) + theta_offset.
    a, alpha, d, theta_offset : float
        Metres, radians, metres, radians.
    link : str
        URDF name of the link this joint moves.
    """

    joint: str
    a: float
    alpha: float
    d: float
    theta_offset: float
    link: str


@dataclass(frozen=True)
class Chain:
    """A kinematic chain from the torso: base translation (m) and DH rows."""

    name: str
    base: tuple[float, float, float]
    rows: tuple[DHRow, ...]


def table_i_chains(model: RobotModel) -> tuple[Chain, ...]:
    """Return the five chains of Table I (head, right arm, left arm, right leg, left leg).

    Parameters
    ----------
    model : RobotModel
        Supplies the link lengths (metres).

    Returns
    -------
    tuple of Chain, length 5
    """
    return _chains(model.dims)


@lru_cache(maxsize=8)
def _chains(d: Dimensions) -> tuple[Chain, ...]:
    head = Chain("head", (0.0, 0.0, d.neck_offset_z), (
        DHRow("HeadYaw", 0.0, 0.0, 0.0, 0.0, "Neck"),
        DHRow("HeadPitch", 0.0, -PI / 2, 0.0, -PI / 2, "Head"),
    ))  # fmt: skip

    def arm(side: str, sign: float) -> Chain:
        s = side
        return Chain(f"{'right' if s == 'R' else 'left'}_arm", (0.0, sign * d.shoulder_offset_y, d.shoulder_offset_z), (
            DHRow(f"{s}ShoulderPitch", 0.0, -PI / 2, 0.0, 0.0, f"{s}Shoulder"),
            DHRow(f"{s}ShoulderRoll", 0.0, PI / 2, 0.0, PI / 2, f"{s}Bicep"),
            DHRow(f"{s}ElbowYaw", sign * d.elbow_offset_y, PI / 2, d.upper_arm_length, 0.0, f"{s}Elbow"),
            DHRow(f"{s}ElbowRoll", 0.0, -PI / 2, 0.0, 0.0, f"{s}ForeArm"),
            DHRow(f"{s}WristYaw", 0.0, PI / 2, d.lower_arm_length, 0.0, f"{s.lower()}_wrist"),
        ))  # fmt: skip

    def leg(side: str, sign: float) -> Chain:
        s = side
        left = s == "L"
        return Chain(f"{'left' if left else 'right'}_leg", (0.0, sign * d.hip_offset_y, -d.hip_offset_z), (
            DHRow(f"{s}HipYawPitch", 0.0, -3 * PI / 4 if left else -PI / 4, 0.0, -PI / 2, f"{s}Pelvis"),
            DHRow(f"{s}HipRoll", 0.0, -PI / 2, 0.0, PI / 4 if left else -PI / 4, f"{s}Hip"),
            DHRow(f"{s}HipPitch", 0.0, PI / 2, 0.0, 0.0, f"{s}Thigh"),
            DHRow(f"{s}KneePitch", -d.thigh_length, 0.0, 0.0, 0.0, f"{s}Tibia"),
            DHRow(f"{s}AnklePitch", -d.tibia_length, 0.0, 0.0, 0.0, f"{s}AnklePitch"),
            DHRow(f"{s}AnkleRoll", 0.0, -PI / 2, 0.0, 0.0, f"{s.lower()}_ankle"),
        ))  # fmt: skip

    return (head, arm("R", -1.0), arm("L", 1.0), leg("R", -1.0), leg("L", 1.0))


def dh_transform(a: float, alpha: float, d: float, theta: np.ndarray) -> np.ndarray:
    """Return the paper's DH matrix T(a, α, d, θ), shape (n, 4, 4), for angles θ of shape (n,).

    Parameters
    ----------
    a, d : float, metres
        Link length and offset.
    alpha : float, radians
        Link twist.
    theta : ndarray, shape (n,), radians
        Joint angles (a scalar is treated as shape (1,)).

    Returns
    -------
    ndarray, shape (n, 4, 4)
    """
    theta = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 3] = ct, -st, a
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = st * ca, ct * ca, -sa, -d * sa
    T[..., 2, 0], T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = st * sa, ct * sa, ca, d * ca
    T[..., 3, 3] = 1.0
    return T


def _walk(q: np.ndarray, chain: Chain) -> Iterator[tuple[DHRow, np.ndarray, np.ndarray]]:
    """Yield (row, R_DH, p) along ``chain`` for angles q (n, 24).

    Component-major layout for speed: ``R`` has shape (3, 3, n) (``R[:, j]`` is the j-th
    axis of the frame, shape (3, n)) and ``p`` shape (3, n). Each row composes
    ``TransX(a)`` (``p += a·x``), ``RotX(α)`` and ``RotZ(θ)`` (two-column updates) and
    ``TransZ(d)`` (``p += d·z``), i.e. the paper's T(a, α, d, θ).
    """
    n = q.shape[0]
    R = np.zeros((3, 3, n))
    R[0, 0] = R[1, 1] = R[2, 2] = 1.0
    p = np.repeat(np.asarray(chain.base, dtype=np.float64)[:, None], n, axis=1)
    for row in chain.rows:
        x, y, z = R[:, 0], R[:, 1], R[:, 2]
        if row.a:
            p = p + row.a * x
        if row.alpha:
            ca, sa = math.cos(row.alpha), math.sin(row.alpha)
            y, z = ca * y + sa * z, ca * z - sa * y
        theta = q[:, J[row.joint]] + row.theta_offset
        c, s = np.cos(theta), np.sin(theta)
        R = np.stack((c * x + s * y, c * y - s * x, z), axis=1)
        if row.d:
            p = p + row.d * R[:, 2]
        yield row, R, p


def _fixed_rotations(model: RobotModel) -> dict[str, np.ndarray]:
    """``R_fix`` per link: DH frame → URDF link frame (``R_DH(0)ᵀ``), shape (3, 3) each."""
    return _fixed_rotations_for(model.dims)


@lru_cache(maxsize=8)
def _fixed_rotations_for(dims: Dimensions) -> dict[str, np.ndarray]:
    q0 = np.zeros((1, len(J)))
    fix = {"torso": np.eye(3)}
    for chain in _chains(dims):
        for row, R, _ in _walk(q0, chain):
            fix[row.link] = R[:, :, 0].T.copy()
    return fix


def link_rotations_fixed(model: RobotModel) -> dict[str, np.ndarray]:
    """Return the fixed rotation DH frame → URDF link frame of every link.

    Parameters
    ----------
    model : RobotModel

    Returns
    -------
    dict of str to ndarray, shape (3, 3)
        Keyed by URDF link name; copies, safe to modify.
    """
    return {k: v.copy() for k, v in _fixed_rotations(model).items()}


def _link_frame(R: np.ndarray, fix: np.ndarray) -> np.ndarray:
    """URDF link axes ``R_DH · R_fix`` in the (3, 3, n) layout."""
    return np.einsum("ikn,kj->ijn", R, fix)


def _homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def link_transforms(angles: AnglesLike, model: RobotModel | None = None) -> dict[str, np.ndarray]:
    """Every link frame, both soles and both hand tips in the torso frame.

    Parameters
    ----------
    angles : DataFrame, mapping or array
        NAO joint angles, radians, n frames (see :mod:`pipeline.robot.angles`).
    model : RobotModel, optional
        Default: V5.

    Returns
    -------
    dict str -> ndarray, shape (n, 4, 4)
        Homogeneous transforms (metres) of the URDF link frames (``torso``, ``Neck``,
        ``Head``, ``LShoulder`` … ``l_ankle``, ``r_ankle``), plus ``l_sole``, ``r_sole``
        (FootHeight below the ankle, axes of the foot link) and ``l_hand``, ``r_hand``
        (hand tip, axes of the wrist link).
    """
    model = model or robot_model()
    q = joint_matrix(angles)
    n = len(q)
    fix = _fixed_rotations(model)
    out = {"torso": _homogeneous(np.broadcast_to(np.eye(3), (n, 3, 3)), np.zeros((n, 3)))}
    d = model.dims
    for chain in table_i_chains(model):
        for row, R, p in _walk(q, chain):
            Rl = _link_frame(R, fix[row.link])
            out[row.link] = _homogeneous(Rl.transpose(2, 0, 1), p.T)
            if row.link in ("l_ankle", "r_ankle"):
                sole = p - d.foot_height * Rl[:, 2]
                out[f"{row.link[0]}_sole"] = _homogeneous(Rl.transpose(2, 0, 1), sole.T)
            if row.link in ("l_wrist", "r_wrist"):
                tip = p + d.hand_offset_x * Rl[:, 0] - d.hand_offset_z * Rl[:, 2]
                out[f"{row.link[0]}_hand"] = _homogeneous(Rl.transpose(2, 0, 1), tip.T)
    return out


def sole_transforms_matrix(q: np.ndarray, model: RobotModel, chunk: int = 16384) -> np.ndarray:
    """Left and right sole frames for an angle matrix, shape (n, 2, 4, 4) (0 = left, 1 = right).

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians (``NAO_JOINTS`` order)
    model : RobotModel
    chunk : int
        Frames per chunk (keeps the working set in cache).
    """
    n = len(q)
    fix = _fixed_rotations(model)
    out = np.zeros((n, 2, 4, 4))
    out[:, :, 3, 3] = 1.0
    legs = table_i_chains(model)[3:]
    for start in range(0, n, chunk):
        sl = slice(start, start + chunk)
        for chain in legs:
            side = 0 if chain.name == "left_leg" else 1
            *_, (row, R, p) = _walk(q[sl], chain)
            Rl = _link_frame(R, fix[row.link])
            out[sl, side, :3, :3] = Rl.transpose(2, 0, 1)
            out[sl, side, :3, 3] = (p - model.dims.foot_height * Rl[:, 2]).T
    return out


def sole_transforms(angles: AnglesLike, model: RobotModel | None = None) -> np.ndarray:
    """Left and right sole frames in the torso frame, shape (n, 2, 4, 4), metres.

    Index 0 is the left sole (URDF ``l_sole``), 1 the right (``r_sole``).
    """
    return sole_transforms_matrix(joint_matrix(angles), model or robot_model())


def com_matrix(q: np.ndarray, model: RobotModel, chunk: int = 8192) -> np.ndarray:
    """Whole-body CoM for an angle matrix, shape (n, 3), metres, torso frame.

    Equation (1) with the frames trap handled: ``(1/M) Σ_i m_i · T_i · (R_fix,i · c_i)``
    over the 25 links, ``T_i`` the product of the chain's base translation and DH rows up
    to link i (eq. 2). Evaluated per chain from its last link back to its base, a Horner
    scheme over the rigid transforms: with ``U_i`` the mass-weighted sum of the CoMs of
    links i…K in frame i, ``U_i = m_i c'_i + R_i+1 · U_i+1 + M_i+1 · t_i+1`` (``M_i+1`` the
    mass of links i+1…K). It carries one 3-vector per frame through each row instead of
    a full frame, and equals the sum over the forward-kinematics link CoMs.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians (``NAO_JOINTS`` order)
    model : RobotModel
    chunk : int
        Frames per chunk (bounded memory, cache-friendly).
    """
    n = len(q)
    torso, chains = _com_plan(model)
    out = np.empty((n, 3))
    for start in range(0, n, chunk):
        qc = q[start : start + chunk]
        m = len(qc)
        acc = np.repeat(torso[:, None], m, axis=1)
        for base, mass, rows in chains:
            sx, sy, sz = np.zeros(m), np.zeros(m), np.zeros(m)
            for col, theta0, a, ca, sa, d, m_here, w in reversed(rows):
                # add this link's m·c', then map links i…K from frame i to frame i−1
                sx += w[0]
                sy += w[1]
                sz += w[2] + m_here * d
                theta = qc[:, col] + theta0
                c, s = np.cos(theta), np.sin(theta)
                sx, sy = c * sx - s * sy, s * sx + c * sy
                if a:
                    sx += m_here * a
                if sa:
                    sy, sz = ca * sy - sa * sz, sa * sy + ca * sz
            acc[0] += sx + mass * base[0]
            acc[1] += sy + mass * base[1]
            acc[2] += sz + mass * base[2]
        out[start : start + chunk] = (acc / model.total_mass).T
    return out


def _com_plan(model: RobotModel) -> tuple[np.ndarray, tuple]:
    """Return the torso term ``m·c`` (3,) and, per chain, (base, chain mass, rows).

    Each row holds the joint column, θ offset, a, cos α, sin α, d, the mass of its link
    and all links after it, and its link's weighted CoM ``m·R_fix·c`` in the DH frame (3,).
    """
    fix = _fixed_rotations(model)
    links = {link.name: link for link in model.links}
    chains = []
    for chain in table_i_chains(model):
        own = [links[row.link].mass_kg for row in chain.rows]
        rows = tuple(
            (J[row.joint], row.theta_offset, row.a, math.cos(row.alpha), math.sin(row.alpha), row.d,
             float(sum(own[i:])), own[i] * (fix[row.link] @ np.asarray(links[row.link].com_m)))
            for i, row in enumerate(chain.rows)
        )  # fmt: skip
        chains.append((chain.base, float(sum(own)), rows))
    torso = links["torso"]
    return torso.mass_kg * np.asarray(torso.com_m), tuple(chains)
