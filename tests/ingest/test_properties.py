"""Property tests: random damage to valid files never crashes a batch or loses a ledger row.

Each example writes a batch of two canonical files (one damaged at random, one
good), ingests it, and checks that every manifest row ends in exactly one ledger
row, processed or quarantined with a code and a one-line reason, and that no
unexpected exception was needed to get there (``reader_error`` is the catch-all
for bugs, so it must never appear).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.config import IngestSettings
from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.ingest.sources import ingest_directory
from tests.ingest.skeletons import standing_recording, with_partial_tracking

_GOOD = with_partial_tracking(standing_recording())
_OTHER = standing_recording(recording_id="ok0", seed=1)
PROPERTY = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])

CELLS = st.one_of(
    st.sampled_from(["", "nan", "inf", "-inf", "1e309", "abc", "0x10", " ", "3", "-1", "2.5e3", '"', "1,2"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=6),
)  # fmt: skip


def _text(rec) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        return write_canonical_csv(rec, Path(tmp) / "x.csv").read_text()


GOOD_TEXT = _text(_GOOD)
OTHER_BYTES = _text(_OTHER).encode()
GOOD_LINES = GOOD_TEXT.splitlines()


def _ingest_batch(damaged: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw"
        raw.mkdir()
        (raw / "rec001.csv").write_bytes(damaged)
        (raw / "ok0.csv").write_bytes(OTHER_BYTES)
        rows = [manifest_row(_GOOD, "rec001.csv"), manifest_row(_OTHER, "ok0.csv")]
        write_manifest(rows, raw / "manifest.csv")
        recs, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert sorted(ledger["recording_id"]) == ["ok0", "rec001"], "a ledger row was lost"
    good = ledger[ledger["recording_id"] != "rec001"]
    assert (good["status"] == "processed").all(), "damage to one file must not touch the others"
    row = ledger[ledger["recording_id"] == "rec001"].iloc[0]
    assert row["status"] in ("processed", "quarantined")
    if row["status"] == "quarantined":
        assert row["reason_code"] and row["reason"], "quarantined without a reason"
        assert row["reason_code"] != "reader_error", row["reason"]
        assert "\n" not in row["reason"]
    else:
        assert (
            row["reason_code"] == "" and len([r for r in recs if r.recording_id == "rec001"]) == 1
        )


def _join(lines: list[str]) -> bytes:
    return ("\n".join(lines) + "\n").encode("utf-8")


@PROPERTY
@given(st.lists(st.integers(1, len(GOOD_LINES) - 1), max_size=40))
def test_deleting_rows(drop):
    keep = [ln for i, ln in enumerate(GOOD_LINES) if i not in set(drop)]
    _ingest_batch(_join(keep))


@PROPERTY
@given(st.lists(st.tuples(st.integers(0, len(GOOD_LINES) - 1), st.integers(1, 5)), max_size=8))
def test_duplicating_rows(dups):
    lines = list(GOOD_LINES)
    for index, times in sorted(dups, reverse=True):
        lines[index + 1 : index + 1] = [lines[index]] * times
    _ingest_batch(_join(lines))


@PROPERTY
@given(
    st.lists(
        st.tuples(st.integers(0, len(GOOD_LINES) - 1), st.integers(0, 100), CELLS),
        min_size=1,
        max_size=6,
    )
)
def test_changing_cells(edits):
    lines = [ln.split(",") for ln in GOOD_LINES]
    for row, col, value in edits:
        lines[row][col % len(lines[row])] = value
    _ingest_batch(_join([",".join(cells) for cells in lines]))


@PROPERTY
@given(st.integers(0, len(GOOD_TEXT.encode())), st.integers(0, 400))
def test_cutting_bytes(start, length):
    data = GOOD_TEXT.encode()
    _ingest_batch(data[:start] + data[start + length :])


@PROPERTY
@given(st.integers(0, len(GOOD_TEXT.encode())))
def test_truncating(at):
    _ingest_batch(GOOD_TEXT.encode()[:at])


@PROPERTY
@given(st.integers(0, len(GOOD_TEXT.encode())), st.binary(min_size=1, max_size=16))
def test_inserting_bytes(at, junk):
    data = GOOD_TEXT.encode()
    _ingest_batch(data[:at] + junk + data[at:])
