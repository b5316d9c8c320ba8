"""Fixtures of the robot tests: the reference URDF in Pinocchio, designed NAO motions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.robot.synthetic_angles import flat_mode_motion, uniform_random_angles
from pipeline.urdf import REFERENCE_URDF, write_stripped_urdf

URDF_PATH = REFERENCE_URDF
LIMITS_LO = np.array([NAO_V5_LIMITS[n][0] for n in NAO_JOINTS])
LIMITS_HI = np.array([NAO_V5_LIMITS[n][1] for n in NAO_JOINTS])


class PinocchioNao:
    """The V5.0 URDF in Pinocchio with a free-flyer root (keeps the torso's inertia)."""

    def __init__(self, urdf: Path) -> None:
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.idx_q = np.array(
            [self.model.joints[self.model.getJointId(n)].idx_q for n in NAO_JOINTS]
        )
        self.q0 = pin.neutral(self.model)

    def configuration(self, angles: np.ndarray) -> np.ndarray:
        """Pinocchio configuration for one frame of NAO angles (24,), free flyer at identity."""
        q = self.q0.copy()
        q[self.idx_q] = angles
        return q

    def com(self, angles: np.ndarray) -> np.ndarray:
        """CoM per frame, shape (n, 3), metres, in the torso (= world) frame."""
        return np.array([
            self.pin.centerOfMass(self.model, self.data, self.configuration(a)).copy() for a in angles
        ])  # fmt: skip

    def frame(self, angles: np.ndarray, name: str) -> np.ndarray:
        """Homogeneous transform of a URDF body frame for one frame of angles (24,)."""
        self.pin.framesForwardKinematics(self.model, self.data, self.configuration(angles))
        fid = self.model.getFrameId(name, self.pin.FrameType.BODY)
        return self.data.oMf[fid].homogeneous.copy()


@pytest.fixture(scope="session")
def pinocchio_nao(tmp_path_factory: pytest.TempPathFactory) -> PinocchioNao:
    """Pinocchio model of ``../shared/reference/nao_v50.urdf`` (skips when absent)."""
    pytest.importorskip("pinocchio")
    if not URDF_PATH.is_file():
        pytest.skip(f"reference URDF not found at {URDF_PATH}")
    return PinocchioNao(write_stripped_urdf(tmp_path_factory.mktemp("urdf") / "nao.urdf", URDF_PATH))


def random_angles(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    """Uniform random NAO angles (n, 24) within the V5 limits (scaled about 0), HipYawPitch tied."""
    return uniform_random_angles(rng, n, scale)


def motion(n: int, recording_id: str = "rec", **peaks: float) -> pd.DataFrame:
    """A designed NAO motion: each named joint goes 0 → peak → 0 (sin² profile).

    Ankles come from the preprocess stage's flat mode, AnklePitch = −(HipPitch + KneePitch)
    and AnkleRoll = −HipRoll, clipped to the joint limits, as the mapping produces them.
    Columns: recording_id, frame, time_s (30 Hz), then the 24 NAO joints.
    """
    return flat_mode_motion(n, peaks, recording_id, clip=True)


def synthetic_frames(motion_name: str, subject: int = 1, repetition: int = 1, seed: int = 0) -> pd.DataFrame:
    """Mapped NAO angles of one clean synthetic recording with ground-truth foot contacts.

    ``contact_left`` / ``contact_right`` (contract C1) come from the noise-free body: a
    foot is down while its lowest point (ankle joint or heel) is within 1 cm of its lowest
    height in the recording. Columns: recording_id, frame, time_s, motion, the 24 NAO
    joints, contact_left, contact_right.
    """
    from pipeline.joints import KINECT_V2_JOINTS
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.synth.generate import simulate_recording

    sim = simulate_recording(seed, subject, motion_name, repetition, clean=True)
    frames, _ = preprocess_recording(sim.recording)
    frames = frames.copy()
    frames["motion"] = motion_name
    t = frames["time_s"].to_numpy(dtype=np.float64) + sim.time_s[0]
    idx = np.clip(np.searchsorted(sim.time_s, t), 0, len(sim.time_s) - 1)
    for col, joint, k in (("contact_left", "FootLeft", 0), ("contact_right", "FootRight", 1)):
        low = np.minimum(sim.body.positions[:, KINECT_V2_JOINTS.index(joint), 2], sim.body.heels[:, k, 2])
        frames[col] = (low - low.min() < 0.01)[idx]
    return frames
