"""Kinder-Gator (Aloba et al., Eurographics 2018): Kinect v1 CSV trials.

One file per trial, ``<Adults|Children>/POSE-p<participant>_<nn>-<Motion-Name>-<unix ms>.csv``.
Columns: ``Timestamp`` (ms, ~31 fps, irregular), ``<Joint>X,<Joint>Y,<Joint>Z`` for
the 20 v1 joints (metres, camera space), then ``User-ID,Action,`` (trailing comma).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pipeline.ingest.kinect_v1 import v1_coordinate_columns, v2_from_v1
from pipeline.ingest.rawfile import (
    RawText,
    match_file_name,
    raw_recording,
    read_raw_text,
    time_origin_ms,
)
from pipeline.ingest.tables import (
    PARTIAL_ROWS_KEY,
    check_columns,
    numeric_block,
    parse_csv_text,
)
from pipeline.recording import Recording

DATASET = "kinder-gator"
TIME_COLUMN = "Timestamp"
#: Columns after the coordinates (the trailing comma adds an empty, unnamed one).
TRAILING_COLUMNS: tuple[str, ...] = ("User-ID", "Action")

_NAME = re.compile(
    r"^POSE-p(?P<participant>\d+)_(?P<trial>\d+)-(?P<motion>.+)-(?P<unix_ms>\d+)\.csv$"
)


def looks_kinder_gator(header_line: str) -> bool:
    """Whether a CSV header line is Kinder-Gator's (``Timestamp,HipCenterX,...``)."""
    cols = [c.strip() for c in header_line.strip().split(",")]
    return len(cols) > 1 and cols[0] == TIME_COLUMN and cols[1] == "HipCenterX"


def parse_kinder_gator_name(path: str | Path) -> dict[str, Any]:
    """Metadata from a Kinder-Gator file name.

    Parameters
    ----------
    path : str or Path
        ``.../<group>/POSE-p<participant>_<nn>-<Motion-Name>-<unix ms>.csv``.

    Returns
    -------
    dict
        ``recording_id`` (``kg_p<participant>_<nn>``), ``subject`` (participant id),
        ``motion`` (the motion name; the dataset's stray trailing hyphen, as in
        ``Throw-a-ball-``, is dropped), ``repetition`` (1: one trial per motion)
        and ``extra`` (``group`` = parent folder, ``trial``, ``unix_ms``,
        ``file_motion`` as written in the name).

    Raises
    ------
    InputFileError
        ``bad_filename`` if the name does not follow the pattern.
    """
    path = Path(path)
    match = match_file_name(_NAME, path, "POSE-p<participant>_<nn>-<Motion-Name>-<unix ms>.csv")
    file_motion = match["motion"]
    return {
        "recording_id": f"kg_p{match['participant']}_{match['trial']}",
        "subject": match["participant"],
        "motion": file_motion.strip("-"),
        "repetition": 1,
        "extra": {
            "group": path.parent.name,
            "trial": int(match["trial"]),
            "unix_ms": int(match["unix_ms"]),
            "file_motion": file_motion,
        },
    }


def recording_from_kinder_gator_text(
    raw: RawText, metadata: dict[str, Any] | None = None
) -> Recording:
    """Parse a Kinder-Gator CSV already read into memory.

    Parameters
    ----------
    raw : RawText
        The file's text and hash.
    metadata : dict, optional
        Output of :func:`parse_kinder_gator_name` (parsed from ``raw.path`` if omitted).

    Returns
    -------
    Recording
        ``time_s`` (n_frames,) seconds since the first frame (the raw ms origin is
        ``extra["time_origin_ms"]``); ``positions`` (n_frames, 25, 3) metres on the
        v2 joint set; ``states`` 2 except where a joint is missing or exactly
        (0, 0, 0) (then 0); ``kinect_version`` 1.

    Raises
    ------
    InputFileError
        ``malformed``, ``header_only``, ``bad_columns``, ``non_numeric``.
    """
    path = raw.path
    meta = metadata if metadata is not None else parse_kinder_gator_name(path)
    frame = parse_csv_text(raw.text, path)
    coord_cols = v1_coordinate_columns()
    check_columns(frame, path, [TIME_COLUMN, *coord_cols], allowed=TRAILING_COLUMNS)
    stamp_ms = numeric_block(frame, [TIME_COLUMN], path)[:, 0]
    xyz = numeric_block(frame, coord_cols, path).reshape(len(frame), 20, 3)
    positions, states = v2_from_v1(xyz)
    origin = time_origin_ms(stamp_ms)
    extra = {
        "n_frames_raw": len(frame),
        "time_origin_ms": origin,
        "n_partial_rows_dropped": int(frame.attrs.get(PARTIAL_ROWS_KEY, 0)),
    }
    if "User-ID" in frame.columns:
        users = frame["User-ID"].dropna().astype(str).unique()
        if len(users) == 1:
            extra["user_id"] = users[0]
    return raw_recording(
        path,
        raw.sha256,
        meta,
        time_s=(stamp_ms - origin) / 1000.0,
        positions=positions,
        states=states,
        dataset=DATASET,
        source="kinder-gator",
        kinect_version=1,
        extra=extra,
    )


def read_kinder_gator_csv(path: str | Path, max_file_mb: float | None = None) -> Recording:
    """Read one Kinder-Gator trial (metadata from its file name; no validation).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    max_file_mb : float, optional
        Refuse larger files (``too_large``).

    Returns
    -------
    Recording
        See :func:`recording_from_kinder_gator_text`.

    Raises
    ------
    InputFileError
        ``bad_filename`` or any reader code.
    """
    meta = parse_kinder_gator_name(path)
    return recording_from_kinder_gator_text(read_raw_text(path, max_file_mb), meta)


def kinder_gator_files(raw_dir: str | Path) -> list[Path]:
    """Every ``*.csv`` under ``raw_dir`` (recursively), sorted."""
    return sorted(p for p in Path(raw_dir).rglob("*.csv") if p.is_file() or p.is_symlink())
