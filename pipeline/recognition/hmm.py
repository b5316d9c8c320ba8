"""Discrete-HMM baseline (Ajili et al., as the paper re-implements it in §4).

One discrete (categorical) HMM per class over a symbol alphabet: every frame's
joint-angle vector is standardised and quantised to the nearest of
``n_symbols`` k-means centres fitted on the *training* frames only; each class's
HMM is fitted by Baum-Welch (hmmlearn's ``CategoricalHMM``) on its training
sequences; a sequence is classified by the highest log-likelihood. Only the valid
frames are used (``X[i, start:start + lengths[i]]`` with the pad mode's start), or a
list of unpadded sequences.

After fitting, ``emission_floor`` of probability is mixed uniformly into every
emission, transition and start row, so a symbol never seen in a class's training
data lowers that class's score instead of making it ``-inf``. ``predict_proba`` is
the softmax of the per-class log-likelihoods (very peaked: log-likelihoods of
whole sequences differ by tens of nats).

The saved model is plain arrays (``model.npz``: scaler, k-means centres, each
class's start, transition and emission probabilities); scoring is a forward
algorithm in numpy, vectorised over sequences, that matches hmmlearn's ``score``.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from scipy.special import logsumexp

from pipeline import layout
from pipeline.errors import ConfigError, DataContractError
from pipeline.recognition.base import EncodedFit, MotionClassifier, softmax
from pipeline.recognition.sequences import unpad_sequences


@contextmanager
def _quiet_hmmlearn() -> Iterator[None]:
    """Silence hmmlearn's per-fit convergence/degeneracy log lines (kept in ``converged_``)."""
    logger = logging.getLogger("hmmlearn")
    old = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(old)


def forward_log_likelihood(
    symbols: list[np.ndarray],
    startprob: np.ndarray,
    transmat: np.ndarray,
    emissionprob: np.ndarray,
) -> np.ndarray:
    """Log-likelihood of each symbol sequence under one discrete HMM.

    Forward algorithm in log space, vectorised over sequences.

    Parameters
    ----------
    symbols : list of int ndarray, each shape (length_i,), length_i ≥ 1
    startprob : ndarray, shape (n_states,)
    transmat : ndarray, shape (n_states, n_states)
    emissionprob : ndarray, shape (n_states, n_symbols)

    Returns
    -------
    ndarray, shape (n_sequences,)
        ``log P(sequence | model)``; ``-inf`` where a sequence is impossible.
    """
    n = len(symbols)
    if n == 0:
        return np.zeros(0)
    with np.errstate(divide="ignore"):
        log_start = np.log(startprob)
        log_trans = np.log(transmat)
        log_emit = np.log(emissionprob)
    lengths = np.array([len(s) for s in symbols])
    sym = np.zeros((n, lengths.max()), dtype=np.int64)
    for i, s in enumerate(symbols):
        sym[i, : len(s)] = s
    alpha = log_start[None, :] + log_emit[:, sym[:, 0]].T  # (n, S)
    for t in range(1, sym.shape[1]):
        active = lengths > t
        a = alpha[active]
        alpha[active] = (
            logsumexp(a[:, :, None] + log_trans[None, :, :], axis=1) + log_emit[:, sym[active, t]].T
        )
    return logsumexp(alpha, axis=1)


def _mix_uniform(p: np.ndarray, floor: float) -> np.ndarray:
    """(1 - floor) · p + floor / k along the last axis (rows stay normalised)."""
    return (1.0 - floor) * p + floor / p.shape[-1]


#: The arrays of ``model.npz``, in file order; each is the fitted attribute ``<name>_``.
_MODEL_ARRAYS: tuple[str, ...] = (
    "scaler_mean", "scaler_scale", "centres", "startprob", "transmat", "emissionprob",
)


