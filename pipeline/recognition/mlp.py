"""MLP baseline (Jawed et al., as the paper re-implements it in §4).

A fully-connected network (scikit-learn ``MLPClassifier``, ReLU, Adam) on
joint-angle features of a whole sequence, standardised on the training set:

* ``features="stats"`` (default): per angle channel, over the valid frames only,
  the mean, standard deviation, minimum, maximum, the mean of the first and of the
  last quarter of the frames, and the mean absolute frame-to-frame change
  (7 × n_features values). Independent of the padding and the sequence length.
* ``features="flat"``: the zero-padded (frames × features) tensor flattened
  (frames · n_features values); needs the training pad length at prediction.

The validation set is not used (the network trains to ``max_iter`` epochs or
scikit-learn's own loss-plateau rule). The model is saved as plain arrays
(``model.npz``: scaler, weights, biases, classes; :mod:`pipeline.safe_io`) and loaded
with ``allow_pickle=False`` into a numpy forward pass, so a model file cannot run code.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from pipeline import layout
from pipeline.errors import ConfigError, DataContractError
from pipeline.recognition.base import EncodedFit, MotionClassifier
from pipeline.recognition.sequences import check_tensor, unpad_sequences

#: Names of the per-channel statistics of ``features="stats"``, in column order.
STAT_NAMES: tuple[str, ...] = (
    "mean",
    "std",
    "min",
    "max",
    "first_quarter",
    "last_quarter",
    "mean_abs_delta",
)


def sequence_statistics(sequences: list[np.ndarray]) -> np.ndarray:
    """Per-channel statistics of each variable-length sequence.

    Parameters
    ----------
    sequences : list of ndarray, each shape (length_i, n_features), length_i ≥ 1

    Returns
    -------
    ndarray, shape (n_sequences, len(STAT_NAMES) * n_features), float64
        Blocks of ``n_features`` columns in :data:`STAT_NAMES` order.
    """
    rows = []
    for s in sequences:
        s = np.asarray(s, dtype=np.float64)
        q = max(1, int(np.ceil(len(s) / 4)))
        delta = np.abs(np.diff(s, axis=0)).mean(axis=0) if len(s) > 1 else np.zeros(s.shape[1])
        rows.append(
            np.concatenate(
                [s.mean(0), s.std(0), s.min(0), s.max(0), s[:q].mean(0), s[-q:].mean(0), delta]
            )
        )
    return np.vstack(rows)


class MLPMotionClassifier(MotionClassifier):
    """Multi-layer perceptron on sequence features.

    Parameters
    ----------
    hidden_layers : sequence of int
        Units of each hidden layer.
    features : {"stats", "flat"}
        Input features (module docstring).
    max_iter : int
        Maximum training epochs.
    alpha : float
        L2 penalty.
    learning_rate : float
        Adam's initial learning rate.
    pad_mode : {"post", "pre", "centre"}
        How the tensor was padded (``stats`` uses the valid frames only).
    seed : int
        Seeds weight initialisation and batch order.

    Attributes
    ----------
    classes_ : ndarray, shape (n_classes,)
    pipeline_ : sklearn.pipeline.Pipeline
        ``StandardScaler`` then ``MLPClassifier``.
    input_length_ : int or None
        Training pad length (``flat`` only).
    converged_ : bool
    """

    estimator_name: ClassVar[str] = "mlp"
    model_file: ClassVar[str] = layout.ARRAY_MODEL_FILE

    def __init__(
        self,
        hidden_layers: tuple[int, ...] | list[int] = (128, 64),
        features: str = "stats",
        max_iter: int = 500,
        alpha: float = 1e-4,
        learning_rate: float = 1e-3,
        pad_mode: str = "post",
        seed: int = 0,
    ) -> None:
        self.hidden_layers = hidden_layers
        self.features = features
        self.max_iter = max_iter
        self.alpha = alpha
        self.learning_rate = learning_rate
        self.pad_mode = pad_mode
        self.seed = seed

    def transform(self, X: Any, lengths: Any = None) -> np.ndarray:
        """Compute the feature matrix the MLP sees (before standardisation).

        Parameters
        ----------
        X : ndarray, shape (n, frames, features), or list of (frames_i, features) arrays
        lengths : array-like of int, shape (n,), optional

        Returns
        -------
        ndarray, shape (n, n_inputs)
        """
        if self.features == "stats":
            return sequence_statistics(unpad_sequences(X, lengths, self.pad_mode))
        if self.features == "flat":
            if not isinstance(X, np.ndarray):
                raise DataContractError(
                    "features='flat' needs a padded (n, frames, features) array"
                )
            X = check_tensor(X)
            want = getattr(self, "input_length_", None)
            if want is not None and X.shape[1] != want:
                raise DataContractError(
                    f"features='flat' was trained on {want} frames, got {X.shape[1]}"
                )
            return X.reshape(len(X), -1).astype(np.float64)
        raise ConfigError(f"mlp.features must be 'stats' or 'flat', got {self.features!r}")

    def _fit_encoded(self, data: EncodedFit) -> None:
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPClassifier
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        X, y, lengths = data.X, data.y, data.lengths
        self.input_length_ = None
        F = self.transform(X, lengths)
        if self.features == "flat":
            self.input_length_ = int(np.asarray(X).shape[1])
        mlp = MLPClassifier(
            hidden_layer_sizes=tuple(self.hidden_layers),
            alpha=self.alpha,
            learning_rate_init=self.learning_rate,
            max_iter=self.max_iter,
            random_state=self.seed,
        )
        self.pipeline_ = make_pipeline(StandardScaler(), mlp)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            self.pipeline_.fit(F, y)
        self.converged_ = not any(issubclass(w.category, ConvergenceWarning) for w in caught)
        self.n_iter_ = int(mlp.n_iter_)

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        F = self.transform(X, lengths)
        proba = np.zeros((len(F), len(self.classes_)))
        # The MLP only knows classes it saw; it saw all of classes_ (they come from y).
        proba[:, self.pipeline_.classes_] = self.pipeline_.predict_proba(F)
        return proba / proba.sum(axis=1, keepdims=True)

    def _write_model(self, path: Path) -> None:
        from pipeline.safe_io import mlp_to_arrays

        model = self.pipeline_
        arrays = model.arrays if hasattr(model, "arrays") else mlp_to_arrays(model)
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        from pipeline.safe_io import ArrayMLP, load_arrays

        arrays = load_arrays(path, required=("mean", "scale", "classes", "n_layers"))
        self.pipeline_ = ArrayMLP(arrays, path)
        self.pipeline_.arrays = arrays
        self.input_length_ = state.get("input_length")
        self.converged_ = state.get("converged")
        self.n_iter_ = state.get("n_iter")

    def _state(self) -> dict[str, Any]:
        return {
            "input_length": self.input_length_,
            "converged": self.converged_,
            "n_iter": self.n_iter_,
            "stat_names": list(STAT_NAMES) if self.features == "stats" else None,
        }
