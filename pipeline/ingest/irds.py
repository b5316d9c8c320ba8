"""IRDS / IntelliRehabDS (Miron et al., Data 2021): raw Kinect v2 text files.

``RawDataCopy/<Subject>_<Date>_<Gesture>_<Rep>_<Correct>_<Position>.txt``: a
``Version0.1`` line, then one line per frame::

    frame,body,time_ms,(JointName,TrackingState,X,Y,Z,ProjX,ProjY),...   # 25 joints

``TrackingState`` is ``Tracked`` / ``Inferred`` / ``NotTracked`` (kept as 2 / 1 / 0).
"""

from __future__ import annotations

import io
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import InputFileError
from pipeline.ingest.rawfile import (
    RawText,
    match_file_name,
    raw_recording,
    read_raw_text,
    time_origin_ms,
)
from pipeline.joints import INFERRED, KINECT_V2_JOINTS, NOT_TRACKED, TRACKED
from pipeline.recording import Recording

DATASET = "irds"
#: Gesture label (file name field 3) → motion name (the IRDS README's list).
GESTURES: dict[int, str] = {
    0: "elbow_flexion_left",
    1: "elbow_flexion_right",
    2: "shoulder_flexion_left",
    3: "shoulder_flexion_right",
    4: "shoulder_abduction_left",
    5: "shoulder_abduction_right",
    6: "shoulder_forward_elevation",
    7: "side_tap_left",
    8: "side_tap_right",
}
#: Correctness label (file name field 5).
CORRECTNESS: dict[int, str] = {1: "correct", 2: "incorrect", 3: "poor"}
TRACKING_STATES: dict[str, int] = {
    "Tracked": TRACKED,
    "Inferred": INFERRED,
    "NotTracked": NOT_TRACKED,
}

_N_JOINT_FIELDS = 7
_N_FIELDS = 3 + _N_JOINT_FIELDS * len(KINECT_V2_JOINTS)
_NAME = re.compile(
    r"^(?P<subject>\d+)_(?P<date>\d+)_(?P<gesture>\d+)_(?P<rep>\d+)_(?P<correct>\d+)_(?P<position>[A-Za-z]+)\.txt$"
)


def looks_irds(first_line: str) -> bool:
    """Whether a file's first line is an IRDS raw file's (``Version...`` or a frame with joints)."""
    line = first_line.strip()
    return line.startswith("Version") or "(SpineBase," in line


def parse_irds_name(path: str | Path) -> dict[str, Any]:
    """Metadata from an IRDS raw file name.

    Parameters
    ----------
    path : str or Path
        ``<Subject>_<Date>_<Gesture>_<Rep>_<Correct>_<Position>.txt``.

    Returns
    -------
    dict
        ``recording_id`` (``irds_<stem>``), ``subject``, ``motion`` (``GESTURES``
        name), ``repetition``, ``extra`` (``date_id``, ``gesture_id``,
        ``correct_label`` 1/2/3, ``correctness``, ``position``).

    Raises
    ------
    InputFileError
        ``bad_filename`` if the name does not follow the pattern or the gesture
        or correctness label is unknown.
    """
    path = Path(path)
    match = match_file_name(_NAME, path, "<Subject>_<Date>_<Gesture>_<Rep>_<Correct>_<Position>.txt")
    gesture, correct = int(match["gesture"]), int(match["correct"])
    if gesture not in GESTURES or correct not in CORRECTNESS:
        raise InputFileError(
            path, f"unknown gesture label {gesture} or correctness label {correct}", "bad_filename"
        )
    return {
        "recording_id": f"irds_{path.stem}",
        "subject": match["subject"],
        "motion": GESTURES[gesture],
        "repetition": int(match["rep"]),
        "extra": {
            "date_id": match["date"],
            "gesture_id": gesture,
            "correct_label": correct,
            "correctness": CORRECTNESS[correct],
            "position": match["position"],
        },
    }


