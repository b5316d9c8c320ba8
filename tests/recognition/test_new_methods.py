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
    clf = MiniRocketClassifier(n_kernels=840, seed=0).fit(
        X, y, lengths, feature_names=tiny.feature_names
    )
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
    clf.fit(
        X[::2],
        y[::2],
        lengths[::2],
        X[1::2],
        y[1::2],
        lengths[1::2],
        feature_names=tiny.feature_names,
    )
    assert len(clf.networks_) == 2 and len(clf.best_epochs_) == 2
    assert clf.score(X[1::2], y[1::2], lengths[1::2]) >= 0.8
    clf.save(tmp_path / "c")
    back = load_classifier(tmp_path / "c")
    np.testing.assert_allclose(
        back.predict_proba(X, lengths), clf.predict_proba(X, lengths), atol=1e-6
    )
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


def test_cnn_plus_mirror_tta_averages_with_the_mirror_and_maps_twins(tiny) -> None:
    from pipeline.joints import FEATURE_SETS
    from pipeline.recognition.augment import mirror_channels, mirror_twins

    names = list(FEATURE_SETS["paper14"])
    X, _, lengths = _xy(tiny)
    classes = np.array(["left_kick", "right_kick", "clap"])
    y = classes[tiny.y]
    clf = CNNPlusClassifier(epochs=2, n_models=1, filters=4, seed=0)
    clf.fit(X, y, lengths, feature_names=names)
    perm, sign = mirror_channels(names)
    twins = mirror_twins([str(c) for c in clf.classes_])
    Xm = X[:, :, perm] * sign
    tta, tta_m = clf.predict_proba(X, lengths), clf.predict_proba(Xm, lengths)
    # with the test-time mirror, mirroring the input swaps the twin classes' columns exactly
    np.testing.assert_allclose(tta_m, tta[:, twins], atol=1e-5)
    clf.tta_mirror = False
    plain, plain_m = clf.predict_proba(X, lengths), clf.predict_proba(Xm, lengths)
    np.testing.assert_allclose(tta, 0.5 * (plain + plain_m[:, twins]), atol=1e-6)
    assert not np.allclose(
        plain_m, plain[:, twins], atol=1e-4
    )  # the network alone is not symmetric
    # a side class without its twin: the mirror has no valid label, so no test-time mirror
    lone = CNNPlusClassifier(epochs=1, n_models=1, filters=4, seed=0)
    lone.fit(X, np.array(["right_wave", "clap", "bow"])[tiny.y], lengths, feature_names=names)
    assert lone._test_mirror() is None


def test_cnn_plus_avgmax_pooling_and_time_normalising(tiny) -> None:
    import torch

    from pipeline.recognition.cnn_plus import stretch_to_window

    net = MultiScaleCNN(
        3, 4, filters=4, kernels=(3,), depth=1, downsample=1, pooling="avgmax"
    ).eval()
    x = torch.zeros(1, 20, 3)
    x[0, :10, :2] = torch.randn(10, 2)
    x[0, :10, 2] = 1.0
    with torch.no_grad():
        torch.testing.assert_close(
            net(x), net(torch.cat([x, torch.zeros(1, 20, 3)], dim=1)), atol=1e-5, rtol=1e-5
        )
    with pytest.raises(ValueError, match="pooling"):
        MultiScaleCNN(3, 4, pooling="median")
    seq = np.zeros((2, 5, 1), np.float32)
    seq[0, :3, 0], seq[1, 2:, 0] = [0, 1, 2], [0, 1, 2]
    np.testing.assert_allclose(
        stretch_to_window(seq, np.array([3, 3]), "post")[0, :, 0], [0, 0.5, 1, 1.5, 2]
    )
    np.testing.assert_allclose(
        stretch_to_window(seq, np.array([3, 3]), "pre")[1, :, 0], [0, 0.5, 1, 1.5, 2]
    )
    X, y, lengths = _xy(tiny)
    clf = CNNPlusClassifier(
        epochs=15, n_models=1, filters=8, pooling="avgmax", time_normalise=True, seed=0
    )
    clf.fit(X[::2], y[::2], lengths[::2], feature_names=tiny.feature_names)
    assert clf.score(X[1::2], y[1::2], lengths[1::2]) >= 0.8


def test_max_seeds_caps_a_methods_share_of_the_grid(tiny) -> None:
    from pipeline.recognition.evaluation import evaluation_jobs

    s = Settings()
    s.training.splits, s.training.seeds, s.training.methods = (
        ["random"],
        [0, 1, 2],
        ["mlp", "cnn_plus"],
    )
    s.cnn_plus.max_seeds = 1
    jobs = evaluation_jobs(tiny, s, "tiny")
    seeds = {m: sorted(j.split.seed for j in jobs if j.method == m) for m in ("mlp", "cnn_plus")}
    assert seeds == {"mlp": [0, 1, 2], "cnn_plus": [0]}


def test_cnn_plus_ridge_readout_learns_saves_and_reloads(tiny, tmp_path) -> None:
    from pipeline.joints import FEATURE_SETS

    X, _, lengths = _xy(tiny)
    y = np.array(["left_kick", "right_kick", "clap"])[tiny.y]
    names = list(FEATURE_SETS["paper14"])
    clf = CNNPlusClassifier(epochs=10, n_models=2, filters=8, readout="ridge", seed=0)
    clf.fit(X[::2], y[::2], lengths[::2], feature_names=names)
    assert clf.readout_["coef"].shape == (3, 2 * 4 * 8)
    assert clf.score(X[1::2], y[1::2], lengths[1::2]) >= 0.8
    p = clf.predict_proba(X, lengths)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, atol=1e-9)
    clf.save(tmp_path / "r")
    back = load_classifier(tmp_path / "r")
    np.testing.assert_allclose(back.predict_proba(X, lengths), p, atol=1e-6)
