"""Loading files that must not execute code, with one clear error naming the file.

Every saved model and table of this project loads without unpickling:

* numpy archives with ``allow_pickle=False`` (:func:`load_arrays`, :func:`save_arrays`);
* torch weights with ``weights_only=True`` (:func:`load_torch_weights`);
* Parquet tables through pyarrow (:func:`read_parquet`);
* the scikit-learn MLP as plain arrays (:func:`mlp_to_arrays`, :class:`ArrayMLP`):
  a file an attacker replaced can change predictions, never run code.

A corrupted, truncated, incompatible or tampered file raises
:class:`~pipeline.errors.DataContractError` whose message starts with the file's path.
"""

from __future__ import annotations

import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pipeline.atomic import write_with_atomic
from pipeline.errors import DataContractError

if TYPE_CHECKING:
    import pandas as pd


def _unreadable(path: Path, what: str, exc: BaseException) -> DataContractError:
    detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return DataContractError(
        f"{path}: not a readable {what} (corrupted, truncated or not written by kinect-nao): "
        f"{detail[:200]}"
    )


def save_arrays(path: str | Path, arrays: Mapping[str, np.ndarray]) -> Path:
    """Write named arrays as an uncompressed ``.npz``, atomically (no object arrays)."""
    clean = {k: np.asarray(v) for k, v in arrays.items()}
    bad = [k for k, v in clean.items() if v.dtype == object]
    if bad:
        raise TypeError(f"object arrays cannot be saved without pickle: {bad}")
    return write_with_atomic(path, lambda tmp: np.savez(tmp, **clean), suffix=".npz")


def load_arrays(path: str | Path, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Read a ``.npz`` written by :func:`save_arrays` (never unpickles).

    Parameters
    ----------
    path : str or Path
    required : tuple of str
        Names that must be present.

    Raises
    ------
    DataContractError
        Missing, unreadable, pickled content, or a required array missing.
    """
    path = Path(path)
    if not path.is_file():
        raise DataContractError(f"{path}: file not found")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except ValueError as exc:  # object arrays need pickle: refused
        raise DataContractError(
            f"{path}: holds pickled objects; refused (it could run code)"
        ) from exc
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise _unreadable(path, "array archive", exc) from None
    missing = [k for k in required if k not in arrays]
    if missing:
        raise DataContractError(f"{path}: incompatible model file, lacks {', '.join(missing)}")
    return arrays


def load_torch_weights(path: str | Path) -> dict[str, Any]:
    """``torch.load(path, weights_only=True)`` on the CPU, with a clear error."""
    import pickle

    import torch

    path = Path(path)
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        raise DataContractError(
            f"{path}: holds objects other than weights; refused (it could run code)"
        ) from exc
    except (OSError, EOFError, RuntimeError, ValueError, zipfile.BadZipFile) as exc:
        raise _unreadable(path, "torch weights file", exc) from None


def read_parquet(path: str | Path, columns: list[str] | None = None) -> pd.DataFrame:
    """Return a Parquet file as a pandas DataFrame, with a clear error for a bad file."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.exists():
        raise DataContractError(f"{path}: file not found")
    try:
        return pq.read_table(path, columns=columns).to_pandas()
    except (OSError, pa.ArrowException, ValueError) as exc:
        raise _unreadable(path, "Parquet file", exc) from None


# --------------------------------------------------------------------------- plain-array MLP

_ACTIVATIONS = ("identity", "logistic", "tanh", "relu")


def mlp_to_arrays(pipeline: Any) -> dict[str, np.ndarray]:
    """Return a fitted ``StandardScaler`` → ``MLPClassifier`` pipeline as plain arrays.

    Returns
    -------
    dict
        ``mean``, ``scale`` (n_inputs,), ``classes`` (n_classes,), ``activation``,
        ``out_activation`` (0-d str arrays), ``n_layers`` and ``W<i>``, ``b<i>`` per layer.
    """
    scaler, mlp = pipeline[0], pipeline[-1]
    arrays: dict[str, np.ndarray] = {
        "mean": np.asarray(scaler.mean_, dtype=np.float64),
        "scale": np.asarray(scaler.scale_, dtype=np.float64),
        "classes": np.asarray(mlp.classes_),
        "activation": np.array(mlp.activation),
        "out_activation": np.array(mlp.out_activation_),
        "n_layers": np.array(len(mlp.coefs_)),
    }
    for i, (w, b) in enumerate(zip(mlp.coefs_, mlp.intercepts_, strict=True)):
        arrays[f"W{i}"], arrays[f"b{i}"] = np.asarray(w), np.asarray(b)
    return arrays


class ArrayMLP:
    """The forward pass of a scikit-learn MLP pipeline, from :func:`mlp_to_arrays`.

    Parameters
    ----------
    arrays : dict
        As :func:`mlp_to_arrays` returns (e.g. loaded by :func:`load_arrays`).
    path : str or Path
        Where they came from (for errors).

    Raises
    ------
    DataContractError
        Layer shapes that do not chain, or an unknown activation.
    """

    def __init__(self, arrays: Mapping[str, np.ndarray], path: str | Path = "") -> None:
        try:
            n = int(arrays["n_layers"])
            self.weights = [np.asarray(arrays[f"W{i}"], dtype=np.float64) for i in range(n)]
            self.biases = [np.asarray(arrays[f"b{i}"], dtype=np.float64) for i in range(n)]
            self.mean = np.asarray(arrays["mean"], dtype=np.float64)
            self.scale = np.asarray(arrays["scale"], dtype=np.float64)
            self.classes_ = np.asarray(arrays["classes"])
            self.activation = str(arrays["activation"])
            self.out_activation = str(arrays["out_activation"])
        except (KeyError, ValueError, TypeError) as exc:
            raise DataContractError(f"{path}: incompatible MLP model file ({exc})") from None
        dims = [self.mean.size] + [w.shape[1] if w.ndim == 2 else -1 for w in self.weights]
        chained = all(
            w.ndim == 2 and w.shape[0] == dims[i] and b.shape == (w.shape[1],)
            for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True))
        )
        if not chained or self.scale.shape != self.mean.shape or n < 1:
            raise DataContractError(
                f"{path}: incompatible MLP model file (layer shapes do not chain)"
            )
        if self.activation not in _ACTIVATIONS or self.out_activation not in (
            "softmax",
            "logistic",
        ):
            raise DataContractError(f"{path}: incompatible MLP model file (unknown activation)")

    @property
    def n_inputs(self) -> int:
        """Number of input features."""
        return int(self.mean.size)

    def predict_proba(self, X: np.ndarray) -> np.ndarray:
        """Class probabilities, shape (n, n_classes), as ``MLPClassifier.predict_proba``."""
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_inputs:
            raise DataContractError(
                f"the MLP expects {self.n_inputs} inputs per sequence, got {X.shape[-1]}"
            )
        h = (X - self.mean) / self.scale
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = h @ w + b
            if i < len(self.weights) - 1:
                h = _activate(h, self.activation)
        if self.out_activation == "logistic":
            p = 1.0 / (1.0 + np.exp(-h[:, 0]))
            return np.column_stack([1.0 - p, p])
        h = h - h.max(axis=1, keepdims=True)
        e = np.exp(h)
        return e / e.sum(axis=1, keepdims=True)


def _activate(h: np.ndarray, name: str) -> np.ndarray:
    if name == "relu":
        return np.maximum(h, 0.0)
    if name == "tanh":
        return np.tanh(h)
    if name == "logistic":
        return 1.0 / (1.0 + np.exp(-h))
    return h
