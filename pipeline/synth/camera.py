"""Where the Kinect stands and the world → Kinect camera-space transform.

Kinect v2 camera space (reference/mapping.md §1.1): metres, origin at the depth
camera, +x to the sensor's own left, +y up (tilting with the sensor), +z from the
sensor into the scene. The subject faces the sensor, so her left is at −x and her
forward is −z; joint labels stay anatomical (not mirrored).

The subject stands at the origin of the world frame W (x forward, y left, z up,
floor z = 0), turned by ``user_yaw`` about the vertical relative to facing the sensor
squarely; the sensor is ``distance`` in front of her at ``height`` above the floor,
aimed at her body centre, tilted down by ``tilt`` (negative: up) and rolled by ``roll``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pipeline.synth.rotations import rot_x, rot_z

#: Kinect v2 depth camera field of view, degrees (horizontal, vertical).
FIELD_OF_VIEW_DEG = (70.6, 60.0)
#: W axes → nominal (untilted) Kinect axes: x_K = −y_W, y_K = z_W, z_K = −x_W.
_W_TO_K = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class CameraPlacement:
    """Sensor pose relative to a standing subject (one repetition).

    Attributes
    ----------
    distance : float, metres
        Horizontal distance from the sensor to the subject's feet.
    height : float, metres
        Sensor height above the floor.
    lateral : float, metres
        Sideways offset of the subject from the optical axis (+ = sensor's left).
    user_yaw : float, rad
        Subject's turn about the vertical (+ = she turns to her left).
    tilt : float, rad
        Sensor pitch (+ = tilted down).
    roll : float, rad
        Sensor roll about its optical axis.
    """

    distance: float
    height: float
    lateral: float
    user_yaw: float
    tilt: float
    roll: float

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a JSON-ready dict (rounded to 6 decimals)."""
        return {k: round(float(v), 6) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class CameraModel:
    """Ranges the sensor set-up is drawn from.

    Attributes
    ----------
    distance_min_m, distance_max_m : float
        Sensor-to-subject distance, uniform.
    height_min_m, height_max_m : float
        Sensor height above the floor, uniform.
    user_yaw_max_deg : float
        The subject's turn away from facing the sensor stays within ± this.
    tilt_jitter_deg : float
        Aiming error of the sensor's tilt, uniform ±.
    lateral_max_m : float
        Sideways offset of the subject from the optical axis, uniform ±.
    """

    distance_min_m: float = 1.8
    distance_max_m: float = 3.5
    height_min_m: float = 0.6
    height_max_m: float = 1.2
    user_yaw_max_deg: float = 20.0
    tilt_jitter_deg: float = 3.0
    lateral_max_m: float = 0.25

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a dict (for ``generator.json``)."""
        return asdict(self)


def sample_session(
    rng: np.random.Generator, stature: float, model: CameraModel | None = None
) -> CameraPlacement:
    """Sensor set-up of one subject's session (shared by her repetitions).

    The tilt aims the sensor at the subject's body centre (0.55 × stature) plus a
    uniform error of ±``tilt_jitter_deg``; the roll is N(0, 1°); the subject's mean
    turn is uniform within ±0.6 × ``user_yaw_max_deg``.
    """
    m = model or CameraModel()
    distance = float(rng.uniform(m.distance_min_m, m.distance_max_m))
    height = float(rng.uniform(m.height_min_m, m.height_max_m))
    aim = np.arctan2(height - 0.55 * stature, distance)
    tilt = aim + np.deg2rad(rng.uniform(-m.tilt_jitter_deg, m.tilt_jitter_deg))
    return CameraPlacement(
        distance=distance,
        height=height,
        lateral=float(rng.uniform(-m.lateral_max_m, m.lateral_max_m)),
        user_yaw=float(np.deg2rad(rng.uniform(-0.6, 0.6) * m.user_yaw_max_deg)),
        tilt=float(tilt),
        roll=float(np.deg2rad(rng.normal(0.0, 1.0))),
    )


def repetition_placement(
    rng: np.random.Generator, session: CameraPlacement, model: CameraModel | None = None
) -> CameraPlacement:
    """Step the subject back to her mark between repetitions: ±5 cm, ±6° of yaw (within ±``user_yaw_max_deg``)."""
    yaw_max = np.deg2rad((model or CameraModel()).user_yaw_max_deg)
    return CameraPlacement(
        distance=session.distance + float(rng.uniform(-0.05, 0.05)),
        height=session.height,
        lateral=session.lateral + float(rng.uniform(-0.05, 0.05)),
        user_yaw=float(
            np.clip(session.user_yaw + np.deg2rad(rng.uniform(-6.0, 6.0)), -yaw_max, yaw_max)
        ),
        tilt=session.tilt,
        roll=session.roll,
    )


def camera_rotation(placement: CameraPlacement) -> np.ndarray:
    """Rotation (3, 3) taking world-frame vectors of the subject to Kinect camera space."""
    return rot_z(placement.roll) @ rot_x(-placement.tilt) @ _W_TO_K @ rot_z(placement.user_yaw)


def kinect_from_world(points: np.ndarray, placement: CameraPlacement) -> np.ndarray:
    """World-frame points → Kinect v2 camera space.

    Parameters
    ----------
    points : ndarray, shape (..., 3), metres, world frame W
    placement : CameraPlacement

    Returns
    -------
    ndarray, shape (..., 3), metres, Kinect camera space
    """
    r = camera_rotation(placement)
    # sensor position in the subject's (yawed) frame, expressed back in W
    sensor_in_yawed = np.array([placement.distance, placement.lateral, placement.height])
    sensor = rot_z(-placement.user_yaw) @ sensor_in_yawed
    return (np.asarray(points) - sensor) @ r.T


def floor_normal_kinect(placement: CameraPlacement) -> np.ndarray:
    """Return the floor's up direction in Kinect camera space (what the SDK calls the floor clip plane normal), shape (3,)."""
    return camera_rotation(placement) @ np.array([0.0, 0.0, 1.0])
