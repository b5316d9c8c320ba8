"""A fast path for clean, all-numeric comma-separated tables (the common case).

Parsing a short Kinect CSV through ``pandas.read_csv`` and label-based column
selection costs several milliseconds per file, most of it per-call overhead that
dominates on recordings of 50–200 frames. :func:`fast_numeric_table` parses a
*clean* table directly with ``str.split`` and one ``numpy`` conversion and returns
``None`` for anything it does not handle, so the caller falls back to the full,
careful pandas path (:mod:`pipeline.ingest.tables`), which produces the precise
error (reason code and message) for a bad file. The fast path never accepts a
table the pandas path would refuse, and gives the same numbers for every table
it accepts (``tests/ingest/test_fastcsv.py`` checks both).

Clean means: comma-delimited; the header holds exactly the wanted columns (any
order, no repeats, no extra or unnamed columns, no spaces); every data
line has as many fields as the header, except a partial *last* line (dropped and
counted, the same policy as :func:`~pipeline.ingest.tables.split_partial_last_line`);
every cell is a plain decimal number (digits, sign, point, exponent), or empty
(NaN); ``nan``/``inf`` spellings, spaces or quotes take the careful path.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pipeline.ingest.tables import (
    PARTIAL_ROWS_KEY,
    check_columns,
    delimiter_problem,
    numeric_block,
    parse_csv_text,
    split_partial_last_line,
)

#: Characters a clean numeric body may hold (fields joined by commas): digits, signs,
#: decimal points, exponents. Anything else (spaces, quotes, "nan", "inf", "1_000")
#: goes the careful way, so the fast path never reads a cell pandas would not.
_NUMERIC_BODY = re.compile(r"[0-9eE+\-.,]*")


def _to_float(fields: list[str]) -> np.ndarray | None:
    try:
        return np.array(fields, dtype=np.float64)
    except ValueError:
        pass
    try:  # empty cells (a not-tracked joint) are NaN, as in the pandas path
        return np.array([f or "nan" for f in fields], dtype=np.float64)
    except ValueError:  # e.g. "1e", "1.2.3": the pandas path names the cell
        return None


def fast_numeric_table(text: str, columns: Sequence[str]) -> tuple[np.ndarray, int] | None:
    """Parse a clean CSV table with a header row into a float64 block.

    Parameters
    ----------
    text : str
        The file's content (LF or CRLF line endings; blank lines are ignored).
    columns : sequence of str
        The columns wanted, in the order wanted; the header must hold exactly these.

    Returns
    -------
    (values, n_partial) or None
        ``values``: ndarray, shape (n_rows, len(columns)), float64 (empty cells NaN);
        ``n_partial``: 1 when a partial last line was dropped, else 0. ``None`` when
        the table is not clean (see the module docstring): parse it the careful way.
    """
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if len(lines) < 2 or delimiter_problem(lines[0]) is not None:
        return None
    header = lines[0].split(",")
    if len(header) != len(columns) or len(set(header)) != len(header) or set(header) != set(columns):
        return None
    n_fields = np.fromiter((ln.count(",") + 1 for ln in lines), dtype=np.int64, count=len(lines))
    lines, n_fields, n_partial = split_partial_last_line(lines, n_fields)
    if len(lines) < 2 or np.any(n_fields[1:] != n_fields[0]):
        return None
    body = ",".join(lines[1:])
    if _NUMERIC_BODY.fullmatch(body) is None:
        return None
    values = _to_float(body.split(","))
    if values is None:
        return None
    block = values.reshape(len(lines) - 1, len(header))
    order = {name: i for i, name in enumerate(header)}
    return block[:, [order[c] for c in columns]], n_partial


def numeric_columns(text: str, path: str | Path, columns: Sequence[str]) -> tuple[np.ndarray, int]:
    """Read the wanted columns of a CSV table as one float64 block: fast when clean, careful otherwise.

    Parameters
    ----------
    text : str
        The file's content.
    path : str or Path
        The file, for error messages.
    columns : sequence of str
        The columns the table must hold (exactly these, any order), in the order wanted.

    Returns
    -------
    values : ndarray, shape (n_rows, len(columns)), float64
        Empty cells NaN.
    n_partial : int
        1 when a partial last line was dropped, else 0.

    Raises
    ------
    InputFileError
        From the careful path (:func:`~pipeline.ingest.tables.parse_csv_text`,
        :func:`~pipeline.ingest.tables.check_columns`,
        :func:`~pipeline.ingest.tables.numeric_block`): ``empty``, ``wrong_delimiter``,
        ``malformed``, ``header_only``, ``bad_columns``, ``non_numeric``.
    """
    fast = fast_numeric_table(text, columns)
    if fast is not None:
        return fast
    frame = parse_csv_text(text, path)
    check_columns(frame, path, columns)
    return numeric_block(frame, columns, path), int(frame.attrs.get(PARTIAL_ROWS_KEY, 0))
