"""Fixtures for the reliability tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.ingest.canonical import write_recordings
from tests.ingest.skeletons import standing_recording


@pytest.fixture
def canonical_raw(tmp_path: Path) -> Path:
    """A raw folder with three good canonical recordings."""
    recs = [standing_recording(recording_id=f"r{i}", seed=i) for i in range(3)]
    write_recordings(recs, tmp_path / "raw")
    return tmp_path / "raw"
