"""The canonical raw format: one CSV per recording plus a ``manifest.csv``.

CSV columns: ``time_s`` (seconds, increasing), then for each of the 25 Kinect v2
joints ``<Joint>_x,<Joint>_y,<Joint>_z`` (metres, camera space) and
``<Joint>_state`` (0 not tracked, 1 inferred, 2 tracked). A joint in state 0 may
hold 0 or empty coordinates. Manifest columns: ``MANIFEST_COLUMNS``, ``path``
relative to the manifest.

Reading (:func:`read_canonical_csv`, :func:`read_manifest`) refuses bad files
with :class:`~pipeline.errors.InputFileError` and a stable reason code; the
plausibility checks (NaN in tracked joints, time order, units, volume, bones,
mirroring) are :mod:`pipeline.ingest.validate`'s job.
"""

from __future__ import annotations

import io
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.atomic import write_with_atomic
from pipeline.errors import InputFileError
from pipeline.ingest.rawfile import RawText, read_raw_text
from pipeline.ingest.tables import check_columns, numeric_block, parse_csv_text
from pipeline.joints import INFERRED, KINECT_V2_JOINTS, NOT_TRACKED, TRACKED
from pipeline.layout import MANIFEST_FILE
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


def coordinate_columns() -> list[str]:
    """``<Joint>_x, <Joint>_y, <Joint>_z`` for the 25 joints, in order."""
    return [f"{j}_{a}" for j in KINECT_V2_JOINTS for a in "xyz"]


def state_columns() -> list[str]:
    """``<Joint>_state`` for the 25 joints, in order."""
    return [f"{j}_state" for j in KINECT_V2_JOINTS]


def looks_canonical(header_line: str) -> bool:
    """Whether a CSV header line is the canonical one (``time_s`` + joint columns)."""
    cols = [c.strip() for c in header_line.strip().split(",")]
    return bool(cols) and cols[0] == "time_s" and "SpineBase_state" in cols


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


def write_recordings(recs: Sequence[Recording], out_dir: str | Path, subdir: str = "") -> Path:
    """Write recordings as canonical CSVs plus ``manifest.csv`` into ``out_dir``.

    Returns the manifest path.
    """
    out_dir = Path(out_dir)
    rows = []
    for rec in recs:
        rel = f"{subdir}/{rec.recording_id}.csv" if subdir else f"{rec.recording_id}.csv"
        write_canonical_csv(rec, out_dir / rel)
        rows.append(manifest_row(rec, rel))
    return write_manifest(rows, out_dir / MANIFEST_FILE)


def recording_from_text(raw: RawText, **metadata) -> Recording:
    """Parse a canonical CSV already read by :func:`~pipeline.ingest.rawfile.read_raw_text`.

    Parameters
    ----------
    raw : RawText
        The file's text and hash.
    **metadata
        ``Recording`` fields (``recording_id``, ``dataset``, ``subject``, ...).

    Returns
    -------
    Recording
        ``positions`` (n_frames, 25, 3) metres, NaN where state 0; ``states``
        (n_frames, 25) int8; ``extra["n_frames_raw"]`` the data row count.

    Raises
    ------
    InputFileError
        ``malformed``, ``header_only``, ``bad_columns``, ``non_numeric``, ``bad_state``.
    """
    path = raw.path
    frame = parse_csv_text(raw.text, path)
    check_columns(frame, path, canonical_columns())
    time_s = numeric_block(frame, ["time_s"], path)[:, 0]
    coords = numeric_block(frame, coordinate_columns(), path)
    states_f = numeric_block(frame, state_columns(), path)
    n = len(frame)

    bad = ~np.isin(states_f, (NOT_TRACKED, INFERRED, TRACKED))
    if bad.any():
        row, j = (int(v[0]) for v in np.nonzero(bad))
        value = states_f[row, j]
        what = "missing" if np.isnan(value) else f"{value:g}"
        raise InputFileError(
            path,
            f"tracking state {what} in column {KINECT_V2_JOINTS[j]}_state, data row {row + 1} "
            "(must be 0, 1 or 2)",
            "bad_state",
        )
    states = states_f.astype(np.int8)
    positions = coords.reshape(n, len(KINECT_V2_JOINTS), 3)
    positions[states == NOT_TRACKED] = np.nan
    metadata.setdefault("recording_id", path.stem)
    metadata.setdefault("source", "canonical")
    extra = dict(metadata.pop("extra", {}) or {})
    extra.setdefault("n_frames_raw", n)
    return Recording(
        time_s=time_s,
        positions=positions,
        states=states,
        source_path=str(path),
        source_sha256=raw.sha256,
        kinect_version=2,
        extra=extra,
        **metadata,
    )


