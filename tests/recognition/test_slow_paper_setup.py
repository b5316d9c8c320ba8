"""The paper's setup at full size on synthetic data (slow: `make test-slow`)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.recognition.cnn import CNNClassifier
from pipeline.recognition.splits import random_split
from tests.recognition.synthetic import make_motion_tensors


@pytest.mark.slow
def test_cnn_paper_settings_learn_ten_classes() -> None:
    d = make_motion_tensors(
        n_classes=10, n_per_class=30, n_subjects=10, pad_length=120, min_length=60
    )
    sp = random_split(d.y, 0)
    labels = np.asarray(d.classes)[d.y]
    clf = CNNClassifier(epochs=150, patience=25, seed=0)  # Table V, Adam 1e-4, batch 121
    clf.fit(d.X[sp.train], labels[sp.train], X_val=d.X[sp.val], y_val=labels[sp.val])
    assert clf.score(d.X[sp.test], labels[sp.test]) >= 0.9
