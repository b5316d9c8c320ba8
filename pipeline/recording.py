"""The canonical in-memory skeleton recording every source format is read into."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.joints import KINECT_V2_JOINTS


@dataclass
class Recording:
    """One Kinect skeleton recording in canonical form (Kinect v2 joint set).

    Attributes
    ----------
    recording_id : str
        Unique id within a dataset (also unique across datasets once prefixed).
    time_s : ndarray, shape (n_frames,), float64, seconds
        Frame timestamps, strictly increasing after ingest.
    positions : ndarray, shape (n_frames, 25, 3), float64, metres
        Joint positions in Kinect camera space, joints in ``KINECT_V2_JOINTS`` order.
        Joints in state 0 hold NaN (never used as data).
    states : ndarray, shape (n_frames, 25), int8
        Tracking state per joint: 0 not tracked, 1 inferred, 2 tracked.
    dataset, subject, motion : str
        Metadata; ``motion`` is the label used for recognition.
    repetition : int
        Repetition number of this motion by this subject.
    source : str
        Source format or provenance (``"synthetic"``, ``"kinder-gator"``, ...).
    source_path : str
        The raw file this recording came from.
    source_sha256 : str
        SHA-256 of the raw file's bytes (cache key, provenance).
    kinect_version : int
        1 (20 joints mapped onto the v2 set) or 2.
    extra : dict
        Source-specific metadata (original label, segment bounds, ...).
    """

    recording_id: str
    time_s: np.ndarray
    positions: np.ndarray
    states: np.ndarray
    dataset: str = ""
    subject: str = ""
    motion: str = ""
    repetition: int = 0
    source: str = "canonical"
    source_path: str = ""
    source_sha256: str = ""
    kinect_version: int = 2
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.time_s = np.asarray(self.time_s, dtype=np.float64)
        self.positions = np.asarray(self.positions, dtype=np.float64)
        self.states = np.asarray(self.states, dtype=np.int8)
        n = self.time_s.shape[0]
        if self.positions.shape != (n, len(KINECT_V2_JOINTS), 3):
            raise ValueError(
                f"positions must have shape ({n}, 25, 3), got {self.positions.shape}"
            )
        if self.states.shape != (n, len(KINECT_V2_JOINTS)):
            raise ValueError(f"states must have shape ({n}, 25), got {self.states.shape}")

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.time_s.shape[0])

    @property
    def duration_s(self) -> float:
        """Time between the first and last frame, seconds."""
        return float(self.time_s[-1] - self.time_s[0]) if self.n_frames else 0.0

    def metadata(self) -> dict[str, Any]:
        """Return the scalar metadata as a plain dict (for ledgers and manifests)."""
        return {
            "recording_id": self.recording_id,
            "dataset": self.dataset,
            "subject": self.subject,
            "motion": self.motion,
            "repetition": int(self.repetition),
            "source": self.source,
            "source_path": self.source_path,
            "source_sha256": self.source_sha256,
            "kinect_version": int(self.kinect_version),
        }


def sha256_file(path: str | Path, chunk: int = 1 << 20) -> str:
    """SHA-256 hex digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()
