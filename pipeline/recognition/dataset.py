"""The recognition stage's view of the tensor dataset.

Evaluation accepts the preprocess stage's ``TensorDataset`` (or anything with the
attributes ``X, y, lengths, groups, classes`` and optionally ``recording_ids,
feature_names, pad_mode``) without importing it, and checks the contract once here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.errors import DataContractError
from pipeline.recognition.sequences import PAD_MODES, check_tensor


@dataclass
class RecognitionData:
    """Padded joint-angle tensors with labels and subjects.

    Attributes
    ----------
    X : ndarray, shape (n, frames, features), float32, zero-padded
    y : ndarray of int64, shape (n,)
        Indices into ``classes``.
    lengths : ndarray of int64, shape (n,)
        True sequence lengths.
    groups : ndarray of str, shape (n,)
        Subject ids.
    classes : list of str
    recording_ids : ndarray of str, shape (n,)
    feature_names : list of str or None
    pad_mode : str
    """

    X: np.ndarray
    y: np.ndarray
    lengths: np.ndarray
    groups: np.ndarray
    classes: list[str]
    recording_ids: np.ndarray
    feature_names: list[str] | None = None
    pad_mode: str = "post"

    @property
    def labels(self) -> np.ndarray:
        """Class names of the items, shape (n,)."""
        return np.asarray(self.classes, dtype=object)[self.y].astype(str)

    def __len__(self) -> int:
        return len(self.y)


def as_recognition_data(ds: Any, pad_mode: str | None = None) -> RecognitionData:
    """Check a tensor dataset against the contract and return a :class:`RecognitionData`.

    Parameters
    ----------
    ds : TensorDataset-like
        Attributes ``X``, ``y``, ``lengths``, ``groups``, ``classes``; optional
        ``recording_ids`` (default ``"rec<i>"``), ``feature_names``, ``pad_mode``.
    pad_mode : str, optional
        Used when ``ds`` has no ``pad_mode`` (default ``"post"``).

    Raises
    ------
    DataContractError
        Missing attributes, wrong shapes, labels outside ``classes``, bad lengths.
    """
    if isinstance(ds, RecognitionData):
        return ds
    missing = [a for a in ("X", "y", "lengths", "groups", "classes") if not hasattr(ds, a)]
    if missing:
        raise DataContractError(f"tensor dataset lacks {', '.join(missing)}")
    X = check_tensor(ds.X)
    n = len(X)
    y = np.asarray(ds.y)
    if y.shape != (n,) or not np.issubdtype(y.dtype, np.integer):
        raise DataContractError(f"y must be {n} integer class indices, got {y.dtype} {y.shape}")
    classes = [str(c) for c in ds.classes]
    if n and (y.min() < 0 or y.max() >= len(classes)):
        raise DataContractError(f"y holds indices outside [0, {len(classes)}) of the class list")
    lengths = np.asarray(ds.lengths, dtype=np.int64)
    if lengths.shape != (n,) or (n and (lengths.min() < 1 or lengths.max() > X.shape[1])):
        raise DataContractError(f"lengths must be {n} values in [1, {X.shape[1]}]")
    groups = np.asarray(ds.groups).astype(str)
    if groups.shape != (n,):
        raise DataContractError(f"groups must have shape ({n},), got {groups.shape}")
    rec_ids = getattr(ds, "recording_ids", None)
    rec_ids = (
        np.array([f"rec{i}" for i in range(n)])
        if rec_ids is None
        else np.asarray(rec_ids).astype(str)
    )
    if rec_ids.shape != (n,):
        raise DataContractError(f"recording_ids must have shape ({n},), got {rec_ids.shape}")
    names = getattr(ds, "feature_names", None)
    names = [str(f) for f in names] if names is not None else None
    if names is not None and len(names) != X.shape[2]:
        raise DataContractError(f"{len(names)} feature names for {X.shape[2]} features")
    mode = getattr(ds, "pad_mode", None) or pad_mode or "post"
    if mode not in PAD_MODES:
        raise DataContractError(f"unknown pad mode {mode!r}")
    return RecognitionData(X, y.astype(np.int64), lengths, groups, classes, rec_ids, names, mode)
