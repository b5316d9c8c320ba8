"""The NAO H25 robot as data: link lengths, masses, local centres of mass and joint limits.

Values from ``reference/nao.md`` (Aldebaran H25 documentation, the ros-naoqi V5.0 URDF,
B-Human configuration files). The paper's Table II is kept verbatim in
:data:`PAPER_TABLE_II` for the record; the model uses it with three corrections:

* Right Hand CoM x: printed ``0.3434`` m, a typo for ``0.03434`` m (the URDF, B-Human
  and the Left Hand entry of the same table agree on 0.03434);
* Left ForeArm mass: printed ``0.7761`` kg, a typo for ``0.07761`` kg (URDF, B-Human,
  and the Right ForeArm entry);
* Torso mass: printed ``1.0496`` kg, rounded from ``1.04956`` kg (URDF).

As printed, Table II sums to 6.00388 kg instead of the paper's stated 5.305350006 kg;
corrected, it sums to exactly 5.30535 kg. V4 differs in five masses (total 5.19535 kg);
its local CoM positions, dimensions and joint limits are taken to be V5's.

Local CoM positions are given in the URDF link frames, whose axes are parallel to the
torso frame's at the zero pose (x forward, y left, z up). See
:mod:`pipeline.robot.kinematics` for the DH frames and the fixed rotation between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from pipeline.errors import ConfigError
from pipeline.joints import NAO_V5_LIMITS
from pipeline.options import RobotVersion, options_of  # RobotVersion: re-exported


@dataclass(frozen=True)
class Dimensions:
    """NAO H25 link lengths in metres (``reference/nao.md``, "Link lengths")."""

    neck_offset_z: float = 0.1265
    shoulder_offset_y: float = 0.098
    shoulder_offset_z: float = 0.100
    elbow_offset_y: float = 0.015
    upper_arm_length: float = 0.105
    lower_arm_length: float = 0.05595
    hand_offset_x: float = 0.05775
    hand_offset_z: float = 0.01231
    hip_offset_y: float = 0.050
    hip_offset_z: float = 0.085
    thigh_length: float = 0.100
    tibia_length: float = 0.1029
    #: Ankle-roll axis to sole. H25 V5 documentation: 45.19 mm; V3.2 and the URDF: 45.11 mm.
    #: It shifts the sole frames along their z axis only, so it never changes a CoM ground
    #: projection or a stability margin.
    foot_height: float = 0.04519


@dataclass(frozen=True)
class Link:
    """One rigid body of the mass model.

    Attributes
    ----------
    name : str
        The URDF link name (``LThigh``).
    label : str
        The paper's Table II name (``Left Thigh``).
    joint : str or None
        The NAO joint that moves this link (None for the torso).
    mass_kg : float
        Mass, kilograms.
    com_m : tuple of float, shape (3,)
        Local CoM in the URDF link frame, metres.
    """

    name: str
    label: str
    joint: str | None
    mass_kg: float
    com_m: tuple[float, float, float]


#: The paper's Table II exactly as printed (label, mass kg, x m, y m, z m), rows 1-25.
PAPER_TABLE_II: tuple[tuple[str, float, float, float, float], ...] = (
    ("Torso", 1.0496, -0.00413, 0.0, 0.04342),
    ("Neck", 0.07842, -1e-05, 0.0, -0.02742),
    ("Head", 0.60533, -0.00112, 0.0, 0.05258),
    ("Right Shoulder", 0.09304, -0.00165, 0.02663, 0.00014),
    ("Right Biceps", 0.15777, 0.02455, -0.00563, 0.0033),
    ("Right Elbow", 0.06483, -0.02744, 0.0, -0.00014),
    ("Right ForeArm", 0.07761, 0.02556, -0.00281, 0.00076),
    ("Right Hand", 0.18533, 0.3434, 0.00088, 0.00308),
    ("Left Shoulder", 0.09304, -0.00165, -0.02663, 0.00014),
    ("Left Biceps", 0.15777, 0.02455, 0.00563, 0.0033),
    ("Left Elbow", 0.06483, -0.02744, 0.0, -0.00014),
    ("Left ForeArm", 0.7761, 0.02556, 0.00281, 0.00076),
    ("Left Hand", 0.18533, 0.03434, -0.00088, 0.00308),
    ("Right Pelvis", 0.06981, -0.00781, 0.01114, 0.02661),
    ("Right Hip", 0.14053, -0.01549, -0.00029, -0.00515),
    ("Right Thigh", 0.38968, 0.00138, -0.00221, -0.05373),
    ("Right Tibia", 0.30142, 0.00453, -0.00225, -0.04936),
    ("Right Ankle", 0.13416, 0.00045, -0.00029, 0.00685),
    ("Right Foot", 0.17184, 0.02542, -0.0033, -0.03239),
    ("Left Pelvis", 0.06981, -0.00781, -0.01114, 0.02661),
    ("Left Hip", 0.14053, -0.01549, 0.00029, -0.00515),
    ("Left Thigh", 0.38968, 0.00138, 0.00221, -0.05373),
    ("Left Tibia", 0.30142, 0.00453, 0.00225, -0.04936),
    ("Left Ankle", 0.13416, 0.00045, 0.00029, 0.00685),
    ("Left Foot", 0.17184, 0.02542, 0.0033, -0.03239),
)

#: The corrections applied to :data:`PAPER_TABLE_II`: (label, field, printed, corrected, why).
TABLE_II_CORRECTIONS: tuple[tuple[str, str, float, float, str], ...] = (
    ("Right Hand", "x", 0.3434, 0.03434, "typo (URDF, B-Human, Left Hand: 0.03434 m)"),
    ("Left ForeArm", "mass", 0.7761, 0.07761, "typo (URDF, B-Human, Right ForeArm: 0.07761 kg)"),
    ("Torso", "mass", 1.0496, 1.04956, "rounding (URDF: 1.04956 kg)"),
)

#: Table II row → (URDF link name, NAO joint moving it), same order as Table II.
_LINK_OF_ROW: tuple[tuple[str, str | None], ...] = (
    ("torso", None),
    ("Neck", "HeadYaw"),
    ("Head", "HeadPitch"),
    ("RShoulder", "RShoulderPitch"),
    ("RBicep", "RShoulderRoll"),
    ("RElbow", "RElbowYaw"),
    ("RForeArm", "RElbowRoll"),
    ("r_wrist", "RWristYaw"),
    ("LShoulder", "LShoulderPitch"),
    ("LBicep", "LShoulderRoll"),
    ("LElbow", "LElbowYaw"),
    ("LForeArm", "LElbowRoll"),
    ("l_wrist", "LWristYaw"),
    ("RPelvis", "RHipYawPitch"),
    ("RHip", "RHipRoll"),
    ("RThigh", "RHipPitch"),
    ("RTibia", "RKneePitch"),
    ("RAnklePitch", "RAnklePitch"),
    ("r_ankle", "RAnkleRoll"),
    ("LPelvis", "LHipYawPitch"),
    ("LHip", "LHipRoll"),
    ("LThigh", "LHipPitch"),
    ("LTibia", "LKneePitch"),
    ("LAnklePitch", "LAnklePitch"),
    ("l_ankle", "LAnkleRoll"),
)

#: V4 masses that differ from V5 (kg), by Table II label stem (both sides).
V4_MASSES: dict[str, float] = {
    "Neck": 0.06442,
    "Shoulder": 0.07504,
    "Hip": 0.13053,
    "Tibia": 0.29142,
    "Foot": 0.16184,
}

#: NAOqi anti-collision table for the LEFT ankle: (AnklePitch, roll min, roll max), degrees;
#: interpolated linearly, clamped at the ends. The right ankle mirrors the roll values
#: (``reference/nao.md``: assumed, unverified).
LEFT_ANKLE_ROLL_TABLE_DEG: tuple[tuple[float, float, float], ...] = (
    (-68.15, -2.86, 4.30),
    (-48.13, -10.31, 9.74),
    (-40.11, -22.80, 12.61),
    (-25.78, -22.80, 44.06),
    (5.73, -22.80, 44.06),
    (20.05, -22.80, 31.54),
    (52.87, 0.0, 2.86),
)


def _corrected_table() -> tuple[tuple[str, float, float, float, float], ...]:
    rows = {r[0]: list(r) for r in PAPER_TABLE_II}
    for label, fld, printed, fixed, _ in TABLE_II_CORRECTIONS:
        col = {"mass": 1, "x": 2, "y": 3, "z": 4}[fld]
        assert rows[label][col] == printed
        rows[label][col] = fixed
    return tuple((r[0], r[1], r[2], r[3], r[4]) for r in rows.values())


def _links(version: str) -> tuple[Link, ...]:
    out = []
    for (label, mass, x, y, z), (name, joint) in zip(_corrected_table(), _LINK_OF_ROW, strict=True):
        if version == "V4":
            stem = label.split(" ", 1)[-1]
            mass = V4_MASSES.get(stem, mass)
        out.append(Link(name=name, label=label, joint=joint, mass_kg=mass, com_m=(x, y, z)))
    return tuple(out)


@dataclass(frozen=True)
class RobotModel:
    """Everything the kinematics, CoM and balance code needs about one NAO version.

    Attributes
    ----------
    version : {"V5", "V4"}
    dims : Dimensions
        Link lengths, metres.
    links : tuple of Link
        The 25 rigid bodies of Table II, in its order (masses kg, local CoM m).
    limits : mapping str -> (float, float)
        Joint limits in radians (V5, ``pipeline.joints.NAO_V5_LIMITS``; V4 uses the same).
    ankle_roll_table_deg : tuple
        The pitch-dependent ankle-roll limit (:data:`LEFT_ANKLE_ROLL_TABLE_DEG`).
    """

    version: str
    dims: Dimensions
    links: tuple[Link, ...]
    limits: MappingProxyType
    ankle_roll_table_deg: tuple[tuple[float, float, float], ...] = LEFT_ANKLE_ROLL_TABLE_DEG

    @property
    def total_mass(self) -> float:
        """Whole-body mass, kilograms."""
        return float(math.fsum(link.mass_kg for link in self.links))

    @property
    def masses(self) -> np.ndarray:
        """Link masses, shape (25,), kilograms (Table II order)."""
        return np.array([link.mass_kg for link in self.links])

    def link(self, name: str) -> Link:
        """Return the link called ``name`` (URDF name).

        Raises
        ------
        KeyError
            No link of that name.
        """
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(name)

    def with_dims(self, **changes: float) -> RobotModel:
        """Return a copy with some dimensions replaced (metres, e.g. ``foot_height=0.04511``)."""
        return replace(self, dims=replace(self.dims, **changes))


def robot_model(version: str = "V5") -> RobotModel:
    """Return the NAO H25 model of ``version`` ("V5", default, or "V4").

    Parameters
    ----------
    version : {"V5", "V4"}
        The robot version (link masses and CoMs differ).

    Returns
    -------
    RobotModel

    Raises
    ------
    ConfigError
        Unknown version.
    """
    if version not in options_of(RobotVersion):
        raise ConfigError(f"robot version must be 'V5' or 'V4', got {version!r}")
    return RobotModel(
        version=version,
        dims=Dimensions(),
        links=_links(version),
        limits=MappingProxyType(dict(NAO_V5_LIMITS)),
    )


def ankle_roll_limits(
    ankle_pitch: np.ndarray, side: str, model: RobotModel
) -> tuple[np.ndarray, np.ndarray]:
    """Ankle-roll limits that hold at a given ankle pitch (NAOqi anti-collision table).

    Parameters
    ----------
    ankle_pitch : array-like, shape (n,), radians
    side : {"L", "R"}
    model : RobotModel

    Returns
    -------
    lo, hi : ndarray, shape (n,), radians
        The table's interpolated range intersected with the joint's own limits. The right
        ankle mirrors the left's roll values (roll min/max negated and swapped).
    """
    table = np.asarray(model.ankle_roll_table_deg, dtype=np.float64)
    pitch_deg = np.degrees(np.asarray(ankle_pitch, dtype=np.float64))
    lo = np.radians(np.interp(pitch_deg, table[:, 0], table[:, 1]))
    hi = np.radians(np.interp(pitch_deg, table[:, 0], table[:, 2]))
    if side == "R":
        lo, hi = -hi, -lo
    jlo, jhi = model.limits[f"{side}AnkleRoll"]
    return np.maximum(lo, jlo), np.minimum(hi, jhi)