def recording_from_irds_text(raw: RawText, metadata: dict[str, Any] | None = None) -> Recording:
    """Parse an IRDS raw file already read into memory.

    Parameters
    ----------
    raw : RawText
        The file's text and hash.
    metadata : dict, optional
        Output of :func:`parse_irds_name` (parsed from ``raw.path`` if omitted).

    Returns
    -------
    Recording
        ``time_s`` (n_frames,) seconds since the first frame (raw origin in
        ``extra["time_origin_ms"]``); ``positions`` (n_frames, 25, 3) metres, NaN
        where NotTracked; ``states`` (n_frames, 25) int8 as recorded;
        ``kinect_version`` 2; ``extra["frame_ids"]`` first/last sensor frame.

    Raises
    ------
    InputFileError
        ``header_only``, ``bad_columns`` (wrong field count or joint order),
        ``bad_state`` (unknown tracking state word), ``non_numeric``.
    """
    path = raw.path
    meta = metadata if metadata is not None else parse_irds_name(path)
    body, n_partial = _frame_body(raw)
    j_cols = 3 + _N_JOINT_FIELDS * np.arange(len(KINECT_V2_JOINTS))
    table, num_cols = _read_frame_table(body, j_cols, path)
    n = len(table)
    _check_joint_names(table, j_cols, path)
    states = _tracking_states(table, j_cols, path)
    values = table.iloc[:, num_cols].to_numpy(dtype=np.float64)
    per_joint = values[:, 3:].reshape(n, len(KINECT_V2_JOINTS), 5)
    positions = per_joint[:, :, :3].copy()
    positions[states == NOT_TRACKED] = np.nan
    time_ms = values[:, 2]
    origin = time_origin_ms(time_ms)
    extra = {
        "n_frames_raw": n,
        "n_partial_rows_dropped": n_partial,
        "time_origin_ms": origin,
        "first_frame_id": float(values[0, 0]),
        "last_frame_id": float(values[-1, 0]),
        "body_ids": sorted({int(v) for v in values[:, 1] if np.isfinite(v)}),
    }
    return raw_recording(
        path,
        raw.sha256,
        meta,
        time_s=(time_ms - origin) / 1000.0,
        positions=positions,
        states=states,
        dataset=DATASET,
        source="irds",
        kinect_version=2,
        extra=extra,
    )


def _frame_body(raw: RawText) -> tuple[str, int]:
    """Return the frame lines of an IRDS file (version header and parentheses dropped).

    Returns
    -------
    body : str
        One frame a line, every line with ``_N_FIELDS`` comma-separated fields.
    n_partial : int
        1 when a partial last line (file cut while written) was dropped, else 0.

    Raises
    ------
    InputFileError
        ``header_only`` or ``bad_columns`` (a line with the wrong field count).
    """
    path = raw.path
    first, _, rest = raw.text.lstrip().partition("\n")
    body = rest if first.strip().startswith("Version") else raw.text
    body = body.replace("(", "").replace(")", "")
    if not body.strip():
        raise InputFileError(path, "header only, no frames", "header_only")
    lines = [ln for ln in body.splitlines() if ln.strip()]
    n_fields = np.array([ln.count(",") + 1 for ln in lines])
    n_partial = 0
    if len(lines) > 1 and n_fields[-1] < _N_FIELDS:
        # A partial last line (file cut while written) is dropped and counted.
        lines, n_fields, n_partial = lines[:-1], n_fields[:-1], 1
        body = "\n".join(lines)
    wrong_count = np.flatnonzero(n_fields != _N_FIELDS)
    if wrong_count.size:
        row = int(wrong_count[0])
        raise InputFileError(
            path,
            f"frame line {row + 1} has {n_fields[row]} fields, expected {_N_FIELDS} "
            "(frame, body, time_ms, 25 × (joint, state, x, y, z, px, py))",
            "bad_columns",
        )
    return body, n_partial


def _read_frame_table(body: str, j_cols: np.ndarray, path: Path) -> tuple[pd.DataFrame, list[int]]:
    """Read the frame lines: joint names and state words as text, the rest as float64.

    Returns
    -------
    table : pandas.DataFrame, shape (n_frames, _N_FIELDS)
    num_cols : list of int
        The numeric columns (frame id, body id, time, per joint x, y, z, px, py).

    Raises
    ------
    InputFileError
        ``non_numeric`` (the first non-numeric cell is named).
    """
    text_cols = {int(c) for c in np.r_[j_cols, j_cols + 1]}
    num_cols = [c for c in range(_N_FIELDS) if c not in text_cols]
    dtypes = {c: (str if c in text_cols else np.float64) for c in range(_N_FIELDS)}
    try:
        table = pd.read_csv(
            io.StringIO(body),
            header=None,
            names=range(_N_FIELDS),
            dtype=dtypes,
            skipinitialspace=True,
        )
    except ValueError:
        _raise_first_non_numeric(body, num_cols, path)
        raise
    return table, num_cols