def read_canonical_csv(
    path: str | Path,
    *,
    recording_id: str | None = None,
    dataset: str = "",
    subject: str = "",
    motion: str = "",
    repetition: int = 0,
    source: str = "canonical",
    max_file_mb: float | None = None,
) -> Recording:
    """Read one canonical CSV recording (no plausibility validation).

    Parameters
    ----------
    path : str or Path
        The CSV file (columns ``canonical_columns()``, any order).
    recording_id : str, optional
        Defaults to the file's stem.
    dataset, subject, motion, repetition, source
        Metadata (normally from the manifest).
    max_file_mb : float, optional
        Refuse larger files (``too_large``).

    Returns
    -------
    Recording
        ``time_s`` (n_frames,) s as written; ``positions`` (n_frames, 25, 3) m,
        NaN where state 0 (whatever the file held); ``states`` (n_frames, 25) int8.

    Raises
    ------
    InputFileError
        File-level problems (see :func:`~pipeline.ingest.rawfile.read_raw_text`)
        and parse problems (see :func:`recording_from_text`).
    """
    raw = read_raw_text(path, max_file_mb)
    return recording_from_text(
        raw,
        recording_id=recording_id or Path(path).stem,
        dataset=dataset,
        subject=subject,
        motion=motion,
        repetition=int(repetition),
        source=source,
    )


def read_manifest(path: str | Path) -> pd.DataFrame:
    """Read a ``manifest.csv``.

    Parameters
    ----------
    path : str or Path
        The manifest (columns ``MANIFEST_COLUMNS``; extra columns are kept).

    Returns
    -------
    DataFrame
        One row per listed recording, all columns ``str`` except ``repetition``
        (int), plus ``resolved_path``: the recording's file, absolute (``path``
        is relative to the manifest's folder).

    Raises
    ------
    InputFileError
        ``manifest_invalid``: unreadable, missing columns, empty ids or paths,
        a non-integer repetition.
    """
    path = Path(path)
    try:
        raw = read_raw_text(path)
    except InputFileError as exc:
        raise InputFileError(path, f"manifest unusable: {exc.reason}", "manifest_invalid") from None
    try:
        frame = pd.read_csv(io.StringIO(raw.text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        message = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise InputFileError(
            path, f"manifest is not valid CSV: {message}", "manifest_invalid"
        ) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in MANIFEST_COLUMNS if c not in frame.columns]
    if missing:
        raise InputFileError(
            path, f"manifest lacks columns: {', '.join(missing)}", "manifest_invalid"
        )
    for col in frame.columns:
        frame[col] = frame[col].astype(str).str.strip()
    for col in ("recording_id", "path"):
        empty = np.flatnonzero((frame[col] == "").to_numpy())
        if empty.size:
            raise InputFileError(
                path, f"manifest row {empty[0] + 1} has an empty {col}", "manifest_invalid"
            )
    rep = pd.to_numeric(frame["repetition"].replace("", "0"), errors="coerce")
    bad = np.flatnonzero((rep.isna() | (rep % 1 != 0)).to_numpy())
    if bad.size:
        raise InputFileError(
            path,
            f"manifest row {bad[0] + 1}: repetition {frame['repetition'].iloc[bad[0]]!r} "
            "is not an integer",
            "manifest_invalid",
        )
    frame["repetition"] = rep.astype(np.int64)
    base = path.resolve().parent
    frame["resolved_path"] = [str((base / p).resolve()) for p in frame["path"]]
    return frame
