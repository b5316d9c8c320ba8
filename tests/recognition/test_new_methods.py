"""MiniRocket (peer) and cnn_plus (own) through the estimator interface, on tiny data."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.utils.validation import check_is_fitted

from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.recognition.base import load_classifier
from pipeline.recognition.cnn_plus import CNNPlusClassifier, MultiScaleCNN
from pipeline.recognition.methods import ESTIMATORS, METHODS
from pipeline.recognition.minirocket import MiniRocketClassifier
from pipeline.recognition.registry import make_classifier


def _xy(tiny):
    return tiny.X, np.asarray(tiny.classes)[tiny.y], tiny.lengths


def test_one_registry_lists_every_method() -> None:
    assert set(METHODS) == {"cnn", "hmm", "mlp", "minirocket", "cnn_plus"}
    s = Settings()
    for name in METHODS:
        clf = make_classifier(name, s, seed=3)
        assert clf.estimator_name == name and clf.get_params()["seed"] == 3
        twin = clone(clf)
        assert type(twin) is type(clf) and twin.get_params() == clf.get_params()
        assert ESTIMATORS[name].estimator_class() is type(clf)


def test_settings_configure_the_new_methods() -> None:
    s = Settings()
    s.cnn_plus.n_models, s.minirocket.n_kernels = 2, 500
    assert make_classifier("cnn_plus", s, 0).n_models == 2
    assert make_classifier("minirocket", s, 0).n_kernels == 500


def test_minirocket_learns_and_saves_without_pickle(tiny, tmp_path) -> None:
    X, y, lengths = _xy(tiny)
    clf = MiniRocketClassifier(n_kernels=840, seed=0).fit(X, y, lengths, feature_names=tiny.feature_names)
    check_is_fitted(clf)
    assert clf.score(X, y) >= 0.9
    proba = clf.predict_proba(X[:5])
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    clf.save(tmp_path / "m")
    with np.load(tmp_path / "m" / "model.npz", allow_pickle=False) as z:
        assert {"biases", "dilations", "coef", "scale"} <= set(z.files)
    back = load_classifier(tmp_path / "m")
    np.testing.assert_allclose(back.predict_proba(X[:5]), proba, rtol=1e-6)
    assert json.loads((tmp_path / "m" / "model.json").read_text())["estimator"] == "minirocket"


def test_minirocket_same_seed_same_model(tiny) -> None:
    X, y, lengths = _xy(tiny)
    a = MiniRocketClassifier(n_kernels=840, seed=1).fit(X, y, lengths)
    b = MiniRocketClassifier(n_kernels=840, seed=1).fit(X, y, lengths)
    np.testing.assert_array_equal(a.coef_, b.coef_)


def test_cnn_plus_learns_saves_and_reloads(tiny, tmp_path) -> None:
    X, y, lengths = _xy(tiny)
    clf = CNNPlusClassifier(epochs=25, patience=0, n_models=2, filters=8, seed=0)
    clf.fit(X[::2], y[::2], lengths[::2], X[1::2], y[1::2], lengths[1::2], feature_names=tiny.feature_names)
    assert len(clf.networks_) == 2 and len(clf.best_epochs_) == 2
    assert clf.score(X[1::2], y[1::2], lengths[1::2]) >= 0.8
    clf.save(tmp_path / "c")
    back = load_classifier(tmp_path / "c")
    np.testing.assert_allclose(back.predict_proba(X, lengths), clf.predict_proba(X, lengths), atol=1e-6)
    with pytest.raises(DataContractError, match="features"):
        back.predict_proba(X[:, :, :5], lengths)


def test_multiscale_cnn_pools_over_valid_frames_only() -> None:
    import torch

    net = MultiScaleCNN(3, 4, filters=4, kernels=(3,), depth=1, downsample=1).eval()
    x = torch.zeros(1, 20, 3)
    x[0, :10, :2] = torch.randn(10, 2)
    x[0, :10, 2] = 1.0
    longer = torch.cat([x, torch.zeros(1, 20, 3)], dim=1)
    with torch.no_grad():
        torch.testing.assert_close(net(x), net(longer), atol=1e-5, rtol=1e-5)
