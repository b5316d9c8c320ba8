"""UTKinect-Action3D (Xia et al., CVPRW 2012): continuous Kinect v1 recordings.

``joints/joints_s<SS>_e<EE>.txt``: one line per frame, a frame id then 20 × (x y z)
metres, whitespace separated. Frame ids step irregularly (mostly 2–6 at 30 fps)
and repeat. ``joints/actionLabel.txt`` (or ``actionLabel_modified.txt``, which
corrects a few boundaries) cuts each recording into labelled segments::

    s01_e01
    walk: 252 390
    sitDown: 572 686
    ...

Each labelled segment becomes one Recording (``utk_s01_e01_walk``); a segment
whose bounds are ``NaN`` (s10_e02 "carry") yields a quarantined ledger row.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import InputFileError
from pipeline.ingest.kinect_v1 import v2_from_v1
from pipeline.ingest.rawfile import raw_recording, read_raw_text
from pipeline.recording import Recording

DATASET = "utkinect"
#: Frame rate of the frame ids, Hz (time_s = frame_id / FRAME_RATE_HZ).
FRAME_RATE_HZ = 30.0
#: Label files: setting ``ingest.utkinect_labels`` → file name in ``joints/``.
LABEL_FILES: dict[str, str] = {
    "original": "actionLabel.txt",
    "modified": "actionLabel_modified.txt",
}
_N_VALUES = 1 + 20 * 3
_RECORDING = re.compile(r"^s(?P<subject>\d+)_e(?P<episode>\d+)$")
_SEGMENT = re.compile(r"^(?P<action>[A-Za-z]\w*)\s*:\s*(?P<start>\S+)\s+(?P<end>\S+)$")


@dataclass(frozen=True)
class UTKinectJoints:
    """One parsed ``joints_s<SS>_e<EE>.txt`` file (read-only arrays).

    Attributes
    ----------
    frame_ids : ndarray, shape (n_lines,), float64
        Frame ids as written (irregular, with repeats).
    xyz : ndarray, shape (n_lines, 20, 3), float64, metres
        v1 joint positions in ``KINECT_V1_JOINTS`` order.
    sha256 : str
        SHA-256 of the file's bytes.
    n_partial_rows_dropped : int
        1 when the last line was partial (a file cut while written) and dropped.
    """

    frame_ids: np.ndarray
    xyz: np.ndarray
    sha256: str
    n_partial_rows_dropped: int = 0


def joints_file(raw_dir: str | Path, recording: str) -> Path:
    """Return the joints file of recording ``s<SS>_e<EE>`` under ``raw_dir`` (or ``raw_dir/joints``)."""
    raw_dir = Path(raw_dir)
    base = raw_dir / "joints" if (raw_dir / "joints").is_dir() else raw_dir
    return base / f"joints_{recording}.txt"


def label_file(raw_dir: str | Path, which: str = "original") -> Path:
    """Return the action label file (``which`` = "original" or "modified") under ``raw_dir``."""
    raw_dir = Path(raw_dir)
    base = raw_dir / "joints" if (raw_dir / "joints").is_dir() else raw_dir
    return base / LABEL_FILES[which]


#: Columns of :func:`read_action_labels`.
_LABEL_COLUMNS = ("recording", "subject", "episode", "action", "start", "end", "line")


def _label_row(
    recording: re.Match[str], action: str, start: float, end: float, line: int
) -> dict[str, Any]:
    """One row of :func:`read_action_labels` (``recording``: the ``s<SS>_e<EE>`` match)."""
    return {
        "recording": recording.group(0),
        "subject": f"s{recording['subject']}",
        "episode": f"e{recording['episode']}",
        "action": action,
        "start": start,
        "end": end,
        "line": line,
    }


def read_action_labels(path: str | Path) -> pd.DataFrame:
    """Parse ``actionLabel.txt``.

    Parameters
    ----------
    path : str or Path
        The label file.

    Returns
    -------
    DataFrame
        One row per labelled segment, in file order: ``recording`` (``s01_e01``),
        ``subject`` (``s01``), ``episode`` (``e01``), ``action``, ``start``,
        ``end`` (float frame ids; NaN where the file says NaN), ``line`` (1-based).

    Raises
    ------
    InputFileError
        ``bad_label_file``: unreadable, a segment line before any recording
        line, a line that is neither, or bounds that are not numbers.
    """
    path = Path(path)
    try:
        raw = read_raw_text(path)
    except InputFileError as exc:
        raise InputFileError(
            path, f"action label file unusable: {exc.reason}", "bad_label_file"
        ) from None
    rows: list[dict[str, Any]] = []
    current: re.Match[str] | None = None
    for number, line in enumerate(raw.text.splitlines(), start=1):
        line = line.strip()
        if not line:
            continue
        if (rec := _RECORDING.match(line)) is not None:
            current = rec
            continue
        seg = _SEGMENT.match(line)
        if seg is None or current is None:
            where = "before any s<SS>_e<EE> line" if seg is not None else "not 'action: start end'"
            raise InputFileError(path, f"line {number} {where}: {line[:40]!r}", "bad_label_file")
        try:
            start, end = float(seg["start"]), float(seg["end"])
        except ValueError:
            raise InputFileError(
                path, f"line {number}: bounds are not numbers: {line[:40]!r}", "bad_label_file"
            ) from None
        rows.append(_label_row(current, seg["action"], start, end, number))
    return pd.DataFrame(rows, columns=list(_LABEL_COLUMNS))


def read_utkinect_joints(path: str | Path, max_file_mb: float | None = None) -> UTKinectJoints:
    """Parse one continuous UTKinect joints file.

    Parameters
    ----------
    path : str or Path
        ``joints_s<SS>_e<EE>.txt``.
    max_file_mb : float, optional
        Refuse larger files (``too_large``).

    Returns
    -------
    UTKinectJoints

    Raises
    ------
    InputFileError
        File-level codes, ``bad_columns`` (a line without 61 values) or ``non_numeric``.
    """
    path = Path(path)
    stat = path.stat() if path.is_file() else None
    key = (str(path.resolve()), stat.st_mtime_ns if stat else 0, stat.st_size if stat else -1)
    return _read_utkinect_joints_cached(key, max_file_mb)


@lru_cache(maxsize=4)
def _read_utkinect_joints_cached(
    key: tuple[str, int, int], max_file_mb: float | None
) -> UTKinectJoints:
    # Segments of one recording are loaded one after another: parse each file once.
    path = Path(key[0])
    raw = read_raw_text(path, max_file_mb)
    try:
        with warnings.catch_warnings():
            # A first line longer than 61 values only warns (and loses data): make it an error.
            warnings.simplefilter("error", pd.errors.ParserWarning)
            frame = pd.read_csv(
                io.StringIO(raw.text), sep=r"\s+", header=None, names=range(_N_VALUES),
                dtype=str, na_filter=False, index_col=False,
            )  # fmt: skip
    except (pd.errors.ParserError, pd.errors.ParserWarning) as exc:
        message = str(exc).strip().splitlines()[-1]
        raise InputFileError(
            path,
            f"a line has more than {_N_VALUES} values (frame id + 20 joints × x y z): {message}",
            "bad_columns",
        ) from None
    # Whitespace-separated fields cannot be empty: an empty cell is a short line.
    empty = (frame == "").to_numpy()
    short = np.flatnonzero(empty.any(axis=1))
    n_partial = 0
    if short.size == 1 and short[0] == len(frame) - 1 and len(frame) > 1:
        # A partial last line (file cut while written) is dropped and counted.
        frame, empty, short, n_partial = frame.iloc[:-1], empty[:-1], short[:0], 1
    if short.size:
        n_values = int((~empty[short[0]]).sum())
        raise InputFileError(
            path,
            f"data line {short[0] + 1} has {n_values} values, expected {_N_VALUES} "
            "(frame id + 20 joints × x y z)",
            "bad_columns",
        )
    values = frame.apply(pd.to_numeric, errors="coerce").to_numpy(dtype=np.float64)
    bad = np.isnan(values) & ~frame.isin(["nan", "NaN", "NAN", "NA"]).to_numpy()
    if bad.any():
        row, col = (int(v[0]) for v in np.nonzero(bad))
        raise InputFileError(
            path,
            f"non-numeric value {frame.iat[row, col]!r} on data line {row + 1}, field {col + 1}",
            "non_numeric",
        )
    frame_ids = values[:, 0].copy()
    xyz = values[:, 1:].reshape(len(values), 20, 3)
    frame_ids.setflags(write=False)
    xyz.setflags(write=False)
    return UTKinectJoints(
        frame_ids=frame_ids, xyz=xyz, sha256=raw.sha256, n_partial_rows_dropped=n_partial
    )


def segment_recording_id(recording: str, action: str) -> str:
    """``utk_<recording>_<action>``, e.g. ``utk_s01_e01_walk``; ``utk_<recording>`` without action."""
    return f"utk_{recording}_{action}" if action else f"utk_{recording}"


def _segment_meta(recording: str, action: str) -> dict[str, Any]:
    """``recording_id``, ``subject`` (``s01``), ``motion``, ``repetition`` (episode) of a segment."""
    match = _RECORDING.match(recording)
    return {
        "recording_id": segment_recording_id(recording, action),
        "subject": f"s{match['subject']}" if match else recording,
        "motion": action,
        "repetition": int(match["episode"]) if match else 0,
    }


def _segment_frames(
    frame_ids: np.ndarray, path: Path, recording: str, action: str, start: float, end: float
) -> np.ndarray:
    """Return the frames of a labelled segment, shape (n_lines,) bool (bounds inclusive).

    Raises
    ------
    InputFileError
        ``segment_nan``, ``segment_bounds`` or ``segment_empty``.
    """
    if np.isnan(start) or np.isnan(end):
        raise InputFileError(
            path,
            f"segment {action!r} of {recording} has no frame bounds (NaN in the action label file)",
            "segment_nan",
        )
    if end < start:
        raise InputFileError(
            path,
            f"segment {action!r} of {recording} ends ({end:g}) before it starts ({start:g})",
            "segment_bounds",
        )
    inside = (frame_ids >= start) & (frame_ids <= end)
    if not inside.any():
        raise InputFileError(
            path,
            f"segment {action!r} of {recording} ({start:g}–{end:g}) holds no frame",
            "segment_empty",
        )
    return inside


def recording_from_segment(
    joints: UTKinectJoints,
    path: str | Path,
    recording: str,
    action: str,
    start: float,
    end: float,
    extra: dict[str, Any] | None = None,
) -> Recording:
    """Cut one labelled segment out of a continuous UTKinect recording.

    Parameters
    ----------
    joints : UTKinectJoints
        The parsed joints file.
    path : str or Path
        That file (provenance).
    recording : str
        ``s<SS>_e<EE>``.
    action : str
        The segment's action label.
    start, end : float
        Inclusive frame-id bounds (``-inf``/``inf`` for the whole file).
    extra : dict, optional
        Merged into ``Recording.extra``.

    Returns
    -------
    Recording
        Every line with ``start <= frame_id <= end`` (repeated frame ids kept:
        validation drops them and counts them); ``time_s = frame_id / 30``;
        ``kinect_version`` 1.

    Raises
    ------
    InputFileError
        ``segment_nan`` (NaN bounds), ``segment_bounds`` (end before start) or
        ``segment_empty`` (no frame in the bounds).
    """
    inside = _segment_frames(joints.frame_ids, Path(path), recording, action, start, end)
    positions, states = v2_from_v1(joints.xyz[inside])
    return raw_recording(
        Path(path),
        joints.sha256,
        _segment_meta(recording, action),
        time_s=joints.frame_ids[inside] / FRAME_RATE_HZ,
        positions=positions,
        states=states,
        dataset=DATASET,
        source="utkinect",
        kinect_version=1,
        extra={
            "segment_start_frame": float(start),
            "segment_end_frame": float(end),
            "n_frames_raw": int(inside.sum()),
            "n_partial_rows_dropped": joints.n_partial_rows_dropped,
            "recording": recording,
            **(extra or {}),
        },
    )
