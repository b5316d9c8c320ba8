"""A MuJoCo model (MJCF) of NAO built from the project's own robot tables.

Nothing here reads the URDF. The body tree follows the DH chains of
:mod:`pipeline.robot.kinematics` (paper Table I): every URDF link is a MuJoCo body whose
frame is the link frame (parallel to the torso frame at the zero pose, the "frames trap"
of ``reference/nao.md`` handled by construction), placed at the DH frame origin of the
zero pose. Each hinge axis is the DH z axis of its row at the zero pose, expressed in the
link frame (e.g. LHipYawPitch ``(0, 1/√2, −1/√2)``). Masses and local CoMs come from
:class:`~pipeline.robot.model.RobotModel` (corrected Table II); inertias are solid boxes
of each link's size (:data:`LINK_BOX_M`) and mass, a stated approximation. Soles are boxes
spanning :data:`~pipeline.robot.support.SOLE_OUTLINE_OUTWARD_M`, FootHeight below the
ankle-roll axis. Servos are position actuators (kp = stiffness, kv = damping, force range
= ``NAO_V5_EFFORT_LIMITS``); L/RHipYawPitch are one motor: one actuator on the left joint
and an equality constraint that makes the right joint follow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np

from pipeline.config import PhysicsSettings
from pipeline.joints import NAO_V5_EFFORT_LIMITS
from pipeline.robot.kinematics import Chain, _walk, table_i_chains
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.support import SOLE_OUTLINE_OUTWARD_M

if TYPE_CHECKING:
    import mujoco

#: Box (x, y, z) sizes in metres used for each link's inertia (a solid box of the link's
#: mass about its CoM, axes of the link frame). Lengths follow the link lengths of
#: ``Dimensions`` where a link spans one; cross-sections are NAO's approximate shell
#: sizes. Keys are link names without the side prefix.
LINK_BOX_M: dict[str, tuple[float, float, float]] = {
    "torso": (0.08, 0.11, 0.16),
    "Neck": (0.03, 0.03, 0.06),
    "Head": (0.10, 0.10, 0.10),
    "Shoulder": (0.04, 0.04, 0.04),
    "Bicep": (0.105, 0.05, 0.04),
    "Elbow": (0.06, 0.02, 0.02),
    "ForeArm": (0.056, 0.05, 0.04),
    "wrist": (0.09, 0.05, 0.05),
    "Pelvis": (0.06, 0.03, 0.04),
    "Hip": (0.02, 0.06, 0.04),
    "Thigh": (0.07, 0.07, 0.100),
    "Tibia": (0.06, 0.06, 0.103),
    "AnklePitch": (0.06, 0.02, 0.05),
    "ankle": (0.164, 0.088, 0.04),
}

#: Sole box thickness, metres (its bottom face is the sole plane).
SOLE_THICKNESS_M = 0.01
FOOT_GEOMS = ("l_sole", "r_sole")


def _box_key(link: str) -> str:
    if link in ("torso", "Neck", "Head"):
        return link
    return link[2:] if link[:2] in ("l_", "r_") else link[1:]


def box_inertia(mass_kg: float, size_m: tuple[float, float, float]) -> np.ndarray:
    """Principal inertia (Ixx, Iyy, Izz), kg·m², of a solid box of ``size_m`` (x, y, z)."""
    x, y, z = size_m
    return mass_kg / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])


def _fmt(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def chain_geometry(
    model: RobotModel,
) -> list[tuple[Chain, list[tuple[str, str, np.ndarray, np.ndarray]]]]:
    """Per chain: (joint, link, zero-pose origin in the torso frame (3,), hinge axis (3,)).

    The hinge axis is the DH z axis of the row at the zero pose; link frames are parallel
    to the torso frame there, so it is also the axis in the link frame.
    """
    q0 = np.zeros((1, 24))
    out = []
    for chain in table_i_chains(model):
        rows = [
            (row.joint, row.link, p[:, 0].copy(), R[:, 2, 0].copy())
            for row, R, p in _walk(q0, chain)
        ]
        out.append((chain, rows))
    return out


def _inertial(model: RobotModel, link: str) -> str:
    spec = model.link(link)
    inertia = box_inertia(spec.mass_kg, LINK_BOX_M[_box_key(link)])
    return f'<inertial pos="{_fmt(spec.com_m)}" mass="{spec.mass_kg:.9g}" diaginertia="{_fmt(inertia)}"/>'


def _sole_xml(link: str, foot_height: float, scale: float = 1.0) -> str:
    """Return the MJCF of the sole box geom, a sole site (the sole frame) and the foot's floor-contact geom."""
    side = link[0]
    outline = SOLE_OUTLINE_OUTWARD_M * ([1.0, 1.0] if side == "l" else [1.0, -1.0])
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    centre = np.array(
        [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, -foot_height + SOLE_THICKNESS_M / 2]
    )
    half = np.array(
        [scale * (hi[0] - lo[0]) / 2, scale * (hi[1] - lo[1]) / 2, SOLE_THICKNESS_M / 2]
    )
    return (
        f'<geom name="{side}_sole" class="sole" type="box" pos="{_fmt(centre)}" size="{_fmt(half)}"/>'
        f'<site name="{side}_sole" pos="0 0 {-foot_height:.9g}" size="0.005"/>'
    )


