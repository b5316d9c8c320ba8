"""Fixtures for the ingest tests: settings, a plausible recording, a canonical folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.config import IngestSettings
from pipeline.ingest.canonical import write_recordings
from pipeline.recording import Recording
from tests.ingest.skeletons import standing_recording, with_partial_tracking


@pytest.fixture
def settings() -> IngestSettings:
    return IngestSettings()


@pytest.fixture
def good_recording() -> Recording:
    """Plausible v2 recording with a few inferred / not-tracked joints."""
    return with_partial_tracking(standing_recording())


@pytest.fixture
def canonical_dir(tmp_path: Path, good_recording: Recording) -> Path:
    """A folder with one good canonical CSV and its manifest."""
    write_recordings([good_recording], tmp_path / "raw")
    return tmp_path / "raw"
