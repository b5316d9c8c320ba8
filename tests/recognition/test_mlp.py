"""The MLP baseline's features."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import DataContractError
from pipeline.recognition.mlp import STAT_NAMES, MLPMotionClassifier, sequence_statistics
from tests.recognition.synthetic import make_motion_tensors


def test_statistics_by_hand() -> None:
    s = np.array([[0.0, 1.0], [2.0, 1.0], [4.0, 3.0], [6.0, 3.0], [8.0, 5.0]])
    f = sequence_statistics([s]).reshape(len(STAT_NAMES), 2)
    # quarters: ceil(5 / 4) = 2 frames
    expected = {
        "mean": [4.0, 2.6],
        "std": [np.sqrt(8.0), np.std([1, 1, 3, 3, 5])],
        "min": [0.0, 1.0],
        "max": [8.0, 5.0],
        "first_quarter": [1.0, 1.0],
        "last_quarter": [7.0, 4.0],
        "mean_abs_delta": [2.0, 1.0],
    }
    for i, name in enumerate(STAT_NAMES):
        np.testing.assert_allclose(f[i], expected[name], err_msg=name)


def test_stats_ignore_padding_and_pad_mode() -> None:
    post = make_motion_tensors(n_per_class=4, pad_mode="post")
    pre = make_motion_tensors(n_per_class=4, pad_mode="pre")
    a = MLPMotionClassifier(pad_mode="post").transform(post.X, post.lengths)
    b = MLPMotionClassifier(pad_mode="pre").transform(pre.X, pre.lengths)
    np.testing.assert_allclose(a, b, rtol=1e-6)
    assert a.shape == (12, 7 * 14)


def test_flat_features(tiny) -> None:
    labels = np.asarray(tiny.classes)[tiny.y]
    clf = MLPMotionClassifier(features="flat", hidden_layers=(16,), max_iter=300).fit(
        tiny.X, labels
    )
    assert clf.transform(tiny.X).shape == (len(tiny.X), 60 * 14)
    assert clf.score(tiny.X, labels) > 0.9
    with pytest.raises(DataContractError, match="60 frames"):
        clf.predict(tiny.X[:, :50])
