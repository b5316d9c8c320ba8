"""``minirocket``: the peer baseline, aeon's MiniRocket features + a ridge classifier.

The same pipeline as aeon 1.6's ``MiniRocketClassifier`` (MiniRocket transform with
10,000 kernels, ``StandardScaler(with_mean=False)``, ``RidgeClassifierCV`` over
``logspace(-3, 3, 10)``), built from its parts so the fitted model can be saved as plain
arrays: the transform's five parameter arrays, the scaler's scale and the ridge
coefficients go to ``model.npz`` (read back with ``allow_pickle=False``; nothing is
pickled). Probabilities are the softmax of the ridge decision scores.

The transform runs on the zero-padded tensor as it is (channels = the feature set's).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from sklearn.linear_model import RidgeClassifierCV
from sklearn.preprocessing import StandardScaler

from pipeline import layout
from pipeline.errors import DataContractError
from pipeline.recognition.base import EncodedFit, MotionClassifier, softmax
from pipeline.recognition.sequences import check_tensor

#: Names of the MiniRocket multivariate parameter arrays, in aeon's tuple order.
PARAMETER_NAMES = (
    "n_channels_per_combination", "channel_indices", "dilations", "n_features_per_dilation", "biases",
)  # fmt: skip


def _transform(X: np.ndarray, parameters: tuple[np.ndarray, ...]) -> np.ndarray:
    """MiniRocket features of (n, frames, channels) ``X`` (aeon's multivariate kernel)."""
    from aeon.transformations.collection.convolution_based._minirocket import (
        MiniRocket,
        _static_transform_multi,
    )

    Xc = np.ascontiguousarray(np.transpose(X, (0, 2, 1)), dtype=np.float32)
    return np.asarray(_static_transform_multi(Xc, parameters, MiniRocket._indices))


class MiniRocketClassifier(MotionClassifier):
    """MiniRocket + ridge (module docstring).

    Parameters
    ----------
    n_kernels : int
        MiniRocket features (aeon default 10,000).
    max_dilations_per_kernel : int
    seed : int
        Seeds the kernels' channel combinations and bias quantiles.
    """

    estimator_name: ClassVar[str] = "minirocket"
    model_file: ClassVar[str] = layout.ARRAY_MODEL_FILE

    def __init__(self, n_kernels: int = 10_000, max_dilations_per_kernel: int = 32, seed: int = 0) -> None:
        self.n_kernels = n_kernels
        self.max_dilations_per_kernel = max_dilations_per_kernel
        self.seed = seed

    def _check(self, X: Any) -> np.ndarray:
        X = check_tensor(np.asarray(X, dtype=np.float32))
        if X.shape[2] < 2:
            raise DataContractError("MiniRocket here needs ≥ 2 channels (multivariate kernels)")
        if hasattr(self, "n_features_") and X.shape[2] != self.n_features_:
            raise DataContractError(
                f"X has {X.shape[2]} features, the model was trained on {self.n_features_}"
            )
        return X

    def _fit_encoded(self, data: EncodedFit) -> None:
        from aeon.transformations.collection.convolution_based import MiniRocket

        X, y = data.X, data.y
        X = self._check(X)
        self.n_features_, self.input_length_ = X.shape[2], X.shape[1]
        rocket = MiniRocket(self.n_kernels, self.max_dilations_per_kernel, random_state=self.seed)
        rocket.fit(np.transpose(X, (0, 2, 1)))
        self.parameters_ = tuple(np.asarray(a) for a in rocket.parameters)
        feats = _transform(X, self.parameters_)
        scaler = StandardScaler(with_mean=False).fit(feats)
        self.scale_ = np.asarray(scaler.scale_, dtype=np.float64)
        ridge = RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)).fit(feats / self.scale_, y)
        self._set_ridge(ridge.coef_, ridge.intercept_, ridge.classes_)
        self.alpha_ = float(ridge.alpha_)

    def _set_ridge(self, coef: np.ndarray, intercept: np.ndarray, seen: np.ndarray) -> None:
        """Ridge scores as a (features, n_classes) matrix over all of ``classes_``."""
        coef, intercept = np.atleast_2d(coef), np.atleast_1d(intercept)
        if len(seen) == 2 and coef.shape[0] == 1:  # binary: one score column
            coef, intercept = np.vstack([-coef, coef]), np.array([-intercept[0], intercept[0]])
        W = np.zeros((coef.shape[1], len(self.classes_)))
        b = np.full(len(self.classes_), -1e9)
        W[:, seen], b[seen] = coef.T, intercept
        self.coef_, self.intercept_ = W, b

    def decision_function(self, X: Any) -> np.ndarray:
        """Ridge scores, shape (n, n_classes)."""
        feats = _transform(self._check(X), self.parameters_)
        return (feats / self.scale_) @ self.coef_ + self.intercept_

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        return softmax(self.decision_function(X))

    def _write_model(self, path: Path) -> None:
        arrays = dict(zip(PARAMETER_NAMES, self.parameters_, strict=True))
        with open(path, "wb") as fh:
            np.savez(fh, **arrays, scale=self.scale_, coef=self.coef_, intercept=self.intercept_)

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        self.n_features_ = int(state["n_features"])
        self.input_length_ = int(state["input_length"])
        self.alpha_ = state.get("alpha")
        with np.load(path, allow_pickle=False) as z:
            self.parameters_ = tuple(z[k] for k in PARAMETER_NAMES)
            self.scale_, self.coef_, self.intercept_ = z["scale"], z["coef"], z["intercept"]

    def _state(self) -> dict[str, Any]:
        return {"n_features": self.n_features_, "input_length": self.input_length_, "alpha": self.alpha_}