def _chain_xml(
    model: RobotModel, rows: list[tuple[str, str, np.ndarray, np.ndarray]], sole_scale: float = 1.0
) -> str:
    """Nested bodies of one chain (the torso is the parent of its first body)."""
    opened, parent = [], np.zeros(3)
    for joint, link, origin, axis in rows:
        lo, hi = model.limits[joint]
        extra = (
            _sole_xml(link, model.dims.foot_height, sole_scale)
            if link in ("l_ankle", "r_ankle")
            else ""
        )
        opened.append(
            f'<body name={quoteattr(link)} pos="{_fmt(origin - parent)}">'
            f"{_inertial(model, link)}"
            f'<joint name="{joint}" axis="{_fmt(np.round(axis, 12))}" range="{lo:.9g} {hi:.9g}"/>'
            f"{extra}"
        )
        parent = origin
    return "".join(opened) + "</body>" * len(opened)


def _actuators_xml(model: RobotModel, stiffness: float, damping: float) -> str:
    out = []
    for joint, (lo, hi) in model.limits.items():
        if joint == "RHipYawPitch":  # one motor with LHipYawPitch (equality below)
            continue
        tau = NAO_V5_EFFORT_LIMITS[joint]
        out.append(
            f'<position name="{joint}" joint="{joint}" kp="{stiffness:.9g}" kv="{damping:.9g}" '
            f'ctrlrange="{lo:.9g} {hi:.9g}" forcerange="{-tau:.9g} {tau:.9g}"/>'
        )
    return "".join(out)


def _sensors_xml() -> str:
    """Sensors read by the playback metrics (their order is :data:`SENSOR_LAYOUT`)."""
    parts = [
        '<framepos name="torso_pos" objtype="xbody" objname="torso"/>',
        '<framequat name="torso_quat" objtype="xbody" objname="torso"/>',
        '<subtreecom name="com" body="torso"/>',
    ]
    for s in ("l", "r"):
        parts.append(f'<framepos name="{s}_sole_pos" objtype="site" objname="{s}_sole"/>')
        parts.append(
            f'<contact name="{s}_contact" geom1="{s}_sole" geom2="floor" num="1" '
            'data="force pos" reduce="netforce"/>'
        )
    return "".join(parts)


#: (sensor name, width) in the order of the sensordata vector.
SENSOR_LAYOUT: tuple[tuple[str, int], ...] = (
    ("torso_pos", 3), ("torso_quat", 4), ("com", 3),
    ("l_sole_pos", 3), ("l_contact", 6), ("r_sole_pos", 3), ("r_contact", 6),
)  # fmt: skip


def build_nao_mjcf(
    model: RobotModel | None = None,
    stiffness_nm_per_rad: float = 50.0,
    params: PhysicsSettings | None = None,
    *,
    friction: float | None = None,
    damping_nms_per_rad: float | None = None,
    sole_scale: float = 1.0,
) -> str:
    """MJCF XML of NAO on a flat floor, from the project's robot tables.

    Parameters
    ----------
    model : RobotModel, optional
        Masses, local CoMs, link lengths and joint limits (default V5).
    stiffness_nm_per_rad : float
        Servo stiffness (position actuator kp) of every joint, N·m/rad.
    params : PhysicsSettings, optional
        Time step, damping, armature, friction (defaults: the ``[physics]`` section's).
    friction, damping_nms_per_rad : float, optional
        Override ``params.friction`` / ``params.servo_damping_nms_per_rad``.
    sole_scale : float
        Scale of the sole boxes' length and width about their centres (1 = nao.md's outline).

    Returns
    -------
    str
        A complete MJCF document: free-floating ``torso`` with 24 hinge joints named
        after ``NAO_JOINTS``, 23 position actuators (one for the HipYawPitch motor), sole
        boxes ``l_sole`` / ``r_sole``, a ``floor`` plane and the sensors of
        :data:`SENSOR_LAYOUT`.
    """
    resolved = _model_parameters(params, friction, damping_nms_per_rad)
    return _mjcf(model or robot_model(), stiffness_nm_per_rad, resolved, sole_scale)


