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
from typing import Any

import numpy as np
import pandas as pd

from pipeline.atomic import write_with_atomic
from pipeline.errors import InputFileError
from pipeline.ingest.fastcsv import numeric_columns
from pipeline.ingest.rawfile import RawText, check_line_count, read_raw_text
from pipeline.joints import INFERRED, JOINT_INDEX, KINECT_V2_JOINTS, NOT_TRACKED, TRACKED
from pipeline.layout import MANIFEST_FILE
from pipeline.recording import Recording

MANIFEST_COLUMNS: tuple[str, ...] = (
    "recording_id", "path", "dataset", "subject", "motion", "repetition", "source",
)  # fmt: skip
#: Values of the optional ``sensor`` manifest column ("" = detect from the file).
SENSORS: tuple[str, ...] = ("kinect_v1", "kinect_v2")
#: Kinect v2 joints a Kinect v1 sensor does not have: a canonical file in which none
#: of them is ever tracked was made from a v1 recording.
V2_ONLY_JOINTS: tuple[str, ...] = ("Neck", "HandTipLeft", "HandTipRight", "ThumbLeft", "ThumbRight")
_V2_ONLY_IDX = np.array([KINECT_V2_JOINTS.index(j) for j in V2_ONLY_JOINTS])


def canonical_columns() -> list[str]:
    """Return the canonical CSV header, in order."""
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


#: The order :func:`recording_from_text` reads the columns in: time, coordinates, states.
_READ_ORDER: tuple[str, ...] = ("time_s", *coordinate_columns(), *state_columns())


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
    """Return the manifest row describing ``rec`` stored at ``relative_path``."""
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


def detect_kinect_version(
    states: np.ndarray, sensor: str = "", positions: np.ndarray | None = None
) -> int:
    """Return the Kinect version a canonical file was recorded with.

    Parameters
    ----------
    states : ndarray, shape (n_frames, 25), int
        Tracking states.
    sensor : str
        The manifest's ``sensor`` (``"kinect_v1"``, ``"kinect_v2"``, or "" to detect).
    positions : ndarray, shape (n_frames, 25, 3), optional
        Lets a file written by this project's v1 adapters (Neck = ShoulderCenter,
        i.e. equal to SpineShoulder) be recognised too.

    Returns
    -------
    int
        1 when ``sensor`` says so, or (undeclared) when none of ``V2_ONLY_JOINTS``
        is ever tracked or inferred — or only Neck is, as a copy of SpineShoulder; else 2.
    """
    if sensor:
        return 1 if sensor == "kinect_v1" else 2
    never = (states[:, _V2_ONLY_IDX] == NOT_TRACKED).all(axis=0)
    if never.all():
        return 1
    if positions is None or not never[1:].all():
        return 2
    neck, top = JOINT_INDEX["Neck"], JOINT_INDEX["SpineShoulder"]
    both = (states[:, neck] != NOT_TRACKED) & (states[:, top] != NOT_TRACKED)
    copied = both.any() and np.allclose(positions[both, neck], positions[both, top], atol=1e-4)
    return 1 if copied else 2


def as_kinect_v1(positions: np.ndarray, states: np.ndarray) -> None:
    """Fill ``Neck`` from ``SpineShoulder`` (v1 ``ShoulderCenter``) in place, as the v1 adapters do.

    Only frames where the file's own Neck is not tracked are filled.
    """
    neck, top = JOINT_INDEX["Neck"], JOINT_INDEX["SpineShoulder"]
    fill = states[:, neck] == NOT_TRACKED
    positions[fill, neck] = positions[fill, top]
    states[fill, neck] = states[fill, top]


def _tracking_states(states_f: np.ndarray, path: Path) -> np.ndarray:
    """Return the state columns as int8, shape (n_frames, 25), after checking each is 0, 1 or 2.

    Raises
    ------
    InputFileError
        ``bad_state``, naming the first bad cell.
    """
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
    return states_f.astype(np.int8)


def recording_from_text(
    raw: RawText, sensor: str = "", max_frames: int | None = None, **metadata: Any
) -> Recording:
    """Parse a canonical CSV already read by :func:`~pipeline.ingest.rawfile.read_raw_text`.

    Parameters
    ----------
    raw : RawText
        The file's text and hash.
    sensor : str
        ``"kinect_v1"``, ``"kinect_v2"`` or "" (detect: see :func:`detect_kinect_version`).
        A v1 file gets ``kinect_version`` 1 (the v1 pelvis frame downstream) and
        its Neck filled from SpineShoulder.
    max_frames : int, optional
        Refuse longer files before parsing (``too_long``).
    **metadata
        ``Recording`` fields (``recording_id``, ``dataset``, ``subject``, ...).

    Returns
    -------
    Recording
        ``positions`` (n_frames, 25, 3) metres, NaN where state 0; ``states``
        (n_frames, 25) int8; ``extra["n_frames_raw"]`` the data row count,
        ``extra["n_partial_rows_dropped"]`` (0 or 1), ``extra["sensor"]``.

    Raises
    ------
    InputFileError
        ``malformed``, ``header_only``, ``bad_columns``, ``non_numeric``, ``bad_state``.
    """
    path = raw.path
    check_line_count(raw, max_frames)
    # fast for a clean table, pandas' careful path (and its errors) otherwise
    block, n_partial = numeric_columns(raw.text, path, _READ_ORDER)
    n, n_c = block.shape[0], 3 * len(KINECT_V2_JOINTS)
    time_s, coords, states_f = block[:, 0], block[:, 1 : 1 + n_c], block[:, 1 + n_c :]

    states = _tracking_states(states_f, path)
    positions = coords.reshape(n, len(KINECT_V2_JOINTS), 3)
    positions[states == NOT_TRACKED] = np.nan
    version = detect_kinect_version(states, sensor, positions)
    if version == 1:
        as_kinect_v1(positions, states)
    metadata.setdefault("recording_id", path.stem)
    metadata.setdefault("source", "canonical")
    extra = dict(metadata.pop("extra", {}) or {})
    extra.setdefault("n_frames_raw", n)
    extra["n_partial_rows_dropped"] = int(n_partial)
    extra["sensor"] = f"kinect_v{version}"
    return Recording(
        time_s=time_s,
        positions=positions,
        states=states,
        source_path=str(path),
        source_sha256=raw.sha256,
        kinect_version=version,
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
    sensor: str = "",
    max_frames: int | None = None,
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
    sensor : str
        The manifest's ``sensor`` ("" = detect; see :func:`recording_from_text`).
    max_frames : int, optional
        Refuse files with more frames, before parsing (``too_long``).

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
        sensor=sensor,
        max_frames=max_frames,
        recording_id=recording_id or Path(path).stem,
        dataset=dataset,
        subject=subject,
        motion=motion,
        repetition=int(repetition),
        source=source,
    )


