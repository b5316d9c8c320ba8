"""Prefect test harness (session-scoped, temporary PREFECT_HOME set in tests/conftest.py)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from pipeline.config import Settings, load_settings


@pytest.fixture(scope="session")
def prefect_harness() -> Iterator[None]:
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=120):
        yield


def tiny_settings(root: Path, **training) -> Settings:
    """Settings with every path under ``root`` and a small, fast training setup."""
    overrides = [
        f"paths.raw_dir={str(root / 'raw')!r}".replace("'", '"'),
        f"paths.processed_dir={str(root / 'processed')!r}".replace("'", '"'),
        f"paths.models_dir={str(root / 'models')!r}".replace("'", '"'),
        f"paths.reports_dir={str(root / 'reports')!r}".replace("'", '"'),
        f"synth.out_dir={str(root / 'raw' / 'synthetic')!r}".replace("'", '"'),
        "synth.subjects=3",
        "synth.repetitions=1",
        "preprocess.batch_size=8",
        "training.epochs=3",
        "training.patience=0",
        "training.learning_rate=0.001",
        "training.seeds=[0, 1]",
        'training.splits=["random", "subject"]',
        "training.experiment_epochs=1",
        "hmm.n_iter=5",
        "mlp.max_iter=50",
        "flows.max_workers=2",
        "physics.sample_per_motion=1",
        "physics.max_checks_per_motion=2",
    ]
    overrides += [f"training.{k}={v}" for k, v in training.items()]
    return load_settings(overrides=overrides)
