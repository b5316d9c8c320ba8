"""The joint-space channels that drive the body model.

A posture is one value per channel; a motion is a ``(n_frames, n_channels)`` array.
Angles are radians, distances metres. Sides: ``L`` is the subject's left.

Trunk and balance
    ``com_shift_y``   where the whole-body CoM is held, laterally: 0 between the feet,
                      +1 over the left ankle, −1 over the right ankle (unitless).
    ``com_shift_x``   extra forward offset of the CoM target, metres.
    ``pelvis_drop``   lowering of the hip centre below standing height, metres.
    ``pelvis_pitch``  anterior tilt of the pelvis (+ forward), rad.
    ``pelvis_roll``   lateral tilt (+ = left hip up), rad.
    ``pelvis_yaw``    turn (+ = to the left), rad.
    ``trunk_flex``    spinal flexion (+ forward); 60 % lumbar, 40 % thoracic, rad.
    ``trunk_lat``     lateral bend (+ = to the left), rad.
    ``neck_flex``     head nod (+ forward), rad.
Arms (``X`` = L or R)
    ``X_sh_elev``     shoulder elevation: angle of the upper arm from hanging, rad.
    ``X_sh_plane``    plane of elevation: 0 forward (flexion), π/2 sideways (abduction), rad.
    ``X_sh_rot``      humeral external rotation, rad.
    ``X_elbow``       elbow flexion, rad.
    ``X_wrist``       wrist flexion, rad.
Legs: changes on top of the planted posture (0 = the foot stays where it stands)
    ``X_hip_flex``    hip flexion (+ thigh forward), rad.
    ``X_hip_abd``     hip abduction (+ outwards), rad.
    ``X_hip_rot``     hip external rotation, rad.
    ``X_knee``        knee flexion, rad.
    ``X_ankle``       ankle plantarflexion (+ toes down), rad.
"""

from __future__ import annotations

TRUNK_CHANNELS: tuple[str, ...] = (
    "com_shift_y", "com_shift_x", "pelvis_drop", "pelvis_pitch", "pelvis_roll", "pelvis_yaw",
    "trunk_flex", "trunk_lat", "neck_flex",
)  # fmt: skip
ARM_DOFS: tuple[str, ...] = ("sh_elev", "sh_plane", "sh_rot", "elbow", "wrist")
LEG_DOFS: tuple[str, ...] = ("hip_flex", "hip_abd", "hip_rot", "knee", "ankle")

CHANNELS: tuple[str, ...] = (
    TRUNK_CHANNELS
    + tuple(f"{s}_{d}" for s in "LR" for d in ARM_DOFS)
    + tuple(f"{s}_{d}" for s in "LR" for d in LEG_DOFS)
)
#: Channel name → column index.
CH: dict[str, int] = {name: i for i, name in enumerate(CHANNELS)}
N_CHANNELS = len(CHANNELS)

#: Lumbar share of trunk flexion and lateral bend (the rest is thoracic).
LUMBAR_SHARE = 0.6
