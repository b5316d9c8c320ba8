"""File-level checks shared by every reader: exists, size, bytes, text, hash.

Each raw file is read once into memory (Kinect skeleton files are small: the
largest real ones are ~1 MB), hashed from those bytes and decoded as text, so
the parsers never touch the disk again.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.errors import InputFileError
from pipeline.recording import Recording

#: Bytes inspected for NUL bytes (a text file never holds one).
_SNIFF_BYTES = 8192


@dataclass(frozen=True)
class RawText:
    """A raw file's decoded text and provenance.

    Attributes
    ----------
    path : Path
        The file.
    text : str
        Its content, decoded as UTF-8 (a byte-order mark is dropped).
    sha256 : str
        SHA-256 hex digest of its bytes.
    n_bytes : int
        Its size in bytes.
    """

    path: Path
    text: str
    sha256: str
    n_bytes: int


def read_raw_text(path: str | Path, max_file_mb: float | None = None) -> RawText:
    """Read a raw recording file as text, refusing what cannot be a recording.

    Parameters
    ----------
    path : str or Path
        The file.
    max_file_mb : float, optional
        Files larger than this many MiB are refused before they are read.

    Returns
    -------
    RawText

    Raises
    ------
    InputFileError
        ``file_missing`` (no such file), ``unreadable`` (a folder, no permission,
        I/O error), ``too_large``, ``empty`` (0 bytes or only whitespace) or
        ``binary`` (NUL bytes or not UTF-8 text).
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError(path, "file not found", "file_missing")
    if not path.is_file():
        raise InputFileError(path, "not a regular file", "unreadable")
    try:
        size = path.stat().st_size
        if max_file_mb is not None and size > max_file_mb * 1024 * 1024:
            raise InputFileError(
                path,
                f"file is {size / 1024 / 1024:.3g} MiB, over the {max_file_mb:g} MiB limit "
                "(ingest.max_file_mb)",
                "too_large",
            )
        data = path.read_bytes()
    except OSError as exc:
        raise InputFileError(
            path, f"cannot read file: {exc.strerror or exc}", "unreadable"
        ) from None
    if not data.strip():
        raise InputFileError(path, "file is empty", "empty")
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise InputFileError(path, "UTF-16 text (byte-order mark): save it as UTF-8", "binary")
    if b"\x00" in data[:_SNIFF_BYTES]:
        raise InputFileError(path, "binary file (NUL bytes), not a text recording", "binary")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(
            path, f"not UTF-8 text (undecodable byte at offset {exc.start})", "binary"
        ) from None
    return RawText(path=path, text=text, sha256=hashlib.sha256(data).hexdigest(), n_bytes=len(data))


def check_line_count(raw: RawText, max_frames: int | None) -> None:
    """Refuse a file with more lines than ``max_frames`` + 1 before it is parsed (``too_long``).

    Counting newlines is cheap; parsing a 100,000-line table is not.

    Raises
    ------
    InputFileError
        ``too_long``.
    """
    if max_frames is None:
        return
    n_lines = raw.text.count("\n")
    if n_lines > max_frames + 1:
        raise InputFileError(
            raw.path,
            f"{n_lines} lines, more than {max_frames} frames (ingest.max_frames): a session, "
            "not one motion — split it into one file per motion",
            "too_long",
        )


def time_origin_ms(stamps_ms: np.ndarray) -> float:
    """Return the time origin of a recording: its first timestamp, or 0 when that one is missing.

    Parameters
    ----------
    stamps_ms : numpy.ndarray, shape (n_frames,)
        Raw timestamps, milliseconds.

    Returns
    -------
    float
        ``stamps_ms[0]`` if finite, else 0.0 (milliseconds).
    """
    return float(stamps_ms[0]) if np.isfinite(stamps_ms[0]) else 0.0


def match_file_name(pattern: re.Pattern[str], path: Path, form: str) -> re.Match[str]:
    """Match a raw file's name against its dataset's naming pattern.

    Parameters
    ----------
    pattern : compiled regular expression
        Matched against ``path.name``.
    path : Path
        The raw file.
    form : str
        The naming pattern in words, for the error (e.g. ``<Subject>_<Date>_....txt``).

    Raises
    ------
    InputFileError
        ``bad_filename`` ("file name does not match <form>") when the name does not match.
    """
    match = pattern.match(path.name)
    if match is None:
        raise InputFileError(path, f"file name does not match {form}", "bad_filename")
    return match


def raw_recording(
    path: str | Path,
    sha256: str,
    meta: dict[str, Any],
    *,
    time_s: np.ndarray,
    positions: np.ndarray,
    states: np.ndarray,
    dataset: str,
    source: str,
    kinect_version: int,
    extra: dict[str, Any],
) -> Recording:
    """Assemble a :class:`Recording` from a parsed raw file (one construction for every reader).

    Parameters
    ----------
    path : str or Path
        The raw file (``source_path`` is ``str(path)``).
    sha256 : str
        SHA-256 hex digest of its bytes.
    meta : dict
        ``recording_id``, ``subject``, ``motion``, ``repetition`` and optionally
        ``extra`` (parsed from the file name); not modified.
    time_s : numpy.ndarray, shape (n_frames,)
        Seconds since the first frame.
    positions : numpy.ndarray, shape (n_frames, 25, 3)
        Joint positions, metres (NaN where not tracked).
    states : numpy.ndarray, shape (n_frames, 25), int8
        Tracking states.
    dataset, source : str
        Dataset name and source format.
    kinect_version : int
        1 or 2.
    extra : dict
        Reader facts, appended after ``meta["extra"]`` (keys in this order).

    Returns
    -------
    Recording
    """
    fields = dict(meta)
    info = dict(fields.pop("extra", {}))
    info.update(extra)
    return Recording(
        time_s=time_s,
        positions=positions,
        states=states,
        dataset=dataset,
        source=source,
        source_path=str(path),
        source_sha256=sha256,
        kinect_version=kinect_version,
        extra=info,
        **fields,
    )
