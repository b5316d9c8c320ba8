"""The canonical raw format: one CSV per recording plus a ``manifest.csv``.

CSV columns: ``time_s`` (seconds, increasing), then for each of the 25 Kinect v2
joints ``<Joint>_x,<Joint>_y,<Joint>_z`` (metres, camera space) and
``<Joint>_state`` (0 not tracked, 1 inferred, 2 tracked). A joint in state 0 may
hold 0 or empty coordinates. Manifest columns: ``MANIFEST_COLUMNS``, ``path``
relative to the manifest.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.atomic import write_with_atomic
from pipeline.joints import KINECT_V2_JOINTS, NOT_TRACKED
from pipeline.recording import Recording

MANIFEST_COLUMNS: tuple[str, ...] = (
    "recording_id", "path", "dataset", "subject", "motion", "repetition", "source",
)  # fmt: skip


def canonical_columns() -> list[str]:
    """The canonical CSV header, in order."""
    cols = ["time_s"]
    for j in KINECT_V2_JOINTS:
        cols += [f"{j}_x", f"{j}_y", f"{j}_z", f"{j}_state"]
    return cols


def recording_to_frame(rec: Recording) -> pd.DataFrame:
    """Canonical CSV table of a recording (not-tracked joints written empty)."""
    n = rec.n_frames
    data: dict[str, np.ndarray] = {"time_s": rec.time_s}
    for j, name in enumerate(KINECT_V2_JOINTS):
        untracked = rec.states[:, j] == NOT_TRACKED
        for a, axis in enumerate("xyz"):
            col = rec.positions[:, j, a].copy()
            col[untracked] = np.nan
            data[f"{name}_{axis}"] = col
        data[f"{name}_state"] = rec.states[:, j].astype(np.int64)
    frame = pd.DataFrame(data, columns=canonical_columns())
    assert len(frame) == n
    return frame


def write_canonical_csv(rec: Recording, path: str | Path, float_format: str = "%.5f") -> Path:
    """Write ``rec`` as a canonical CSV, atomically.

    Parameters
    ----------
    rec : Recording
        The recording.
    path : str or Path
        Target file.
    float_format : str
        Format of coordinates and times (default: 10 µm / 10 µs resolution).
    """
    frame = recording_to_frame(rec)
    return write_with_atomic(
        path, lambda tmp: frame.to_csv(tmp, index=False, float_format=float_format, na_rep="")
    )


def write_manifest(rows: Iterable[dict], manifest_path: str | Path) -> Path:
    """Write ``manifest.csv`` atomically from dicts holding ``MANIFEST_COLUMNS``."""
    frame = pd.DataFrame(list(rows), columns=list(MANIFEST_COLUMNS))
    return write_with_atomic(manifest_path, lambda tmp: frame.to_csv(tmp, index=False))


def manifest_row(rec: Recording, relative_path: str) -> dict:
    """The manifest row describing ``rec`` stored at ``relative_path``."""
    return {
        "recording_id": rec.recording_id,
        "path": relative_path,
        "dataset": rec.dataset,
        "subject": rec.subject,
        "motion": rec.motion,
        "repetition": int(rec.repetition),
        "source": rec.source,
    }


def write_recordings(
    recs: Sequence[Recording], out_dir: str | Path, subdir: str = ""
) -> Path:
    """Write recordings as canonical CSVs plus ``manifest.csv`` into ``out_dir``.

    Returns the manifest path.
    """
    out_dir = Path(out_dir)
    rows = []
    for rec in recs:
        rel = f"{subdir}/{rec.recording_id}.csv" if subdir else f"{rec.recording_id}.csv"
        write_canonical_csv(rec, out_dir / rel)
        rows.append(manifest_row(rec, rel))
    return write_manifest(rows, out_dir / "manifest.csv")
