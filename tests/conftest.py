"""Shared test fixtures.

* ``DATASETS_DIR`` / ``datasets_dir``: the real Kinect datasets beside the project
  (``../shared/datasets``, or ``$KINECT_NAO_DATASETS``). Tests that need them skip
  with a clear message when the folder is absent (a user's fresh clone); CI has it.
* Prefect state goes to a temporary ``PREFECT_HOME`` (set before Prefect is imported).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATASETS_DIR = Path(
    os.environ.get("KINECT_NAO_DATASETS", ROOT.parent / "shared" / "datasets")
).resolve()

# Prefect: never touch the user's ~/.prefect from tests.
_PREFECT_HOME = tempfile.mkdtemp(prefix="kinect-nao-prefect-")
os.environ.setdefault("PREFECT_HOME", _PREFECT_HOME)
os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
os.environ.setdefault("PREFECT_SERVER_DATABASE_TIMEOUT", "60")
# Keep torch from oversubscribing the 2-core machines.
os.environ.setdefault("OMP_NUM_THREADS", "1")


def require_dataset(name: str) -> Path:
    """Return ``DATASETS_DIR / name`` or skip the calling test with a clear message."""
    path = DATASETS_DIR / name
    if not path.is_dir():
        pytest.skip(f"real dataset {name!r} not found at {path} (../shared/datasets is absent)")
    return path


@pytest.fixture(scope="session")
def datasets_dir() -> Path:
    """The real datasets folder (skips when absent)."""
    if not DATASETS_DIR.is_dir():
        pytest.skip(f"../shared/datasets not found at {DATASETS_DIR}")
    return DATASETS_DIR


@pytest.fixture(scope="session")
def kinder_gator_dir() -> Path:
    return require_dataset("kinder_gator")


@pytest.fixture(scope="session")
def utkinect_dir() -> Path:
    return require_dataset("utkinect")


@pytest.fixture(scope="session")
def irds_dir() -> Path:
    return require_dataset("irds")
