"""Between padded tensors and variable-length sequences.

The recognisers receive the tensor contract of ``pipeline.preprocess.tensors``:
``X`` of shape (n_sequences, pad_length, n_features), zero-padded with a pad
mode (``"post"``, ``"pre"`` or ``"centre"``), plus the true ``lengths``. The CNN
uses the padded tensor as the paper does; the HMM and MLP baselines use only the
valid frames, which these helpers cut out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pipeline.errors import DataContractError
from pipeline.options import PadMode, options_of

PAD_MODES = options_of(PadMode)


def pad_offsets(lengths: np.ndarray, pad_length: int, pad_mode: str = "post") -> np.ndarray:
    """Index of the first valid frame of each padded sequence.

    Parameters
    ----------
    lengths : array-like of int, shape (n_sequences,)
        True sequence lengths (frames), each in ``[0, pad_length]``.
    pad_length : int
        Padded length (the tensor's second axis).
    pad_mode : {"post", "pre", "centre"}
        ``post``: data then zeros; ``pre``: zeros then data; ``centre``: the data in
        the middle with ``(pad_length - length) // 2`` zeros before it and the rest after.

    Returns
    -------
    ndarray of int, shape (n_sequences,)
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    if pad_mode == "post":
        return np.zeros_like(lengths)
    if pad_mode == "pre":
        return pad_length - lengths
    if pad_mode == "centre":
        return (pad_length - lengths) // 2
    raise DataContractError(f"unknown pad mode {pad_mode!r} (expected one of {PAD_MODES})")


def infer_lengths(X: np.ndarray, pad_mode: str = "post") -> np.ndarray:
    """Sequence lengths recovered from zero padding (when ``lengths`` is not given).

    A frame counts as padding when every feature is exactly 0; the length is the
    span from the first to the last non-zero frame (so all-zero frames *inside*
    a motion are kept). Prefer the tensor's recorded ``lengths``: a motion that
    really ends on an exact all-zero pose would be measured one frame short.

    Parameters
    ----------
    X : ndarray, shape (n_sequences, pad_length, n_features)
    pad_mode : {"post", "pre", "centre"}

    Returns
    -------
    ndarray of int, shape (n_sequences,)
    """
    X = np.asarray(X)
    nonzero = np.any(X != 0, axis=2)  # (n, L)
    any_frame = nonzero.any(axis=1)
    L = X.shape[1]
    first = np.argmax(nonzero, axis=1)
    last = L - 1 - np.argmax(nonzero[:, ::-1], axis=1)
    if pad_mode == "post":
        lengths = last + 1
    elif pad_mode == "pre":
        lengths = L - first
    elif pad_mode == "centre":
        lengths = last - first + 1
    else:
        raise DataContractError(f"unknown pad mode {pad_mode!r} (expected one of {PAD_MODES})")
    return np.where(any_frame, lengths, 0).astype(np.int64)


def unpad_sequences(
    X: np.ndarray | Sequence[np.ndarray],
    lengths: np.ndarray | None = None,
    pad_mode: str = "post",
) -> list[np.ndarray]:
    """Cut the valid frames out of each sequence.

    Parameters
    ----------
    X : ndarray, shape (n_sequences, pad_length, n_features), or list of arrays
        A padded tensor, or already a list of (length_i, n_features) arrays (returned
        as float arrays, ``lengths`` then ignored).
    lengths : array-like of int, shape (n_sequences,), optional
        True lengths; inferred from the zero padding when omitted.
    pad_mode : {"post", "pre", "centre"}

    Returns
    -------
    list of ndarray, each shape (length_i, n_features)

    Raises
    ------
    DataContractError
        Lengths of the wrong shape or outside ``[1, pad_length]``.
    """
    if not isinstance(X, np.ndarray):
        seqs = [np.asarray(s, dtype=np.float64) for s in X]
        if any(s.ndim != 2 or len(s) == 0 for s in seqs):
            raise DataContractError(
                "each sequence must be a non-empty (n_frames, n_features) array"
            )
        return seqs
    if X.ndim != 3:
        raise DataContractError(f"X must have shape (n, frames, features), got {X.shape}")
    n, L, _ = X.shape
    lengths = infer_lengths(X, pad_mode) if lengths is None else np.asarray(lengths, dtype=np.int64)
    if lengths.shape != (n,):
        raise DataContractError(f"lengths must have shape ({n},), got {lengths.shape}")
    if n and (lengths.min() < 1 or lengths.max() > L):
        raise DataContractError(
            f"lengths must lie in [1, {L}], got [{lengths.min()}, {lengths.max()}]"
        )
    starts = pad_offsets(lengths, L, pad_mode)
    return [X[i, s : s + n_i] for i, (s, n_i) in enumerate(zip(starts, lengths, strict=True))]


def check_tensor(X: np.ndarray, name: str = "X") -> np.ndarray:
    """``X`` as a float32 (n, frames, features) array, or a clear DataContractError."""
    X = np.asarray(X)
    if X.ndim != 3:
        raise DataContractError(f"{name} must have shape (n, frames, features), got {X.shape}")
    if not np.issubdtype(X.dtype, np.number):
        raise DataContractError(f"{name} must be numeric, got dtype {X.dtype}")
    X = X.astype(np.float32, copy=False)
    if not np.isfinite(X).all():
        raise DataContractError(f"{name} contains NaN or infinite values")
    return X