def outside_root(path: str | Path, root: str | Path) -> Path | None:
    """Return the resolved ``path`` when it lies outside ``root`` (both with symlinks resolved), else None."""
    resolved = Path(path).resolve()
    return None if resolved.is_relative_to(Path(root).resolve()) else resolved


def unsafe_name(name: str) -> str | None:
    r"""Say why ``name`` cannot be used in an output path (ids and labels name files and folders).

    Returns None for a safe name: no ``/`` or ``\``, not ``.`` or ``..``, no control
    characters. (Empty is not judged here.)
    """
    if "/" in name or "\\" in name:
        return "contains a path separator (it names output files)"
    if name.strip() in (".", ".."):
        return "is a relative folder name (it names output files)"
    if any(ord(c) < 32 for c in name):
        return "contains control characters"
    return None


def manifest_row_problem(
    row: dict,
    raw_dir: str | Path,
    where: str,
    *,
    allow_outside_raw: bool = False,
    classes: Sequence[str] = (),
) -> tuple[str, str] | None:
    """Why a manifest row cannot be ingested, before its file is opened.

    Parameters
    ----------
    row : dict
        A row of :func:`read_manifest` (``path``, ``resolved_path``, ``subject``,
        ``motion``, optional ``sensor``).
    raw_dir : str or Path
        The raw folder the manifest must stay inside.
    where : str
        E.g. ``"manifest.csv row 3"``, for the reason.
    allow_outside_raw : bool
        ``--allow-outside-raw``: accept files outside ``raw_dir``.
    classes : sequence of str
        ``ingest.classes``: the allowed labels (empty = any).

    Returns
    -------
    (code, reason) or None
        ``path_outside_raw``, ``unsafe_name``, ``missing_subject``, ``missing_label``,
        ``unknown_label`` or ``bad_sensor``.
    """
    outside = outside_root(row["resolved_path"], raw_dir)
    if outside is not None and not allow_outside_raw:
        return "path_outside_raw", (
            f"{where} points outside the raw folder {Path(raw_dir).resolve()}: {row['path']} "
            f"resolves to {outside} (pass --allow-outside-raw to read it anyway)"
        )
    for key in ("recording_id", "dataset", "subject", "motion"):
        if (problem := unsafe_name(str(row.get(key, "")))) is not None:
            return "unsafe_name", f"{where}: {key} {row.get(key)!r} {problem}"
    if not str(row.get("subject", "")).strip():
        return "missing_subject", f"{where} has an empty subject id (subject-wise splits need one)"
    motion = str(row.get("motion", "")).strip()
    if not motion:
        return "missing_label", f"{where} has an empty motion (the recording's class label)"
    if classes and motion not in classes:
        shown = ", ".join(list(classes)[:8]) + (", …" if len(classes) > 8 else "")
        return "unknown_label", (
            f"{where}: motion {motion!r} is not in the class list (ingest.classes: {shown})"
        )
    sensor = str(row.get("sensor", "") or "").strip()
    if sensor not in ("", *SENSORS):
        return "bad_sensor", f"{where}: sensor {sensor!r} must be kinect_v1, kinect_v2 or empty"
    return None


def _checked_manifest_rows(frame: pd.DataFrame, path: Path) -> pd.Series:
    """Check the manifest rows; their repetitions as int64 (empty = 0).

    Raises
    ------
    InputFileError
        ``manifest_invalid``: an empty ``recording_id`` or ``path``, or a repetition that
        is not an integer.
    """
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
    return rep.astype(np.int64)


def read_manifest(path: str | Path) -> pd.DataFrame:
    """Read a ``manifest.csv``.

    Parameters
    ----------
    path : str or Path
        The manifest (columns ``MANIFEST_COLUMNS``, an optional ``sensor``
        column; extra columns are kept).

    Returns
    -------
    DataFrame
        One row per listed recording, all columns ``str`` except ``repetition``
        (int), plus ``resolved_path``: the recording's file, absolute with links
        resolved (``path`` is relative to the manifest's folder), and ``sensor``
        ("" when the manifest has no such column).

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
    frame["repetition"] = _checked_manifest_rows(frame, path)
    if "sensor" not in frame.columns:
        frame["sensor"] = ""
    base = path.resolve().parent
    frame["resolved_path"] = [str((base / p).resolve()) for p in frame["path"]]
    return frame
