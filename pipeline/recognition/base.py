"""The interface every motion recogniser shares, and saving with a JSON sidecar.

A classifier stores its parameters in ``__init__`` and learns in ``fit`` (the
scikit-learn convention), so the CNN and the HMM and MLP baselines are
interchangeable in evaluation::

    clf.fit(X, y, lengths=None, X_val=None, y_val=None, lengths_val=None)
    clf.predict(X, lengths=None)        -> labels, shape (n,)
    clf.predict_proba(X, lengths=None)  -> shape (n, n_classes), rows sum to 1
    clf.save(path)                      -> sidecar path
    MotionClassifier.load(path)         -> the saved classifier

``y`` may hold any labels (class names or integers); ``classes_`` is their sorted
set, and ``predict`` returns labels of the same kind. A saved model is two files in
one folder: the model (``model.pt`` or ``model.npz``) and ``model.json``, the
sidecar, written last, which records the classes, the feature (joint) order, the
configuration, the training data hash, metrics, library versions, the seed and the
SHA-256 of the model file (so a model/sidecar pair from two different runs is
refused at load time).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any, ClassVar, Self

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from pipeline import layout
from pipeline.errors import DataContractError, PipelineError
from pipeline.recognition.methods import ESTIMATORS

SIDECAR_NAME = layout.MODEL_SIDECAR_FILE
SIDECAR_FORMAT = "kinect-nao-model"
SIDECAR_VERSION = 1



def training_data_hash(X: Any, y: Any, lengths: Any = None) -> str:
    """SHA-256 identifying a training set.

    Hashes ``X`` as C-ordered float32 bytes (for a list of sequences, each one in
    turn), then the labels as UTF-8 text joined by newlines, then ``lengths`` as
    int64 bytes when given.

    Parameters
    ----------
    X : ndarray, shape (n, frames, features), or list of (frames_i, features) arrays
    y : array-like, shape (n,)
    lengths : array-like of int, shape (n,), optional

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    h = hashlib.sha256()
    parts = [X] if isinstance(X, np.ndarray) else list(X)
    for part in parts:
        h.update(np.ascontiguousarray(part, dtype=np.float32).tobytes())
    h.update("\n".join(str(v) for v in np.asarray(y).tolist()).encode("utf-8"))
    if lengths is not None:
        h.update(np.ascontiguousarray(lengths, dtype=np.int64).tobytes())
    return h.hexdigest()


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def library_versions() -> dict[str, str | None]:
    """Versions of the libraries a saved model depends on (None when not installed)."""
    out: dict[str, str | None] = {}
    for dist in ("torch", "scikit-learn", "hmmlearn", "numpy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def softmax(scores: np.ndarray, axis: int = -1) -> np.ndarray:
    """Numerically stable softmax; rows that are all ``-inf`` become uniform.

    Parameters
    ----------
    scores : ndarray, shape (n, n_classes)

    Returns
    -------
    ndarray, shape (n, n_classes), rows summing to 1
    """
    scores = np.asarray(scores, dtype=np.float64)
    m = np.max(scores, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    e = np.exp(scores - m)
    total = e.sum(axis=axis, keepdims=True)
    n = scores.shape[axis]
    return np.where(total > 0, e / np.where(total > 0, total, 1.0), 1.0 / n)


def resolve_model_paths(path: str | Path, model_file: str | None = None) -> tuple[Path, Path]:
    """Resolve the (model file, sidecar) pair of a folder, a model file or a sidecar path.

    Parameters
    ----------
    path : str or Path
        A model folder (``<dir>/model.*`` + ``<dir>/model.json``), a sidecar
        ``*.json``, or a model file (its sidecar is the same name with ``.json``).
    model_file : str, optional
        The model file name to use inside a folder (when saving).
    """
    path = Path(path)
    if path.suffix == ".json":
        return path.parent / (model_file or ""), path
    if path.is_dir() or not path.suffix:
        return path / (model_file or ""), path / SIDECAR_NAME
    return path, path.with_suffix(".json")


def read_sidecar(path: str | Path) -> dict[str, Any]:
    """Read the sidecar of a saved model (folder, model file or the sidecar itself).

    Raises
    ------
    DataContractError
        Missing, unreadable or not a kinect-nao model sidecar.
    """
    _, sidecar = resolve_model_paths(path)
    if not sidecar.is_file():
        raise DataContractError(f"{sidecar}: model sidecar not found")
    try:
        meta = json.loads(sidecar.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataContractError(f"{sidecar}: unreadable model sidecar: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != SIDECAR_FORMAT:
        raise DataContractError(f"{sidecar}: not a {SIDECAR_FORMAT} sidecar")
    if meta.get("estimator") not in ESTIMATORS:
        raise DataContractError(f"{sidecar}: unknown estimator {meta.get('estimator')!r}")
    return meta


@dataclass(frozen=True)
class EncodedFit:
    """What a recogniser's ``_fit_encoded`` learns from (labels encoded as ``classes_`` indices).

    Attributes
    ----------
    X : ndarray, shape (n, frames, features), or list of (frames_i, features) arrays
        Training sequences as passed to :meth:`MotionClassifier.fit`.
    y : ndarray of int64, shape (n,)
        Their labels as indices into ``classes_``.
    lengths : array-like of int, shape (n,), or None
        True sequence lengths (None: inferred from the zero padding).
    X_val, y_val, lengths_val : optional
        The validation set of the same form (``y_val`` encoded; -1 for unseen labels).
    """

    X: Any
    y: np.ndarray
    lengths: Any = None
    X_val: Any = None
    y_val: np.ndarray | None = None
    lengths_val: Any = None


def _estimator_class(name: str) -> type[MotionClassifier]:
    return ESTIMATORS[name].estimator_class()


class MotionClassifier(ClassifierMixin, BaseEstimator):
    """Base class: label encoding, predict and save/load.

    A scikit-learn estimator: ``get_params``/``set_params``/``repr`` come from
    ``BaseEstimator`` (parameters are the ``__init__`` arguments, stored as given), so
    ``sklearn.base.clone`` and ``check_is_fitted`` work.

    Subclasses set ``estimator_name`` and ``model_file`` and implement
    ``_fit_encoded``, ``_predict_proba_encoded``, ``_write_model``, ``_read_model``
    and optionally ``_state`` (extra JSON-able fitted facts for the sidecar).
    """

    estimator_name: ClassVar[str] = ""
    model_file: ClassVar[str] = ""
    #: Constructor parameters not written to the sidecar (callables such as loggers).
    _runtime_params: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def _param_names(cls) -> list[str]:
        return list(cls._get_param_names())

    def config(self) -> dict[str, Any]:
        """JSON-able constructor parameters (what the sidecar records as ``config``)."""
        out = {}
        for key, value in self.get_params().items():
            if key in self._runtime_params:
                continue
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    # -- labels --------------------------------------------------------------------
    def _encode(self, y: Any, name: str = "y") -> np.ndarray:
        """Labels → indices into ``classes_``; labels not in ``classes_`` become -1."""
        y = np.asarray(y)
        if y.ndim != 1:
            raise DataContractError(f"{name} must be one-dimensional, got shape {y.shape}")
        idx = np.searchsorted(self.classes_, y)
        idx = np.clip(idx, 0, len(self.classes_) - 1)
        known = self.classes_[idx] == y
        return np.where(known, idx, -1).astype(np.int64)

    def _check_fitted(self) -> None:
        try:
            check_is_fitted(self, "classes_")
        except NotFittedError:
            raise DataContractError(f"{type(self).__name__} is not fitted yet; call fit first") from None

    # -- the estimator interface ------------------------------------------------------
    def fit(
        self,
        X: Any,
        y: Any,
        lengths: Any = None,
        X_val: Any = None,
        y_val: Any = None,
        lengths_val: Any = None,
        *,
        feature_names: list[str] | tuple[str, ...] | None = None,
    ) -> Self:
        """Learn from training sequences (and a validation set where the method uses one).

        Parameters
        ----------
        X : ndarray, shape (n, frames, features), float32, zero-padded; or a list of
            (frames_i, features) arrays (HMM and MLP only)
            Joint-angle sequences, radians.
        y : array-like, shape (n,)
            Class labels (names or integers).
        lengths : array-like of int, shape (n,), optional
            True sequence lengths (inferred from the zero padding when omitted).
        X_val, y_val, lengths_val : optional
            Validation set of the same form (CNN: checkpoint and early stopping).
        feature_names : sequence of str, optional
            Names of the feature axis (e.g. the 14 NAO joints), stored in the sidecar.

        Returns
        -------
        self
        """
        y_arr = np.asarray(y)
        if y_arr.ndim != 1 or len(y_arr) == 0:
            raise DataContractError("y must be a non-empty one-dimensional label array")
        if len(y_arr) != len(X):
            raise DataContractError(f"X has {len(X)} sequences but y has {len(y_arr)} labels")
        self.classes_ = np.unique(y_arr)
        y_enc = self._encode(y_arr)
        y_val_enc = None
        if X_val is not None:
            if y_val is None or len(y_val) != len(X_val):
                raise DataContractError("X_val needs y_val with one label per sequence")
            y_val_enc = self._encode(y_val, "y_val")
        self.feature_names_ = list(feature_names) if feature_names is not None else None
        self.training_data_sha256_ = training_data_hash(X, y_arr, lengths)
        self.n_train_ = len(y_arr)
        self.n_val_ = 0 if X_val is None else len(X_val)
        try:
            self._fit_encoded(EncodedFit(X, y_enc, lengths, X_val, y_val_enc, lengths_val))
        except BaseException:
            del self.classes_  # a failed fit leaves the estimator unfitted
            raise
        return self

    def predict_proba(self, X: Any, lengths: Any = None) -> np.ndarray:
        """Class probabilities.

        Parameters
        ----------
        X : ndarray, shape (n, frames, features), or list of arrays
        lengths : array-like of int, shape (n,), optional

        Returns
        -------
        ndarray, shape (n, n_classes), float64, columns in ``classes_`` order, rows sum to 1
        """
        self._check_fitted()
        return self._predict_proba_encoded(X, lengths)

    def predict(self, X: Any, lengths: Any = None) -> np.ndarray:
        """Most probable class label of each sequence, shape (n,)."""
        proba = self.predict_proba(X, lengths)
        return self.classes_[np.argmax(proba, axis=1)]

    def score(self, X: Any, y: Any, lengths: Any = None, sample_weight: Any = None) -> float:
        """(Weighted) accuracy on ``(X, y)``."""
        hit = self.predict(X, lengths) == np.asarray(y)
        return float(np.average(hit, weights=sample_weight))

    # -- persistence ------------------------------------------------------------------
    def save(
        self,
        path: str | Path,
        metrics: dict[str, Any] | None = None,
        extra: dict[str, Any] | None = None,
    ) -> Path:
        """Write the model and its JSON sidecar (both atomically, the sidecar last).

        Parameters
        ----------
        path : str or Path
            A folder (``model.*`` and ``model.json`` go inside) or a model file path.
        metrics : dict, optional
            Evaluation figures to record (e.g. test accuracy).
        extra : dict, optional
            Anything else JSON-able to record (dataset name, split, feature set).

        Returns
        -------
        Path
            The sidecar path.
        """
        from pipeline.atomic import write_json_atomic, write_with_atomic

        self._check_fitted()
        model_path, sidecar = resolve_model_paths(path, self.model_file)
        write_with_atomic(model_path, self._write_model, suffix=model_path.suffix)
        meta = {
            "format": SIDECAR_FORMAT,
            "format_version": SIDECAR_VERSION,
            "estimator": self.estimator_name,
            "model_file": model_path.name,
            "model_sha256": file_sha256(model_path),
            "classes": self.classes_.tolist(),
            "feature_names": self.feature_names_,
            "joint_order": self.feature_names_,
            "config": self.config(),
            "seed": getattr(self, "seed", None),
            "state": self._state(),
            "training_data_sha256": self.training_data_sha256_,
            "n_train": self.n_train_,
            "n_val": self.n_val_,
            "metrics": metrics,
            "library_versions": library_versions(),
            "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
            "extra": extra or {},
        }
        write_json_atomic(sidecar, meta)
        return sidecar

    @classmethod
    def load(cls, path: str | Path, **runtime: Any) -> MotionClassifier:
        """Load a saved classifier (folder, model file or sidecar path).

        Called on the base class it returns whichever estimator the sidecar names;
        called on a subclass it also checks that the sidecar is of that kind.

        Parameters
        ----------
        path : str or Path
        **runtime
            Runtime-only parameters (e.g. ``device="cpu"`` for the CNN).

        Raises
        ------
        DataContractError
            Missing files, a sidecar of another estimator, or a model file whose
            SHA-256 differs from the one the sidecar recorded.
        """
        meta = read_sidecar(path)
        target = _estimator_class(meta["estimator"])
        if cls is not MotionClassifier and not issubclass(target, cls):
            raise DataContractError(
                f"{path}: the sidecar describes a {meta['estimator']!r} model, not a {cls.__name__}"
            )
        _, sidecar = resolve_model_paths(path)
        model_path = sidecar.parent / meta["model_file"]
        if not model_path.is_file():
            raise DataContractError(f"{model_path}: model file named by {sidecar} is missing")
        if file_sha256(model_path) != meta["model_sha256"]:
            raise DataContractError(
                f"{model_path}: SHA-256 differs from its sidecar {sidecar} (model and sidecar "
                "come from different runs)"
            )
        params = {k: v for k, v in meta["config"].items() if k in target._param_names()}
        params.update(runtime)
        obj = target(**params)
        obj.classes_ = np.asarray(meta["classes"])
        obj.feature_names_ = meta.get("feature_names")
        obj.training_data_sha256_ = meta.get("training_data_sha256")
        obj.n_train_ = meta.get("n_train")
        obj.n_val_ = meta.get("n_val")
        obj.metadata_ = meta
        try:
            obj._read_model(model_path, meta.get("state") or {})
        except PipelineError:
            raise
        except Exception as exc:  # a damaged or incompatible file: one clear error naming it
            detail = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
            raise DataContractError(
                f"{model_path}: cannot load this {meta['estimator']} model (corrupted, truncated or "
                f"incompatible with this version): {detail}"
            ) from None
        return obj

    # -- subclass hooks -------------------------------------------------------------------
    def _fit_encoded(self, data: EncodedFit) -> None:
        raise NotImplementedError

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        raise NotImplementedError

    def _write_model(self, path: Path) -> None:
        raise NotImplementedError

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        raise NotImplementedError

    def _state(self) -> dict[str, Any]:
        return {}


def load_classifier(path: str | Path, **runtime: Any) -> MotionClassifier:
    """Load any saved recogniser (see :meth:`MotionClassifier.load`)."""
    return MotionClassifier.load(path, **runtime)
