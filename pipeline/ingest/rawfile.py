"""File-level checks shared by every reader: exists, size, bytes, text, hash.

Each raw file is read once into memory (Kinect skeleton files are small: the
largest real ones are ~1 MB), hashed from those bytes and decoded as text, so
the parsers never touch the disk again.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import InputFileError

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
