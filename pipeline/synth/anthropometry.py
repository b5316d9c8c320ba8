"""Segment lengths and masses of the synthetic subjects, as fractions of stature.

Lengths follow the segment-length proportions of Drillis & Contini (1966), as
tabulated in D. A. Winter, *Biomechanics and Motor Control of Human Movement*,
4th ed., Wiley 2009, Fig. 4.1 (heights of the shoulder 0.818 H, hip 0.530 H,
knee 0.285 H and ankle 0.039 H; upper arm 0.186 H, forearm 0.146 H, hand 0.108 H,
foot length 0.152 H, foot breadth 0.055 H, shoulder breadth 0.259 H, hip breadth
0.191 H, chin 0.870 H, eyes 0.936 H). Segment masses and centre-of-mass positions
are Dempster's (1955), from Winter 2009, Table 4.1.

Where a Kinect v2 joint is not an anatomical landmark of those tables (SpineBase,
SpineMid, the hand centre, the Kinect "Foot" point on the forefoot), its placement is
a modelling choice of this project, marked ``[model]`` below, chosen so that the
skeleton looks like Kinect v2 output (e.g. ShoulderLeft–ShoulderRight ≈ 0.36 m and
HipLeft–HipRight ≈ 0.17 m for a 1.75 m adult).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

#: Drillis & Contini segment proportions of stature H (Winter 2009, Fig. 4.1).
DRILLIS_CONTINI: dict[str, float] = {
    "eye_height": 0.936,
    "chin_height": 0.870,
    "shoulder_height": 0.818,
    "hip_height": 0.530,
    "knee_height": 0.285,
    "ankle_height": 0.039,
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108,
    "foot_length": 0.152,
    "foot_breadth": 0.055,
    "shoulder_breadth": 0.259,
    "hip_breadth": 0.191,
}

#: Kinect-joint placements as fractions of H that are not in the tables [model].
KINECT_PLACEMENT: dict[str, float] = {
    # Shoulder joint centres: the shoulder breadth less the deltoid cover (0.8 × 0.259 H).
    "shoulder_spacing": 0.80 * DRILLIS_CONTINI["shoulder_breadth"],
    # Hip joint centres: about half the bitrochanteric hip breadth.
    "hip_spacing": 0.52 * DRILLIS_CONTINI["hip_breadth"],
    "spine_base_above_hips": 0.015,
    "spine_mid_height": 0.690,
    "spine_shoulder_above_shoulders": 0.010,
    "neck_height": 0.860,
    "head_height": 0.935,
    "shoulder_forward": -0.004,
    # Kinect HandX: centre of the palm; HandTipX: tip of the longest finger.
    "hand_centre": 0.42 * DRILLIS_CONTINI["hand"],
    # ThumbX tip, in the hand frame: forward and along the hand.
    "thumb_forward": 0.028,
    "thumb_along": 0.045,
    # Kinect FootX: on the forefoot, in front of and below AnkleX.
    "foot_point_forward": 0.072,
    "foot_point_height": 0.012,
    "heel_back": 0.040,
}

#: Dempster segment mass fractions and CoM position from the proximal joint
#: (Winter 2009, Table 4.1). Sums to 1 with both sides.
SEGMENT_MASS: dict[str, tuple[float, float]] = {
    "head_neck": (0.081, 1.0),
    "trunk": (0.497, 0.5),
    "upper_arm": (0.028, 0.436),
    "forearm": (0.016, 0.430),
    "hand": (0.006, 0.506),
    "thigh": (0.100, 0.433),
    "shank": (0.0465, 0.433),
    "foot": (0.0145, 0.5),
}

#: Length groups that vary independently between subjects.
PROPORTION_GROUPS: tuple[str, ...] = (
    "trunk", "neck_head", "upper_arm", "forearm", "hand", "thigh", "shank", "foot",
    "shoulder_spacing", "hip_spacing",
)  # fmt: skip


@dataclass(frozen=True)
class BodyDimensions:
    """Segment lengths of one subject, metres.

    ``stature`` is the nominal standing height H; the other fields are the
    Kinect-joint distances of the skeleton (floor → ankle, ankle → knee, ...).
    """

    stature: float
    ankle_height: float
    shank: float
    thigh: float
    hip_spacing: float
    spine_base_above_hips: float
    lumbar: float
    thoracic: float
    neck: float
    head: float
    shoulder_spacing: float
    shoulder_drop: float
    shoulder_forward: float
    upper_arm: float
    forearm: float
    hand_centre: float
    hand_length: float
    thumb_forward: float
    thumb_along: float
    foot_point_forward: float
    foot_point_drop: float
    heel_back: float
    foot_length: float
    foot_breadth: float

    @property
    def leg_length(self) -> float:
        """Hip joint to ankle, straight knee, metres."""
        return self.thigh + self.shank

    def to_dict(self) -> dict[str, float]:
        """Plain dict (for ``generator.json``)."""
        return {k: round(float(v), 6) for k, v in asdict(self).items()}


def body_dimensions(stature: float, scale: dict[str, float] | None = None) -> BodyDimensions:
    """Kinect skeleton dimensions of a subject of height ``stature``.

    Parameters
    ----------
    stature : float
        Standing height H, metres.
    scale : dict, optional
        Multiplicative factor per ``PROPORTION_GROUPS`` entry (default 1).

    Returns
    -------
    BodyDimensions
    """
    g = {name: 1.0 for name in PROPORTION_GROUPS}
    g.update(scale or {})
    h, d, k = stature, DRILLIS_CONTINI, KINECT_PLACEMENT
    hip_h = d["hip_height"]
    return BodyDimensions(
        stature=h,
        ankle_height=d["ankle_height"] * h * g["foot"],
        shank=(d["knee_height"] - d["ankle_height"]) * h * g["shank"],
        thigh=(hip_h - d["knee_height"]) * h * g["thigh"],
        hip_spacing=k["hip_spacing"] * h * g["hip_spacing"],
        spine_base_above_hips=k["spine_base_above_hips"] * h * g["trunk"],
        lumbar=(k["spine_mid_height"] - hip_h - k["spine_base_above_hips"]) * h * g["trunk"],
        thoracic=(
            d["shoulder_height"] + k["spine_shoulder_above_shoulders"] - k["spine_mid_height"]
        )
        * h
        * g["trunk"],
        neck=(k["neck_height"] - d["shoulder_height"] - k["spine_shoulder_above_shoulders"])
        * h
        * g["neck_head"],
        head=(k["head_height"] - k["neck_height"]) * h * g["neck_head"],
        shoulder_spacing=k["shoulder_spacing"] * h * g["shoulder_spacing"],
        shoulder_drop=k["spine_shoulder_above_shoulders"] * h * g["trunk"],
        shoulder_forward=k["shoulder_forward"] * h,
        upper_arm=d["upper_arm"] * h * g["upper_arm"],
        forearm=d["forearm"] * h * g["forearm"],
        hand_centre=k["hand_centre"] * h * g["hand"],
        hand_length=d["hand"] * h * g["hand"],
        thumb_forward=k["thumb_forward"] * h * g["hand"],
        thumb_along=k["thumb_along"] * h * g["hand"],
        foot_point_forward=k["foot_point_forward"] * h * g["foot"],
        foot_point_drop=(d["ankle_height"] - k["foot_point_height"]) * h * g["foot"],
        heel_back=k["heel_back"] * h * g["foot"],
        foot_length=d["foot_length"] * h * g["foot"],
        foot_breadth=d["foot_breadth"] * h * g["foot"],
    )


def sample_body_dimensions(
    rng: np.random.Generator,
    stature_range: tuple[float, float] = (1.50, 1.95),
    proportion_sd: float = 0.03,
) -> BodyDimensions:
    """Draw one subject: stature uniform in ``stature_range``, each length group × N(1, sd).

    Parameters
    ----------
    rng : numpy.random.Generator
    stature_range : (float, float)
        Stature bounds, metres.
    proportion_sd : float
        Relative standard deviation of each proportion group (clipped at ±2.5 sd).
    """
    stature = float(rng.uniform(*stature_range))
    z = np.clip(rng.standard_normal(len(PROPORTION_GROUPS)), -2.5, 2.5)
    scale = {
        name: float(1.0 + proportion_sd * zi) for name, zi in zip(PROPORTION_GROUPS, z, strict=True)
    }
    return body_dimensions(stature, scale)