@dataclass(frozen=True)
class _MjcfParameters:
    """What of the ``[physics]`` section the MJCF depends on, resolved (hashable: a cache key)."""

    timestep_s: float
    armature_kgm2: float
    frictionloss_nm: float
    friction: float
    damping_nms_per_rad: float


def _model_parameters(
    params: PhysicsSettings | None, friction: float | None, damping_nms_per_rad: float | None
) -> _MjcfParameters:
    """Resolve the MJCF's parameters: ``params`` (default section) with the variant's overrides."""
    p = params if params is not None else PhysicsSettings()
    return _MjcfParameters(
        timestep_s=p.timestep_s,
        armature_kgm2=p.armature_kgm2,
        frictionloss_nm=p.frictionloss_nm,
        friction=p.friction if friction is None else friction,
        damping_nms_per_rad=(
            p.servo_damping_nms_per_rad if damping_nms_per_rad is None else damping_nms_per_rad
        ),
    )


def _mjcf(model: RobotModel, stiffness_nm_per_rad: float, p: _MjcfParameters, sole_scale: float) -> str:
    """Return the MJCF document of :func:`build_nao_mjcf` from its resolved parameters."""
    mu = p.friction
    chains = "".join(_chain_xml(model, rows, sole_scale) for _, rows in chain_geometry(model))
    return (
        '<mujoco model="nao_v5_from_tables">'
        '<compiler angle="radian" autolimits="true" boundmass="1e-6" boundinertia="1e-9"/>'
        f'<option timestep="{p.timestep_s:.9g}" integrator="implicitfast" cone="elliptic"/>'
        "<default>"
        f'<joint armature="{p.armature_kgm2:.9g}" frictionloss="{p.frictionloss_nm:.9g}" damping="0"/>'
        '<geom contype="0" conaffinity="0"/>'
        f'<default class="sole"><geom contype="1" conaffinity="1" condim="3" friction="{mu:.9g} 0.005 0.0001" rgba="0.2 0.2 0.8 1"/></default>'
        "</default>"
        "<worldbody>"
        f'<geom name="floor" type="plane" size="5 5 0.1" contype="1" conaffinity="1" condim="3" friction="{mu:.9g} 0.005 0.0001"/>'
        '<body name="torso" pos="0 0 0.35">'
        '<freejoint name="root"/>'
        f"{_inertial(model, 'torso')}"
        f"{chains}"
        "</body>"
        "</worldbody>"
        '<equality><joint name="hip_yaw_pitch_motor" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0"/></equality>'
        f"<actuator>{_actuators_xml(model, stiffness_nm_per_rad, p.damping_nms_per_rad)}</actuator>"
        f"<sensor>{_sensors_xml()}</sensor>"
        "</mujoco>"
    )


def compiled_model(
    stiffness_nm_per_rad: float,
    params: PhysicsSettings,
    friction: float | None = None,
    damping_nms_per_rad: float | None = None,
    version: str = "V5",
    sole_scale: float = 1.0,
) -> mujoco.MjModel:
    """Compile the NAO ``mujoco.MjModel`` (cached per stiffness / model parameters / variant).

    The cache key is what the MJCF depends on: the stiffness, the resolved time step,
    armature, friction loss, friction and damping, the robot version and the sole scale.
    """
    resolved = _model_parameters(params, friction, damping_nms_per_rad)
    return _compiled(stiffness_nm_per_rad, resolved, version, sole_scale)


@lru_cache(maxsize=16)
def _compiled(
    stiffness_nm_per_rad: float, resolved: _MjcfParameters, version: str, sole_scale: float
) -> mujoco.MjModel:
    import mujoco

    xml = _mjcf(robot_model(version), stiffness_nm_per_rad, resolved, sole_scale)
    return mujoco.MjModel.from_xml_string(xml)


def joint_qpos_index(mj_model: mujoco.MjModel) -> dict[str, int]:
    """NAO joint name → its index in ``qpos`` (the free joint takes 0–6)."""
    import mujoco

    out = {}
    for j in range(mj_model.njnt):
        name = mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, j)
        if name and name != "root":
            out[name] = int(mj_model.jnt_qposadr[j])
    return out


def tilt_deg_from_quat(quat: np.ndarray) -> np.ndarray:
    """Angle between a body's z axis and world up, degrees, for quaternions (n, 4) wxyz."""
    w, x, y, z = np.moveaxis(np.asarray(quat, dtype=np.float64), -1, 0)
    zz = 1.0 - 2.0 * (x * x + y * y)
    return np.degrees(np.arccos(np.clip(zz, -1.0, 1.0)))


__all__ = [
    "FOOT_GEOMS",
    "LINK_BOX_M",
    "SENSOR_LAYOUT",
    "box_inertia",
    "build_nao_mjcf",
    "chain_geometry",
    "compiled_model",
    "joint_qpos_index",
    "math",
    "tilt_deg_from_quat",
]
