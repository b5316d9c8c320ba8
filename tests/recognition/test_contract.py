"""One contract every recogniser honours (CNN, HMM, MLP are interchangeable)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.errors import DataContractError
from pipeline.recognition.base import MotionClassifier, load_classifier, training_data_hash
from pipeline.recognition.cnn import CNNClassifier
from pipeline.recognition.hmm import HMMClassifier
from pipeline.recognition.mlp import MLPMotionClassifier
from pipeline.recognition.splits import random_split

FACTORIES = {
    "cnn": lambda: CNNClassifier(epochs=15, batch_size=8, learning_rate=2e-3, patience=0, seed=0),
    "hmm": lambda: HMMClassifier(n_states=3, n_symbols=12, n_iter=15, seed=0),
    "mlp": lambda: MLPMotionClassifier(hidden_layers=(32,), max_iter=400, seed=0),
}


@pytest.fixture(scope="module", params=sorted(FACTORIES))
def fitted(request, tiny):
    sp = random_split(tiny.y, 0)
    labels = np.asarray(tiny.classes)[tiny.y]
    clf = FACTORIES[request.param]().fit(
        tiny.X[sp.train], labels[sp.train], tiny.lengths[sp.train],
        X_val=tiny.X[sp.val], y_val=labels[sp.val], lengths_val=tiny.lengths[sp.val],
        feature_names=tiny.feature_names,
    )  # fmt: skip
    return request.param, clf, sp, labels


def test_learns_separable_motions(fitted, tiny) -> None:
    _, clf, sp, labels = fitted
    pred = clf.predict(tiny.X[sp.test], tiny.lengths[sp.test])
    assert np.mean(pred == labels[sp.test]) >= 0.85
    assert pred.dtype.kind == "U"  # string labels in, string labels out


def test_proba_rows_sum_to_one(fitted, tiny) -> None:
    _, clf, _, _ = fitted
    proba = clf.predict_proba(tiny.X, tiny.lengths)
    assert proba.shape == (len(tiny.X), 3)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-9)
    assert (proba >= 0).all()
    np.testing.assert_array_equal(clf.classes_[proba.argmax(1)], clf.predict(tiny.X, tiny.lengths))


def test_classes_sorted_and_preserved(fitted, tiny) -> None:
    _, clf, _, _ = fitted
    assert clf.classes_.tolist() == sorted(tiny.classes)


def test_save_load_round_trip(fitted, tiny, tmp_path) -> None:
    name, clf, sp, labels = fitted
    sidecar = clf.save(tmp_path / name, metrics={"accuracy": 1.0}, extra={"dataset": "tiny"})
    meta = json.loads(sidecar.read_text())
    assert meta["estimator"] == name
    assert meta["classes"] == clf.classes_.tolist()
    assert meta["feature_names"] == tiny.feature_names == meta["joint_order"]
    assert meta["seed"] == 0 and meta["metrics"] == {"accuracy": 1.0}
    assert set(meta["library_versions"]) == {"torch", "scikit-learn", "hmmlearn", "numpy"}
    assert meta["training_data_sha256"] == training_data_hash(
        tiny.X[sp.train], labels[sp.train], tiny.lengths[sp.train]
    )
    assert meta["config"] == clf.config()
    for loader in (MotionClassifier.load, type(clf).load, load_classifier):
        again = loader(tmp_path / name)
        assert type(again) is type(clf)
        np.testing.assert_array_equal(again.classes_, clf.classes_)
        np.testing.assert_array_equal(
            again.predict(tiny.X, tiny.lengths), clf.predict(tiny.X, tiny.lengths)
        )
        np.testing.assert_allclose(
            again.predict_proba(tiny.X, tiny.lengths),
            clf.predict_proba(tiny.X, tiny.lengths),
            rtol=1e-6,
            atol=1e-12,
        )
    # The sidecar path and the model file path load too.
    assert type(load_classifier(sidecar)) is type(clf)
    assert type(load_classifier(sidecar.parent / meta["model_file"])) is type(clf)


def test_load_refuses_mismatch(fitted, tmp_path) -> None:
    name, clf, _, _ = fitted
    clf.save(tmp_path / name)
    other = CNNClassifier if name != "cnn" else HMMClassifier
    with pytest.raises(DataContractError, match="not a"):
        other.load(tmp_path / name)
    model_file = tmp_path / name / clf.model_file
    model_file.write_bytes(model_file.read_bytes() + b"x")
    with pytest.raises(DataContractError, match="SHA-256"):
        load_classifier(tmp_path / name)
    with pytest.raises(DataContractError, match="not found"):
        load_classifier(tmp_path / "nothing")


def test_integer_labels_work(tiny) -> None:
    for factory in FACTORIES.values():
        clf = factory().set_params(**({"epochs": 2} if "epochs" in factory().get_params() else {}))
        clf.fit(tiny.X, tiny.y, tiny.lengths)
        assert clf.classes_.tolist() == [0, 1, 2]
        assert clf.predict(tiny.X[:3], tiny.lengths[:3]).dtype.kind == "i"


def test_unfitted_and_bad_input() -> None:
    with pytest.raises(DataContractError, match="not fitted"):
        MLPMotionClassifier().predict(np.zeros((1, 5, 2), dtype=np.float32))
    with pytest.raises(DataContractError, match="labels"):
        HMMClassifier().fit(np.zeros((3, 5, 2), dtype=np.float32), np.array([0, 1]))
    with pytest.raises(DataContractError, match="NaN"):
        CNNClassifier(epochs=1).fit(
            np.full((3, 40, 2), np.nan, dtype=np.float32), np.array([0, 1, 0])
        )
