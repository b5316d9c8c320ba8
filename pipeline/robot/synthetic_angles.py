"""Synthetic NAO angle inputs for the robot tests and benchmarks (no stage uses them).

* :func:`uniform_random_angles`: random configurations, uniform within the V5 limits;
* :func:`flat_mode_motion`: a designed motion as the preprocess stage's flat ankle mode
  produces it (each named joint 0 → peak → 0 on a sin² profile, AnklePitch =
  −(HipPitch + KneePitch), AnkleRoll = −HipRoll).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.robot.angles import tie_hip_yaw_pitch

_LO = np.array([NAO_V5_LIMITS[j][0] for j in NAO_JOINTS])
_HI = np.array([NAO_V5_LIMITS[j][1] for j in NAO_JOINTS])


def uniform_random_angles(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    """Uniform random NAO angles within the V5 limits (× ``scale`` about 0), HipYawPitch tied.

    One ``rng.uniform`` draw of shape (n, 24) between the ``NAO_V5_LIMITS``.

    Returns
    -------
    ndarray, shape (n, 24), radians
    """
    return tie_hip_yaw_pitch(rng.uniform(_LO, _HI, size=(n, len(NAO_JOINTS))) * scale)


def flat_mode_motion(
    n: int,
    peaks: Mapping[str, float],
    recording_id: str = "rec",
    *,
    amplitude: float = 1.0,
    clip: bool = False,
) -> pd.DataFrame:
    """Return a designed NAO motion of ``n`` frames at 30 Hz (module docstring).

    Parameters
    ----------
    n : int
        Frames (≥ 2).
    peaks : mapping joint → radians
        Each joint's peak (× ``amplitude``); the other joints stay 0.
    recording_id : str
    amplitude : float
        Scales the sin² profile.
    clip : bool
        Clip every joint to the V5 limits (after the ankles are derived).

    Returns
    -------
    DataFrame
        ``recording_id``, ``frame``, ``time_s`` (30 Hz), then the 24 NAO joints.
    """
    s = np.sin(np.pi * np.arange(n) / (n - 1)) ** 2 * amplitude
    df = pd.DataFrame(0.0, index=range(n), columns=list(NAO_JOINTS))
    for joint, peak in peaks.items():
        df[joint] = peak * s
    for side in "LR":
        df[f"{side}AnklePitch"] = -(df[f"{side}HipPitch"] + df[f"{side}KneePitch"])
        df[f"{side}AnkleRoll"] = -df[f"{side}HipRoll"]
    if clip:
        df[list(NAO_JOINTS)] = np.clip(df[list(NAO_JOINTS)].to_numpy(), _LO, _HI)
    df.insert(0, "time_s", np.arange(n) / 30.0)
    df.insert(0, "frame", np.arange(n))
    df.insert(0, "recording_id", recording_id)
    return df
