"""Fixtures of the physics tests: the reference URDF in MuJoCo, hand-made NAO trajectories."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.joints import NAO_JOINTS
from pipeline.urdf import REFERENCE_URDF, write_stripped_urdf

URDF_PATH = REFERENCE_URDF

#: NAOqi's StandInit posture (radians), a local copy so these tests do not depend on the
#: balance stage's ``pipeline.robot.STAND_INIT``.
STAND = {
    "LShoulderPitch": 1.4, "LShoulderRoll": 0.3, "LElbowYaw": -1.39, "LElbowRoll": -1.0,
    "RShoulderPitch": 1.4, "RShoulderRoll": -0.3, "RElbowYaw": 1.39, "RElbowRoll": 1.0,
    "LHipPitch": -0.45, "LKneePitch": 0.70, "LAnklePitch": -0.35,
    "RHipPitch": -0.45, "RKneePitch": 0.70, "RAnklePitch": -0.35,
}  # fmt: skip


def stand_trajectory(n: int = 150, rate_hz: float = 30.0) -> pd.DataFrame:
    """``n`` frames of StandInit at ``rate_hz``: ``time_s`` + the 24 NAO joints."""
    df = pd.DataFrame({j: np.full(n, STAND.get(j, 0.0)) for j in NAO_JOINTS})
    df.insert(0, "time_s", np.arange(n) / rate_hz)
    return df


def bump(t: np.ndarray, t0: float, t1: float, rise: float) -> np.ndarray:
    """0 → 1 linearly from t0 over ``rise`` s, back to 0 by t1."""
    return np.clip((t - t0) / rise, 0, 1) * np.clip((t1 - t) / rise, 0, 1)


def lift_right_foot(shift_rad: float = 0.32) -> pd.DataFrame:
    """Shift the weight over the left foot (both hip rolls, ankles keep the soles flat),
    lift the right foot 1.6–3.6 s, put it down and shift back (6 s, 30 Hz)."""
    df = stand_trajectory(180)
    t = df["time_s"].to_numpy()
    r = shift_rad * bump(t, 0.3, 5.0, 1.0)
    for j in ("LHipRoll", "RHipRoll"):
        df[j] -= r
    for j in ("LAnkleRoll", "RAnkleRoll"):
        df[j] += r
    lift = 0.35 * bump(t, 1.6, 3.6, 0.4)
    df["RHipPitch"] -= lift
    df["RKneePitch"] += 2 * lift
    df["RAnklePitch"] -= lift
    return df


@pytest.fixture(scope="session")
def urdf_mujoco(tmp_path_factory):
    """The V5.0 URDF loaded in MuJoCo as nao.md describes (meshes stripped, static bodies kept)."""
    import mujoco

    if not URDF_PATH.is_file():
        pytest.skip(f"reference URDF not found at {URDF_PATH}")
    path = write_stripped_urdf(Path(tmp_path_factory.mktemp("urdf")) / "nao.urdf", URDF_PATH, mujoco=True)
    return mujoco.MjModel.from_xml_path(str(path))
