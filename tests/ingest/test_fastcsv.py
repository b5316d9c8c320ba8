"""The fast CSV path reads clean tables exactly as the pandas path does, and only those."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import InputFileError
from pipeline.ingest.fastcsv import fast_numeric_table, numeric_columns
from pipeline.ingest.tables import check_columns, numeric_block, parse_csv_text

COLS = ["t", "a", "b"]


def careful(text: str) -> np.ndarray:
    frame = parse_csv_text(text, "x.csv")
    check_columns(frame, "x.csv", COLS)
    return numeric_block(frame, COLS, "x.csv")


@pytest.mark.parametrize(
    "text",
    [
        "t,a,b\n0,1.5,-2e-3\n0.033,,4\n",
        "b,t,a\r\n1,2,3\r\n4,5,6\r\n",  # any column order, CRLF
        "t,a,b\n0,1,2\n\n0.1,3,4\n0.2,5\n",  # blank line, partial last line
        "t,a,b\n+1,.5,1.\n",
    ],
)
def test_fast_path_equals_the_pandas_path(text):
    fast = fast_numeric_table(text, COLS)
    assert fast is not None
    values, n_partial = fast
    np.testing.assert_array_equal(values, careful(text))
    assert n_partial == (1 if text.endswith("0.2,5\n") else 0)


@pytest.mark.parametrize(
    "text",
    [
        "t,a,b\n0,1,x\n",  # non-numeric
        "t,a,b\n0,nan,1\n",  # a spelled-out NaN: the careful path decides
        "t,a,b\n0, 1,2\n",  # a space
        "t,a,b,c\n0,1,2,3\n",  # an extra column
        "t,a,a\n0,1,2\n",  # a repeated column
        "t;a;b\n0;1;2\n",  # wrong delimiter
        "t,a,b\n0,1\n0,1,2\n",  # short line not last
        "t,a,b\n",  # header only
        "t,a,b\n1e,2,3\n",  # not a number
    ],
)
def test_anything_unusual_takes_the_careful_path(text):
    assert fast_numeric_table(text, COLS) is None


def test_numeric_columns_keeps_the_careful_errors():
    with pytest.raises(InputFileError) as exc:
        numeric_columns("t,a,b\n0,1,x\n", "x.csv", COLS)
    assert exc.value.code == "non_numeric"
    with pytest.raises(InputFileError) as exc:
        numeric_columns("t,a\n0,1\n", "x.csv", COLS)
    assert exc.value.code == "bad_columns"
    values, n_partial = numeric_columns("t,a,b\n0,NaN,1\n", "x.csv", COLS)
    assert np.isnan(values[0, 1]) and n_partial == 0
