"""make_classifier from settings, and the tensor-dataset contract check."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pipeline.config import Settings
from pipeline.errors import ConfigError, DataContractError
from pipeline.recognition.cnn import CNNClassifier
from pipeline.recognition.dataset import as_recognition_data
from pipeline.recognition.hmm import HMMClassifier
from pipeline.recognition.mlp import MLPMotionClassifier
from pipeline.recognition.registry import make_classifier


def test_make_classifier_uses_the_settings() -> None:
    s = Settings()
    s.training.kernel_size, s.training.optimizer, s.tensors.pad_mode = 5, "nadam", "centre"
    s.hmm.n_states, s.mlp.features = 7, "flat"
    s.training.learning_rate = 1e-4
    cnn = make_classifier("cnn", s, seed=3)
    assert isinstance(cnn, CNNClassifier)
    assert (cnn.kernel_size, cnn.optimizer, cnn.seed, cnn.batch_size, cnn.learning_rate) == (
        5, "nadam", 3, 121, 1e-4,
    )  # fmt: skip
    hmm = make_classifier("hmm", s, seed=1)
    assert isinstance(hmm, HMMClassifier) and (hmm.n_states, hmm.n_symbols, hmm.pad_mode) == (
        7,
        12,
        "centre",
    )
    mlp = make_classifier("mlp", s, seed=1, max_iter=9)
    assert isinstance(mlp, MLPMotionClassifier) and (mlp.features, mlp.max_iter) == ("flat", 9)


def test_make_classifier_rejects_unknowns() -> None:
    with pytest.raises(ConfigError, match="unknown recognition method"):
        make_classifier("svm", Settings(), 0)
    with pytest.raises(ConfigError, match="kernel"):
        make_classifier("hmm", Settings(), 0, kernel_size=3)


def test_failed_fit_leaves_estimator_unfitted() -> None:
    clf = CNNClassifier(kernel_size=10, pool_size=6, epochs=1)
    with pytest.raises(ConfigError):
        clf.fit(np.zeros((4, 20, 3), dtype=np.float32), np.array([0, 1, 0, 1]))
    with pytest.raises(DataContractError, match="not fitted"):
        clf.predict(np.zeros((1, 20, 3), dtype=np.float32))


def test_dataset_contract(tiny) -> None:
    data = as_recognition_data(tiny)
    assert data.X.dtype == np.float32 and data.pad_mode == "post" and len(data) == 36
    assert data.labels[0] == "motion_a"
    plain = SimpleNamespace(
        X=tiny.X, y=tiny.y, lengths=tiny.lengths, groups=tiny.groups, classes=tiny.classes
    )
    assert as_recognition_data(plain, pad_mode="pre").recording_ids[0] == "rec0"
    bad = [
        (dict(y=tiny.y + 5), "outside"),
        (dict(lengths=tiny.lengths + 100), "lengths"),
        (dict(groups=tiny.groups[:3]), "groups"),
        (dict(X=tiny.X[:, :, 0]), "shape"),
    ]
    for change, message in bad:
        with pytest.raises(DataContractError, match=message):
            as_recognition_data(SimpleNamespace(**{**vars(plain), **change}))
    with pytest.raises(DataContractError, match="lacks"):
        as_recognition_data(SimpleNamespace(X=tiny.X))
