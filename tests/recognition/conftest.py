"""Fixtures of the recognition tests: one torch thread, tiny synthetic tensors."""

from __future__ import annotations

import pytest
import torch

from tests.recognition.synthetic import SyntheticTensors, make_motion_tensors

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def tiny() -> SyntheticTensors:
    """3 classes × 12 sequences of ≤ 60 frames × 14 angles, 4 subjects, post-padded."""
    return make_motion_tensors()
