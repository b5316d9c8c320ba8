"""Zero-padded (N, L, F) tensors for the recognisers (paper: 120 × 14, zero padding).

* Features: ``FEATURE_SETS[settings.feature_set]`` (``paper14``: L/R ShoulderPitch,
  ShoulderRoll, ElbowYaw, ElbowRoll, HipRoll, HipPitch, KneePitch).
* Padding (``pad_mode``): ``"post"`` zeros after the data, ``"pre"`` before it,
  ``"centre"`` split (the extra zero, if odd, goes after).
* Sequences longer than ``pad_length`` are never silently cut (``long_rule``):
  ``"resample"`` time-normalises them uniformly to exactly ``pad_length`` frames by
  linear interpolation (first and last frames kept); ``"extend"`` grows the tensor
  length to the longest sequence. The rule and the number of sequences it affected
  (``n_long``) are stored with the tensors.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.atomic import write_json_atomic, write_with_atomic
from pipeline.config import TensorSettings
from pipeline.errors import DataContractError
from pipeline.joints import FEATURE_SETS

PAD_MODES = ("post", "pre", "centre")
LONG_RULES = ("resample", "extend")


@dataclass
class TensorDataset:
    """Padded sequences with labels and groups.

    Attributes
    ----------
    X : ndarray, shape (N, pad_length, F), float32
        Zero-padded feature sequences (radians for angle features).
    y : ndarray, shape (N,), int64
        Class index into ``classes``.
    lengths : ndarray, shape (N,), int64
        Data frames per sequence (after the long rule), ≤ pad_length.
    groups : ndarray, shape (N,), str
        Subject id of each sequence (for subject-independent splits).
    recording_ids : ndarray, shape (N,), str
    classes : list of str
    feature_names : list of str
    pad_length : int
    pad_mode : str
    long_rule : str
    n_long : int
        Sequences longer than the configured pad length (resampled, or the reason
        the length was extended).
    """

    X: np.ndarray
    y: np.ndarray
    lengths: np.ndarray
    groups: np.ndarray
    recording_ids: np.ndarray
    classes: list[str]
    feature_names: list[str]
    pad_length: int
    pad_mode: str
    long_rule: str
    n_long: int

    def summary(self) -> dict:
        """JSON-ready description (the sidecar of :func:`save_tensors`)."""
        counts = (
            np.bincount(self.y, minlength=len(self.classes))
            if self.y.size
            else np.zeros(len(self.classes))
        )
        return {
            "shape": list(self.X.shape),
            "classes": list(self.classes),
            "class_counts": {c: int(k) for c, k in zip(self.classes, counts, strict=True)},
            "feature_names": list(self.feature_names),
            "pad_length": int(self.pad_length),
            "pad_mode": self.pad_mode,
            "long_rule": self.long_rule,
            "n_long": int(self.n_long),
            "n_sequences": int(self.X.shape[0]),
            "n_groups": int(np.unique(self.groups).size),
            "length_min": int(self.lengths.min()) if self.lengths.size else 0,
            "length_max": int(self.lengths.max()) if self.lengths.size else 0,
        }


def pad_sequences(
    seqs: Sequence[np.ndarray], length: int = 120, mode: str = "post"
) -> tuple[np.ndarray, np.ndarray]:
    """Zero-pad variable-length sequences to one length.

    Parameters
    ----------
    seqs : sequence of array-like, each shape (t_i, F)
        Sequences with the same feature count F.
    length : int
        Output length; every t_i must be ≤ length (apply a long rule first).
    mode : {"post", "pre", "centre"}
        Where the zeros go.

    Returns
    -------
    X : ndarray, shape (N, length, F), float32
    lengths : ndarray, shape (N,), int64

    Raises
    ------
    ValueError
        A sequence longer than ``length`` (never cut silently), mixed F, or a bad mode.
    """
    if mode not in PAD_MODES:
        raise ValueError(f"mode must be one of {PAD_MODES}, got {mode!r}")
    arrays = [np.asarray(s, dtype=np.float32) for s in seqs]
    lengths = np.array([a.shape[0] for a in arrays], dtype=np.int64)
    n_feat = {a.shape[1] for a in arrays if a.ndim == 2}
    if any(a.ndim != 2 for a in arrays) or len(n_feat) > 1:
        raise ValueError("every sequence must be 2-D (t_i, F) with the same F")
    if lengths.size and lengths.max() > length:
        raise ValueError(
            f"{int((lengths > length).sum())} sequence(s) longer than length={length} "
            f"(max {int(lengths.max())}); apply a long rule (resample/extend) first"
        )
    f = n_feat.pop() if n_feat else 0
    x = np.zeros((len(arrays), length, f), dtype=np.float32)
    for i, a in enumerate(arrays):
        t = a.shape[0]
        start = {"post": 0, "pre": length - t, "centre": (length - t) // 2}[mode]
        x[i, start : start + t] = a
    return x, lengths


def time_normalise(seq: np.ndarray, length: int) -> np.ndarray:
    """Uniformly resample a sequence to ``length`` frames by linear interpolation.

    Parameters
    ----------
    seq : array-like, shape (t, F)
    length : int
        Output frames; the first and last input frames are kept.

    Returns
    -------
    ndarray, shape (length, F), float64
    """
    x = np.asarray(seq, dtype=np.float64)
    t = x.shape[0]
    if t == length:
        return x.copy()
    if t == 1:
        return np.repeat(x, length, axis=0)
    pos = np.linspace(0.0, t - 1, length)
    i0 = np.minimum(np.floor(pos).astype(np.int64), t - 2)
    w = (pos - i0)[:, None]
    return x[i0] * (1.0 - w) + x[i0 + 1] * w


def _split_recordings(
    frames_df: pd.DataFrame, features: list[str], ids: list[str]
) -> list[np.ndarray]:
    sub = frames_df[frames_df["recording_id"].isin(ids)]
    order = np.lexsort((sub["frame"].to_numpy(), sub["recording_id"].astype(str).to_numpy()))
    rid = sub["recording_id"].astype(str).to_numpy()[order]
    values = sub[features].to_numpy(dtype=np.float64)[order]
    uniq, start = np.unique(rid, return_index=True)
    bounds = dict(zip(uniq, np.append(start[1:], rid.size), strict=True))
    starts = dict(zip(uniq, start, strict=True))
    return [values[starts[r] : bounds[r]] for r in ids]


def labels_and_groups_from_ledger(ledger_df: pd.DataFrame) -> tuple[dict[str, str], dict[str, str]]:
    """``labels`` and ``groups`` for :func:`build_tensors` from the recordings ledger.

    Keeps processed recordings with a non-empty ``label``; groups are ``subject``.
    """
    usable = ledger_df[
        (ledger_df["status"] == "processed") & (ledger_df["label"].astype(str) != "")
    ]
    ids = usable["recording_id"].astype(str)
    labels = dict(zip(ids, usable["label"].astype(str), strict=True))
    groups = dict(zip(ids, usable["subject"].astype(str), strict=True))
    return labels, groups


def build_tensors(
    frames_df: pd.DataFrame,
    labels: Mapping[str, str],
    groups: Mapping[str, str],
    settings: TensorSettings | None = None,
    classes: Sequence[str] | None = None,
) -> TensorDataset:
    """Padded feature tensors of the labelled recordings in an angle table.

    Parameters
    ----------
    frames_df : pandas.DataFrame
        Angle frames (``recording_id``, ``frame`` and the feature columns), e.g.
        :func:`~pipeline.preprocess.store.read_angles`.
    labels : mapping
        recording_id → class name; recordings absent here (or with "") are left out.
    groups : mapping
        recording_id → subject id (every labelled recording needs one).
    settings : TensorSettings, optional
        ``pad_length``, ``pad_mode``, ``long_rule``, ``feature_set``.
    classes : sequence of str, optional
        Class order (default: sorted labels).

    Returns
    -------
    TensorDataset
        Sequences ordered by recording_id.

    Raises
    ------
    DataContractError
        Missing feature columns, no labelled recording in the table, a labelled
        recording without a group, or a label outside ``classes``.
    """
    s = settings or TensorSettings()
    if s.pad_mode not in PAD_MODES or s.long_rule not in LONG_RULES:
        raise ValueError(f"bad pad_mode {s.pad_mode!r} or long_rule {s.long_rule!r}")
    features = list(FEATURE_SETS[s.feature_set])
    missing = [c for c in ["recording_id", "frame", *features] if c not in frames_df.columns]
    if missing:
        raise DataContractError(
            f"angle frames lack columns {missing} (feature set {s.feature_set!r})"
        )
    present = set(frames_df["recording_id"].astype(str).unique())
    ids = sorted(r for r, lab in labels.items() if lab and str(r) in present)
    if not ids:
        raise DataContractError("no labelled recording found in the angle frames")
    no_group = [r for r in ids if r not in groups]
    if no_group:
        raise DataContractError(
            f"{len(no_group)} labelled recording(s) without a group, e.g. {no_group[0]!r}"
        )
    class_list = sorted({labels[r] for r in ids}) if classes is None else list(classes)
    index = {c: i for i, c in enumerate(class_list)}
    unknown = sorted({labels[r] for r in ids} - set(index))
    if unknown:
        raise DataContractError(f"labels {unknown} are not in classes {class_list}")

    seqs = _split_recordings(frames_df, features, ids)
    raw_lengths = np.array([q.shape[0] for q in seqs])
    n_long = int((raw_lengths > s.pad_length).sum())
    length = s.pad_length
    if s.long_rule == "extend":
        length = max(s.pad_length, int(raw_lengths.max()))
    else:
        seqs = [time_normalise(q, length) if q.shape[0] > length else q for q in seqs]
    x, lengths = pad_sequences(seqs, length, s.pad_mode)
    return TensorDataset(
        X=x,
        y=np.array([index[labels[r]] for r in ids], dtype=np.int64),
        lengths=lengths,
        groups=np.array([str(groups[r]) for r in ids]),
        recording_ids=np.array(ids),
        classes=class_list,
        feature_names=features,
        pad_length=int(length),
        pad_mode=s.pad_mode,
        long_rule=s.long_rule,
        n_long=n_long,
    )


def sidecar_path(path_npz: str | Path) -> Path:
    """The JSON sidecar beside a tensor file (``tensors.npz`` → ``tensors.json``)."""
    return Path(path_npz).with_suffix(".json")


def save_tensors(ds: TensorDataset, path_npz: str | Path) -> Path:
    """Write ``ds`` as ``.npz`` plus a JSON sidecar, both atomically.

    Returns
    -------
    Path
        The ``.npz`` file.
    """
    path = Path(path_npz)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                X=ds.X.astype(np.float32),
                y=ds.y.astype(np.int64),
                lengths=ds.lengths.astype(np.int64),
                groups=ds.groups.astype(str),
                recording_ids=ds.recording_ids.astype(str),
            )

    write_with_atomic(path, write, suffix=".npz")
    write_json_atomic(sidecar_path(path), ds.summary())
    return path


def load_tensors(path: str | Path) -> TensorDataset:
    """Read a tensor file written by :func:`save_tensors` (and its sidecar).

    Raises
    ------
    DataContractError
        The file or its sidecar is missing, or they disagree.
    """
    path = Path(path)
    side = sidecar_path(path)
    if not path.is_file() or not side.is_file():
        raise DataContractError(f"tensor file {path} or its sidecar {side.name} is missing")
    meta = json.loads(side.read_text(encoding="utf-8"))
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in ("X", "y", "lengths", "groups", "recording_ids")}
    if list(arrays["X"].shape) != meta["shape"]:
        raise DataContractError(
            f"{path}: X shape {arrays['X'].shape} differs from the sidecar {meta['shape']}"
        )
    return TensorDataset(
        **arrays,
        classes=list(meta["classes"]),
        feature_names=list(meta["feature_names"]),
        pad_length=int(meta["pad_length"]),
        pad_mode=str(meta["pad_mode"]),
        long_rule=str(meta["long_rule"]),
        n_long=int(meta["n_long"]),
    )
