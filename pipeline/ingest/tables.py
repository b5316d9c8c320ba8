"""Parsing delimited text into numeric tables with errors a user can act on."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.errors import InputFileError


def _short_list(names: Sequence[str], limit: int = 6) -> str:
    shown = ", ".join(names[:limit])
    return f"{shown}, … ({len(names)} in all)" if len(names) > limit else shown


#: Delimiters a user may have saved a table with, and their names for the reason.
_OTHER_DELIMITERS: tuple[tuple[str, str], ...] = ((";", "semicolon"), ("\t", "tab"), ("|", "pipe"))
#: Pandas' attrs key holding the number of partial trailing lines dropped.
PARTIAL_ROWS_KEY = "n_partial_rows_dropped"


def delimiter_problem(header: str) -> str | None:
    """Return a one-line reason when a header line is delimited by something else than commas.

    Parameters
    ----------
    header : str
        The first line of the file.

    Returns
    -------
    str or None
        E.g. ``"semicolon-delimited; this format is comma-separated"``; None when
        commas dominate (or no other delimiter is present).
    """
    commas = header.count(",")
    for sep, name in _OTHER_DELIMITERS:
        if header.count(sep) >= 2 and header.count(sep) > commas:
            return f"{name}-delimited; this format is comma-separated"
    return None


def split_partial_last_line(
    lines: list[str], n_fields: np.ndarray
) -> tuple[list[str], np.ndarray, int]:
    """Drop a last data line that has fewer fields than the header (a file cut while written).

    The policy, the same for every comma-separated reader: only the *last* line
    may be partial; it is dropped and counted (``n_partial_rows_dropped`` in the
    ledger). A short line anywhere else is ``malformed``.

    Parameters
    ----------
    lines : list of str
        Non-blank lines, header first.
    n_fields : ndarray, shape (len(lines),), int
        Field count of each line.

    Returns
    -------
    lines, n_fields, n_dropped : list of str, ndarray, int
    """
    if len(lines) >= 2 and n_fields[-1] < n_fields[0]:
        return lines[:-1], n_fields[:-1], 1
    return lines, n_fields, 0


def parse_csv_text(text: str, path: str | Path) -> pd.DataFrame:
    """Parse CSV text with a header row into a DataFrame (types inferred).

    Every data row must have as many fields as the header (Kinect CSVs hold no
    quoted commas, so fields are counted by commas), except a partial last line
    (see :func:`split_partial_last_line`), which is dropped and counted in
    ``frame.attrs["n_partial_rows_dropped"]``. CRLF line endings are accepted.

    Parameters
    ----------
    text : str
        The file's content.
    path : str or Path
        The file, for error messages.

    Raises
    ------
    InputFileError
        ``wrong_delimiter`` (a semicolon-, tab- or pipe-delimited table),
        ``malformed`` (a row with more or fewer fields than the header, a parse
        error) or ``header_only`` (a header but no data rows).
    """
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise InputFileError(path, "file is empty", "empty")
    if (problem := delimiter_problem(lines[0])) is not None:
        raise InputFileError(path, problem, "wrong_delimiter")
    n_fields = np.fromiter((ln.count(",") + 1 for ln in lines), dtype=np.int64, count=len(lines))
    lines, n_fields, n_partial = split_partial_last_line(lines, n_fields)
    if len(lines) == 1:
        raise InputFileError(path, "header only, no frames", "header_only")
    wrong = np.flatnonzero(n_fields[1:] != n_fields[0])
    if wrong.size:
        row = int(wrong[0])
        raise InputFileError(
            path,
            f"malformed CSV: data row {row + 1} has {n_fields[row + 1]} fields, "
            f"the header has {n_fields[0]}",
            "malformed",
        )
    try:
        # Fields were counted by commas: no quoting, so a stray quote cannot merge fields.
        frame = pd.read_csv(
            io.StringIO("\n".join(lines)),
            skipinitialspace=True,
            index_col=False,
            quoting=csv.QUOTE_NONE,
        )
    except pd.errors.EmptyDataError:
        raise InputFileError(path, "file is empty", "empty") from None
    except (pd.errors.ParserError, ValueError, UnicodeError) as exc:
        message = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise InputFileError(path, f"malformed CSV: {message}", "malformed") from None
    if len(frame) == 0:
        raise InputFileError(path, "header only, no frames", "header_only")
    frame.attrs[PARTIAL_ROWS_KEY] = n_partial
    return frame


def check_columns(
    frame: pd.DataFrame,
    path: str | Path,
    required: Sequence[str],
    allowed: Iterable[str] = (),
) -> None:
    """Check that ``frame`` has every required column and nothing unexpected.

    Parameters
    ----------
    frame : DataFrame
        The parsed table.
    path : str or Path
        The file, for error messages.
    required : sequence of str
        Columns that must be present (any order).
    allowed : iterable of str
        Extra columns that may be present. Columns pandas names ``Unnamed: <i>``
        (an empty header cell, e.g. a trailing comma) are allowed when empty.

    Raises
    ------
    InputFileError
        ``bad_columns``, naming the missing, repeated or unexpected columns.
    """
    cols = [str(c) for c in frame.columns]
    allowed_set = set(required) | set(allowed)

    def repeat_of(col: str) -> str | None:
        # pandas renames a repeated header cell "A" to "A.1", "A.2", ...
        base, _, suffix = col.rpartition(".")
        return base if suffix.isdigit() and base in allowed_set else None

    missing = [c for c in required if c not in cols]
    repeated = sorted({b for c in cols if c not in allowed_set and (b := repeat_of(c))})
    unexpected = [
        c
        for c in cols
        if c not in allowed_set
        and repeat_of(c) is None
        and not (c.startswith("Unnamed: ") and frame[c].isna().all())
    ]
    problems = []
    if missing:
        problems.append(f"missing columns: {_short_list(missing)}")
    if repeated:
        problems.append(f"repeated columns: {_short_list(repeated)}")
    if unexpected:
        problems.append(f"unexpected columns: {_short_list(unexpected)}")
    if problems:
        raise InputFileError(path, "; ".join(problems), "bad_columns")


def numeric_block(frame: pd.DataFrame, columns: Sequence[str], path: str | Path) -> np.ndarray:
    """Return the given columns as one float64 array, refusing non-numeric cells.

    Empty cells become NaN (they are allowed: a not-tracked joint may be empty).
    ``inf``/``-inf`` are kept (the validator decides whether they are used).

    Parameters
    ----------
    frame : DataFrame
        The parsed table (types inferred by pandas).
    columns : sequence of str
        Columns to convert, in the order wanted.
    path : str or Path
        The file, for error messages.

    Returns
    -------
    ndarray, shape (n_rows, len(columns)), float64

    Raises
    ------
    InputFileError
        ``non_numeric``, naming the first offending cell (column, 1-based data row).
    """
    sub = frame.loc[:, list(columns)]
    non_numeric = [
        c
        for c, dt in zip(columns, sub.dtypes, strict=True)
        if not pd.api.types.is_numeric_dtype(dt)
    ]
    bad_cols = [c for c in non_numeric if not sub[c].isna().all()]
    if bad_cols:
        for col in bad_cols:
            raw = sub[col]
            coerced = pd.to_numeric(raw, errors="coerce")
            blank = raw.isna() | (raw.astype(str).str.strip() == "")
            bad = coerced.isna() & ~blank
            if bad.any():
                row = int(np.flatnonzero(bad.to_numpy())[0])
                value = str(raw.iloc[row])
                if len(value) > 30:
                    value = value[:27] + "..."
                raise InputFileError(
                    path,
                    f"non-numeric value {value!r} in column {col}, data row {row + 1}",
                    "non_numeric",
                )
    if non_numeric:
        sub = sub.apply(pd.to_numeric, errors="coerce")
    return sub.to_numpy(dtype=np.float64, na_value=np.nan)
