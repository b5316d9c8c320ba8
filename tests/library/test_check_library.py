"""scripts/check_library.py: the playability rules an exported exemplar must meet."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from pipeline.config import Settings
from pipeline.joints import NAO_JOINTS
from pipeline.robot.posture import stand_init_vector

_SPEC = importlib.util.spec_from_file_location(
    "check_library", Path(__file__).resolve().parents[2] / "scripts" / "check_library.py"
)
check_library = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check_library)


def _trajectory(step_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """StandInit, then LShoulderPitch ramped 0.3 rad in 2 s, with one jump of ``step_rad``."""
    t = np.arange(0.0, 3.0, 1.0 / 30.0)
    q = np.repeat(stand_init_vector()[None], len(t), axis=0)
    j = NAO_JOINTS.index("LShoulderPitch")
    q[:, j] += 0.15 * (1.0 - np.cos(np.pi * np.clip((t - 0.5) / 2.0, 0.0, 1.0)))
    q[45:, j] += step_rad
    return t, q


def test_a_smooth_trajectory_from_standinit_passes() -> None:
    r = check_library.kinematic_checks(*_trajectory(0.0), Settings())
    assert r["start_error_rad"] == 0.0 and r["limit_excess_rad"] == 0.0
    assert r["speed_ratio"] < 0.1 and r["step_ratio"] < 0.1 and r["accel_ratio"] < 0.1


def test_a_jump_fails_speed_step_and_acceleration() -> None:
    r = check_library.kinematic_checks(*_trajectory(0.5), Settings())  # 15 rad/s for a frame
    assert r["speed_ratio"] > 1.0 and r["step_ratio"] > 1.0 and r["accel_ratio"] > 1.0


def test_not_starting_at_standinit_is_reported() -> None:
    t, q = _trajectory(0.0)
    q[0, NAO_JOINTS.index("HeadYaw")] += 0.1
    assert check_library.kinematic_checks(t, q, Settings())["start_error_rad"] > 0.09
