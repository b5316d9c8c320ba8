"""Small, plausible Kinect skeletons and writers for every raw format (test helpers).

``standing_recording`` is a person 2.5 m in front of the sensor, facing it,
raising the left arm sideways (the arm chain turns rigidly about the shoulder,
so bone lengths are constant). Writers produce the raw formats the adapters
read, so bad-input fixtures can be made by editing their text.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.joints import JOINT_INDEX, KINECT_V1_JOINTS, KINECT_V2_JOINTS, V1_TO_V2
from pipeline.recording import Recording

#: Body coordinates (left, up, forward) in metres; the user's left is −x in Kinect space.
_BODY: dict[str, tuple[float, float, float]] = {
    "SpineBase": (0.0, 0.0, 0.0),
    "SpineMid": (0.0, 0.30, 0.0),
    "SpineShoulder": (0.0, 0.55, 0.0),
    "Neck": (0.0, 0.62, 0.0),
    "Head": (0.0, 0.78, 0.0),
    "ShoulderLeft": (0.18, 0.52, 0.0),
    "ElbowLeft": (0.20, 0.25, 0.0),
    "WristLeft": (0.22, 0.02, 0.0),
    "HandLeft": (0.22, -0.06, 0.0),
    "HandTipLeft": (0.22, -0.14, 0.0),
    "ThumbLeft": (0.20, -0.08, 0.03),
    "HipLeft": (0.09, -0.03, 0.0),
    "KneeLeft": (0.10, -0.45, 0.02),
    "AnkleLeft": (0.10, -0.85, 0.0),
    "FootLeft": (0.10, -0.90, 0.10),
}
for _name, (_l, _u, _f) in list(_BODY.items()):
    if _name.endswith("Left"):
        _BODY[_name.replace("Left", "Right")] = (-_l, _u, _f)

_ARM = [JOINT_INDEX[j] for j in ("ElbowLeft", "WristLeft", "HandLeft", "HandTipLeft", "ThumbLeft")]


def standing_recording(
    n_frames: int = 60,
    rate_hz: float = 30.0,
    depth_m: float = 2.5,
    recording_id: str = "rec001",
    seed: int = 0,
) -> Recording:
    """A plausible Kinect v2 recording (all joints tracked), shape (n_frames, 25, 3) metres."""
    rng = np.random.default_rng(seed)
    body = np.array([_BODY[j] for j in KINECT_V2_JOINTS])  # (25, 3) left, up, forward
    base = np.stack([-body[:, 0], body[:, 1] - 0.1, depth_m - body[:, 2]], axis=-1)
    t = np.arange(n_frames) / rate_hz
    theta = 0.5 * np.pi * (1 - np.cos(2 * np.pi * t / max(t[-1], 1e-9))) / 2  # 0 → π/2 → 0
    pos = np.repeat(base[None], n_frames, axis=0)
    shoulder = base[JOINT_INDEX["ShoulderLeft"]]
    rel = base[_ARM] - shoulder  # (5, 3)
    # Abduction of the left arm: rotate in the frontal (x, y) plane, away from the body (−x).
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    x = rel[None, :, 0] * c + rel[None, :, 1] * s
    y = -rel[None, :, 0] * s + rel[None, :, 1] * c
    pos[:, _ARM, 0] = shoulder[0] + x
    pos[:, _ARM, 1] = shoulder[1] + y
    pos += rng.normal(0.0, 0.002, pos.shape)
    states = np.full((n_frames, 25), 2, dtype=np.int8)
    return Recording(
        recording_id=recording_id, time_s=t, positions=pos, states=states,
        dataset="unit", subject="s1", motion="arm_raise", repetition=1,
    )  # fmt: skip


def with_partial_tracking(rec: Recording) -> Recording:
    """A copy with a few inferred and not-tracked joints, as real Kinect v2 data has."""
    states = rec.states.copy()
    pos = rec.positions.copy()
    states[5:15, JOINT_INDEX["WristLeft"]] = 1  # inferred
    states[20:23, JOINT_INDEX["AnkleRight"]] = 0  # lost for three frames
    states[:, JOINT_INDEX["ThumbRight"]] = 0  # never tracked, not needed
    states[30:40, JOINT_INDEX["FootLeft"]] = 1
    pos[states == 0] = np.nan
    return Recording(
        recording_id=rec.recording_id, time_s=rec.time_s, positions=pos, states=states,
        dataset=rec.dataset, subject=rec.subject, motion=rec.motion, repetition=rec.repetition,
    )  # fmt: skip


def v1_xyz(rec: Recording) -> np.ndarray:
    """The 20 Kinect v1 joints of a v2 recording, shape (n_frames, 20, 3) metres."""
    idx = [JOINT_INDEX[V1_TO_V2[j]] for j in KINECT_V1_JOINTS]
    return rec.positions[:, idx]


def write_kinder_gator_csv(rec: Recording, path: Path, participant: str = "565") -> Path:
    """Write ``rec`` in Kinder-Gator's CSV format (ms timestamps, trailing comma)."""
    xyz = v1_xyz(rec).reshape(rec.n_frames, 60)
    header = (
        ["Timestamp"]
        + [f"{j}{a}" for j in KINECT_V1_JOINTS for a in "XYZ"]
        + ["User-ID", "Action", ""]
    )
    lines = [",".join(header)]
    stamp = 36794471.6016 + rec.time_s * 1000.0
    for i in range(rec.n_frames):
        cells = (
            [f"{stamp[i]:.4f}"]
            + [f"{v:.7g}" for v in xyz[i]]
            + [participant, "Raise-your-hand", ""]
        )
        lines.append(",".join(cells))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_utkinect_joints(rec: Recording, path: Path, frame_ids: np.ndarray | None = None) -> Path:
    """Write ``rec`` as a UTKinect joints file (frame id + 20 × xyz per line)."""
    ids = frame_ids if frame_ids is not None else 100 + 2 * np.arange(rec.n_frames)
    data = np.column_stack([ids, v1_xyz(rec).reshape(rec.n_frames, 60)])
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, data, fmt=["%d"] + ["%.6f"] * 60, delimiter="  ")
    return path


def write_irds_txt(rec: Recording, path: Path) -> Path:
    """Write ``rec`` in IRDS's raw Kinect v2 format (``Version0.1`` + one line per frame)."""
    words = {0: "NotTracked", 1: "Inferred", 2: "Tracked"}
    lines = ["Version0.1"]
    for i in range(rec.n_frames):
        cells = [str(8000 + i), "5", str(int(18432 + 1000 * rec.time_s[i]))]
        for j, name in enumerate(KINECT_V2_JOINTS):
            x, y, z = np.nan_to_num(rec.positions[i, j])
            cells.append(
                f"({name},{words[int(rec.states[i, j])]},{x:.7g},{y:.7g},{z:.7g},250.0,200.0)"
            )
        lines.append(",".join(cells))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\r\n".join(lines) + "\r\n")
    return path