def _check_joint_names(table: pd.DataFrame, j_cols: np.ndarray, path: Path) -> None:
    """Raise ``bad_columns`` unless every frame names the joints in Kinect v2 SDK order."""
    names = np.char.strip(table.iloc[:, j_cols].to_numpy(dtype=str))
    wrong = names != np.asarray(KINECT_V2_JOINTS)[None, :]
    _raise_at_first(wrong, path, "bad_columns", lambda row, j: (
        f"frame line {row + 1}: joint {j + 1} is {str(names[row, j])!r}, expected "
        f"{KINECT_V2_JOINTS[j]!r} (Kinect v2 SDK order)"
    ))  # fmt: skip


def _tracking_states(table: pd.DataFrame, j_cols: np.ndarray, path: Path) -> np.ndarray:
    """Tracking-state codes, shape (n_frames, 25) int8, from the state words.

    Raises
    ------
    InputFileError
        ``bad_state`` (a word other than Tracked, Inferred or NotTracked).
    """
    words = np.char.strip(table.iloc[:, j_cols + 1].to_numpy(dtype=str))
    vocabulary, inverse = np.unique(words, return_inverse=True)
    codes = np.array([TRACKING_STATES.get(str(w), -1) for w in vocabulary], dtype=np.int64)
    states_i = codes[inverse.reshape(words.shape)]
    _raise_at_first(states_i < 0, path, "bad_state", lambda row, j: (
        f"frame line {row + 1}: tracking state {str(words[row, j])!r} of {KINECT_V2_JOINTS[j]} "
        "is not Tracked, Inferred or NotTracked"
    ))  # fmt: skip
    return states_i.astype(np.int8)


def _raise_first_non_numeric(body: str, num_cols: list[int], path: Path) -> None:
    """Locate the first non-numeric cell among ``num_cols`` and raise ``non_numeric``."""
    table = pd.read_csv(io.StringIO(body), header=None, names=range(_N_FIELDS), dtype=str)
    sub = table.iloc[:, num_cols]
    values = sub.apply(pd.to_numeric, errors="coerce")
    bad = values.isna().to_numpy() & sub.notna().to_numpy()
    _raise_at_first(bad, path, "non_numeric", lambda row, col: (
        f"non-numeric value {str(sub.iat[row, col]).strip()!r} on frame line {row + 1}, "
        f"field {num_cols[col] + 1}"
    ))  # fmt: skip


def _raise_at_first(
    bad: np.ndarray, path: Path, code: str, message: Callable[[int, int], str]
) -> None:
    """Raise ``InputFileError(code)`` at the first True cell of ``bad`` (frame, field), if any.

    ``message(row, col)`` words the error for that cell (row-major: the first frame line first).
    """
    if bad.any():
        row, col = (int(v[0]) for v in np.nonzero(bad))
        raise InputFileError(path, message(row, col), code)


def read_irds_raw(path: str | Path, max_file_mb: float | None = None) -> Recording:
    """Read one IRDS raw Kinect v2 file (metadata from its name; no validation).

    Parameters
    ----------
    path : str or Path
        The ``.txt`` file.
    max_file_mb : float, optional
        Refuse larger files (``too_large``).

    Returns
    -------
    Recording
        See :func:`recording_from_irds_text`.
    """
    meta = parse_irds_name(path)
    return recording_from_irds_text(read_raw_text(path, max_file_mb), meta)


def irds_files(raw_dir: str | Path) -> list[Path]:
    """Return the raw files: ``raw_dir/RawDataCopy/*.txt`` if that folder exists, else ``raw_dir/*.txt``."""
    raw_dir = Path(raw_dir)
    base = raw_dir / "RawDataCopy" if (raw_dir / "RawDataCopy").is_dir() else raw_dir
    return sorted(p for p in base.glob("*.txt") if p.is_file())