class HMMClassifier(MotionClassifier):
    """One discrete HMM per motion class over k-means symbols of joint-angle frames.

    Parameters
    ----------
    n_states : int
        Hidden states per class model (Ajili et al.'s best: 5).
    n_symbols : int
        Size of the k-means symbol alphabet (Ajili et al.'s best: 12).
    n_iter : int
        Maximum Baum-Welch iterations.
    tol : float
        Baum-Welch convergence threshold (log-likelihood gain).
    emission_floor : float
        Probability mass mixed uniformly into emission, transition and start rows.
    pad_mode : {"post", "pre", "centre"}
        How the tensor was padded (to cut out the valid frames).
    seed : int
        Seeds k-means and the HMMs' random emission initialisation.

    Attributes
    ----------
    classes_ : ndarray, shape (n_classes,)
    scaler_mean_, scaler_scale_ : ndarray, shape (n_features,)
    centres_ : ndarray, shape (n_symbols, n_features)
        k-means centres in standardised units.
    startprob_ : ndarray, shape (n_classes, n_states)
    transmat_ : ndarray, shape (n_classes, n_states, n_states)
    emissionprob_ : ndarray, shape (n_classes, n_states, n_symbols)
    converged_ : list of bool
        Whether each class's Baum-Welch run converged within ``n_iter``.
    """

    estimator_name: ClassVar[str] = "hmm"
    model_file: ClassVar[str] = layout.ARRAY_MODEL_FILE

    def __init__(
        self,
        n_states: int = 5,
        n_symbols: int = 12,
        n_iter: int = 50,
        tol: float = 1e-2,
        emission_floor: float = 1e-3,
        pad_mode: str = "post",
        seed: int = 0,
    ) -> None:
        self.n_states = n_states
        self.n_symbols = n_symbols
        self.n_iter = n_iter
        self.tol = tol
        self.emission_floor = emission_floor
        self.pad_mode = pad_mode
        self.seed = seed

    # -- symbols ------------------------------------------------------------------
    def quantise(self, sequences: list[np.ndarray]) -> list[np.ndarray]:
        """Symbol sequences of joint-angle sequences.

        Parameters
        ----------
        sequences : list of ndarray, each shape (length_i, n_features)

        Returns
        -------
        list of int ndarray, each shape (length_i,), values in ``[0, n_symbols)``
        """
        if not sequences:
            return []
        frames = np.concatenate(sequences, axis=0)
        if frames.shape[1] != self.centres_.shape[1]:
            raise DataContractError(
                f"sequences have {frames.shape[1]} features, the model was trained on "
                f"{self.centres_.shape[1]}"
            )
        z = (frames - self.scaler_mean_) / self.scaler_scale_
        # Nearest centre by squared Euclidean distance, (n_frames, n_symbols).
        d2 = (
            np.sum(z**2, axis=1, keepdims=True)
            - 2.0 * z @ self.centres_.T
            + np.sum(self.centres_**2, axis=1)[None, :]
        )
        codes = np.argmin(d2, axis=1)
        return np.split(codes, np.cumsum([len(s) for s in sequences])[:-1])

    def log_likelihoods(self, X: Any, lengths: Any = None) -> np.ndarray:
        """Per-class log-likelihood of each sequence, shape (n, n_classes)."""
        self._check_fitted()
        symbols = self.quantise(unpad_sequences(X, lengths, self.pad_mode))
        return np.stack(
            [
                forward_log_likelihood(
                    symbols, self.startprob_[c], self.transmat_[c], self.emissionprob_[c]
                )
                for c in range(len(self.classes_))
            ],
            axis=1,
        )

    # -- estimator hooks ----------------------------------------------------------------
    def _fit_encoded(self, data: EncodedFit) -> None:
        from hmmlearn.hmm import CategoricalHMM
        from sklearn.cluster import KMeans

        X, y, lengths = data.X, data.y, data.lengths
        sequences = unpad_sequences(X, lengths, self.pad_mode)
        frames = np.concatenate(sequences, axis=0).astype(np.float64)
        if len(frames) < self.n_symbols:
            raise ConfigError(
                f"hmm.n_symbols={self.n_symbols} exceeds the {len(frames)} training frames"
            )
        self.scaler_mean_ = frames.mean(axis=0)
        scale = frames.std(axis=0)
        self.scaler_scale_ = np.where(scale > 1e-12, scale, 1.0)
        z = (frames - self.scaler_mean_) / self.scaler_scale_
        kmeans = KMeans(n_clusters=self.n_symbols, n_init=3, random_state=self.seed).fit(z)
        self.centres_ = kmeans.cluster_centers_.astype(np.float64)
        symbols = self.quantise(sequences)
        n_classes = len(self.classes_)
        self.startprob_ = np.zeros((n_classes, self.n_states))
        self.transmat_ = np.zeros((n_classes, self.n_states, self.n_states))
        self.emissionprob_ = np.zeros((n_classes, self.n_states, self.n_symbols))
        self.converged_ = []
        f = self.emission_floor
        for c in range(n_classes):
            seqs = [symbols[i] for i in np.flatnonzero(y == c)]
            model = CategoricalHMM(
                n_components=self.n_states,
                n_features=self.n_symbols,
                n_iter=self.n_iter,
                tol=self.tol,
                random_state=np.random.RandomState(self.seed + c),
                implementation="scaling",
            )
            with _quiet_hmmlearn():
                model.fit(np.concatenate(seqs)[:, None], lengths=[len(s) for s in seqs])
            self.startprob_[c] = _mix_uniform(model.startprob_, f)
            self.transmat_[c] = _mix_uniform(model.transmat_, f)
            self.emissionprob_[c] = _mix_uniform(model.emissionprob_, f)
            self.converged_.append(bool(model.monitor_.converged))

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        return softmax(self.log_likelihoods(X, lengths))

    def _write_model(self, path: Path) -> None:
        with open(path, "wb") as fh:
            np.savez(fh, **{name: getattr(self, f"{name}_") for name in _MODEL_ARRAYS})

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        with np.load(path, allow_pickle=False) as data:
            for name in _MODEL_ARRAYS:
                setattr(self, f"{name}_", data[name])
        self.converged_ = state.get("converged", [])

    def _state(self) -> dict[str, Any]:
        return {"converged": self.converged_, "n_features": int(self.centres_.shape[1])}
