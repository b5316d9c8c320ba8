"""The discrete-HMM baseline: forward algorithm, unseen symbols, training-only symbols, pad modes."""

from __future__ import annotations

import numpy as np
import pytest
from hmmlearn.hmm import CategoricalHMM

from pipeline.errors import ConfigError
from pipeline.recognition.hmm import HMMClassifier, forward_log_likelihood
from tests.recognition.synthetic import make_motion_tensors


def _random_model(rng: np.random.Generator, n_states: int, n_symbols: int) -> CategoricalHMM:
    m = CategoricalHMM(n_components=n_states, n_features=n_symbols)
    m.startprob_ = rng.dirichlet(np.ones(n_states))
    m.transmat_ = rng.dirichlet(np.ones(n_states), size=n_states)
    m.emissionprob_ = rng.dirichlet(np.ones(n_symbols), size=n_states)
    return m


def test_forward_matches_hmmlearn() -> None:
    rng = np.random.default_rng(0)
    m = _random_model(rng, 4, 6)
    seqs = [rng.integers(0, 6, n) for n in (1, 7, 30, 12)]
    ours = forward_log_likelihood(seqs, m.startprob_, m.transmat_, m.emissionprob_)
    ref = [m.score(s[:, None]) for s in seqs]
    np.testing.assert_allclose(ours, ref, rtol=1e-10)


def test_impossible_sequence_is_minus_inf_without_floor() -> None:
    emit = np.array([[1.0, 0.0], [1.0, 0.0]])
    ll = forward_log_likelihood(
        [np.array([0, 1])], np.array([0.5, 0.5]), np.full((2, 2), 0.5), emit
    )
    assert ll[0] == -np.inf


def test_unseen_symbol_scores_finite(tiny) -> None:
    labels = np.asarray(tiny.classes)[tiny.y]
    clf = HMMClassifier(n_states=3, n_symbols=12, n_iter=10, emission_floor=1e-3).fit(
        tiny.X, labels, tiny.lengths
    )
    # Every class model can emit every symbol, even ones its class never produced.
    assert (clf.emissionprob_ > 0).all() and (clf.transmat_ > 0).all()
    # A sequence made of the frames of other classes (unseen symbols for class 0) stays finite.
    odd = np.full((1, 40, 14), 3.0, dtype=np.float32)
    ll = clf.log_likelihoods(odd, np.array([40]))
    assert np.isfinite(ll).all()
    proba = clf.predict_proba(odd, np.array([40]))
    assert proba.sum() == pytest.approx(1.0)


def test_symbols_come_from_training_data_only(tiny) -> None:
    labels = np.asarray(tiny.classes)[tiny.y]
    half = np.arange(len(labels)) % 2 == 0
    a = HMMClassifier(n_iter=5).fit(tiny.X[half], labels[half], tiny.lengths[half])
    before = a.centres_.copy()
    a.predict(tiny.X[~half], tiny.lengths[~half])
    np.testing.assert_array_equal(a.centres_, before)
    b = HMMClassifier(n_iter=5).fit(tiny.X, labels, tiny.lengths)
    assert not np.allclose(np.sort(a.centres_, axis=0), np.sort(b.centres_, axis=0))


@pytest.mark.parametrize("mode", ["pre", "centre"])
def test_pad_mode_is_respected(mode: str) -> None:
    post = make_motion_tensors(n_per_class=6, pad_mode="post")
    other = make_motion_tensors(n_per_class=6, pad_mode=mode)
    labels = np.asarray(post.classes)[post.y]
    a = HMMClassifier(n_iter=5, pad_mode="post").fit(post.X, labels, post.lengths)
    b = HMMClassifier(n_iter=5, pad_mode=mode).fit(other.X, labels, other.lengths)
    np.testing.assert_allclose(
        a.log_likelihoods(post.X, post.lengths), b.log_likelihoods(other.X, other.lengths)
    )
    c = HMMClassifier(n_iter=5).fit(post.sequences, labels)  # a list of unpadded sequences
    np.testing.assert_allclose(
        c.log_likelihoods(post.sequences), a.log_likelihoods(post.X, post.lengths)
    )


def test_too_many_symbols_is_a_config_error() -> None:
    X = np.ones((2, 5, 3), dtype=np.float32)
    with pytest.raises(ConfigError, match="n_symbols"):
        HMMClassifier(n_symbols=50).fit(X, np.array(["a", "b"]), np.array([3, 4]))
