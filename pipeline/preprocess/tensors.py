"""Zero-padded (N, L, F) tensors for the recognisers (paper: 120 × 14, zero padding).

* Features: the named feature set ``settings.feature_set`` (:mod:`pipeline.preprocess.features`;
  ``paper14``: L/R ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll, HipRoll, HipPitch,
  KneePitch). The file also keeps the raw material, all 24 NAO angles (``angles``) and,
  where the skeleton is known, the resampled joint positions (``positions``), so
  :func:`with_feature_set` derives any other feature set without a re-ingest.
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

from pipeline import layout
from pipeline.atomic import write_json_atomic, write_with_atomic
from pipeline.config import Settings, TensorSettings
from pipeline.errors import DataContractError
from pipeline.joints import KINECT_V2_JOINTS, NAO_JOINTS
from pipeline.options import LongRule, PadMode, options_of
from pipeline.preprocess.features import RawMaterial, feature_tensor, needs_positions

PAD_MODES = options_of(PadMode)
LONG_RULES = options_of(LongRule)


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
    angles : ndarray, shape (N, pad_length, 24), float32, or None
        Raw material: every NAO angle (``NAO_JOINTS`` order), padded like ``X``.
    positions : ndarray, shape (N, pad_length, 25, 3), float32, or None
        Raw material: resampled Kinect positions (metres, NaN = not valid), padded.
    feature_set : str
        Name of the feature set in ``X``.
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
    angles: np.ndarray | None = None
    positions: np.ndarray | None = None
    feature_set: str = "paper14"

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
            "feature_set": self.feature_set,
            "raw_material": [k for k in ("angles", "positions") if getattr(self, k) is not None],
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


def _labelled_ids(
    frames_df: pd.DataFrame,
    labels: Mapping[str, str],
    groups: Mapping[str, str],
    classes: Sequence[str] | None,
) -> tuple[list[str], list[str]]:
    """Sorted labelled recording ids present in the table, and the class order."""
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
    unknown = sorted({labels[r] for r in ids} - set(class_list))
    if unknown:
        raise DataContractError(f"labels {unknown} are not in classes {class_list}")
    return ids, class_list


def _pad_long(seqs: list[np.ndarray], s: TensorSettings) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Apply the long rule and pad: (X, lengths, pad length, n_long)."""
    raw_lengths = np.array([q.shape[0] for q in seqs])
    n_long = int((raw_lengths > s.pad_length).sum())
    length = s.pad_length
    if s.long_rule == "extend":
        length = max(s.pad_length, int(raw_lengths.max()))
    else:
        seqs = [time_normalise(q, length) if q.shape[0] > length else q for q in seqs]
    x, lengths = pad_sequences(seqs, length, s.pad_mode)
    return x, lengths, int(length), n_long


def skeleton_columns() -> list[str]:
    """``<Joint>_x, <Joint>_y, <Joint>_z`` of the 25 Kinect v2 joints (skeleton store, C1)."""
    return [f"{j}_{a}" for j in KINECT_V2_JOINTS for a in ("x", "y", "z")]


def _check_inputs(frames_df: pd.DataFrame, s: TensorSettings) -> None:
    if s.pad_mode not in PAD_MODES or s.long_rule not in LONG_RULES:
        raise ValueError(f"bad pad_mode {s.pad_mode!r} or long_rule {s.long_rule!r}")
    missing = [c for c in ["recording_id", "frame", *NAO_JOINTS] if c not in frames_df.columns]
    if missing:
        raise DataContractError(f"angle frames lack columns {missing}")


def _padded_positions(
    skeleton_df: pd.DataFrame | None, ids: list[str], s: TensorSettings
) -> np.ndarray | None:
    """(n, frames, 25, 3) positions padded like the angles, or None without a skeleton."""
    if skeleton_df is None:
        return None
    pos, _, length, _ = _pad_long(_split_recordings(skeleton_df, skeleton_columns(), ids), s)
    return pos.reshape(len(ids), length, len(KINECT_V2_JOINTS), 3)


def build_tensors(
    frames_df: pd.DataFrame,
    labels: Mapping[str, str],
    groups: Mapping[str, str],
    settings: TensorSettings | None = None,
    classes: Sequence[str] | None = None,
    skeleton_df: pd.DataFrame | None = None,
) -> TensorDataset:
    """Build padded feature tensors of the labelled recordings in an angle table.

    Parameters
    ----------
    frames_df : pandas.DataFrame
        Angle frames (``recording_id``, ``frame``, the 24 NAO joints; ``read_angles``).
    labels, groups : mapping
        recording_id → class name ("" or absent: left out); → subject id (required).
    settings : TensorSettings, optional
        ``pad_length``, ``pad_mode``, ``long_rule``, ``feature_set``.
    classes : sequence of str, optional
        Class order (default: sorted labels).
    skeleton_df : pandas.DataFrame, optional
        Resampled positions per angle frame (``recording_id``, ``frame``,
        :func:`skeleton_columns`: the C1 skeleton store), kept as raw material.

    Returns
    -------
    TensorDataset
        Sequences ordered by recording_id.

    Raises
    ------
    DataContractError
        Missing angle columns, no labelled recording, a labelled recording without a
        group, a label outside ``classes``, or positions needed without ``skeleton_df``.
    """
    s = settings or TensorSettings()
    _check_inputs(frames_df, s)
    ids, class_list = _labelled_ids(frames_df, labels, groups, classes)
    angles, lengths, length, n_long = _pad_long(
        _split_recordings(frames_df, list(NAO_JOINTS), ids), s
    )
    positions = _padded_positions(skeleton_df, ids, s)
    index = {c: i for i, c in enumerate(class_list)}
    ds = TensorDataset(
        X=angles[:, :, :0],
        y=np.array([index[labels[r]] for r in ids], dtype=np.int64),
        lengths=lengths,
        groups=np.array([str(groups[r]) for r in ids]),
        recording_ids=np.array(ids),
        classes=class_list,
        feature_names=[],
        pad_length=length,
        pad_mode=s.pad_mode,
        long_rule=s.long_rule,
        n_long=n_long,
        angles=angles,
        positions=positions,
    )
    return with_feature_set(ds, s.feature_set)


def raw_material(ds: TensorDataset) -> RawMaterial:
    """Return the :class:`~pipeline.preprocess.features.RawMaterial` of a tensor dataset."""
    from pipeline.recognition.sequences import pad_offsets

    if ds.angles is None:
        raise DataContractError(
            "these tensors keep no raw material (written before feature sets): re-run preprocess"
        )
    frames = ds.angles.shape[1]
    start = pad_offsets(ds.lengths, frames, ds.pad_mode)
    t = np.arange(frames)[None, :]
    valid = (t >= start[:, None]) & (t < (start + ds.lengths)[:, None])
    return RawMaterial(ds.angles, ds.positions, valid)


def with_feature_set(ds: TensorDataset, feature_set: str) -> TensorDataset:
    """Copy ``ds`` with ``X`` holding another feature set (from the raw material).

    Raises
    ------
    ConfigError
        Unknown feature set name.
    DataContractError
        No raw material, or positions needed and absent.
    """
    from dataclasses import replace

    if ds.angles is None and feature_set == ds.feature_set:
        return ds
    x, names = feature_tensor(raw_material(ds), feature_set)
    return replace(ds, X=x, feature_names=names, feature_set=feature_set)


def sidecar_path(path_npz: str | Path) -> Path:
    """Return the JSON sidecar beside a tensor file (``tensors.npz`` → ``tensors.json``)."""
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
                **{
                    k: getattr(ds, k).astype(np.float32)
                    for k in ("angles", "positions")
                    if getattr(ds, k) is not None
                },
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
        raw = {k: z[k] for k in ("angles", "positions") if k in z.files}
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
        feature_set=str(meta.get("feature_set", "paper14")),
        **raw,
    )


#: The raw-material cache beside ``tensors.npz`` (angles + positions of the same recordings).
RAW_TENSORS_FILE = layout.RAW_TENSORS_FILE


def resampled_skeleton(
    processed_dir: str | Path, recording_ids: Sequence[str], settings: Settings
) -> pd.DataFrame:
    """Resampled joint positions of recordings, in the skeleton store's layout (contract C1).

    Reads ``<processed>/skeleton/`` when the preprocess stage wrote it; otherwise re-reads
    the raw items (``items.json``) and resamples them exactly as
    :func:`~pipeline.preprocess.run.preprocess_recording` does (same grid, so one row
    per angle frame). This is the one place to swap when the store is everywhere.

    Parameters
    ----------
    processed_dir : str or Path
    recording_ids : sequence of str
    settings : Settings
        ``ingest`` and ``preprocess`` sections.

    Returns
    -------
    pandas.DataFrame
        ``recording_id``, ``frame``, then :func:`skeleton_columns` (float32, metres; NaN
        where the joint was not valid).
    """
    from pipeline.ingest.sources import RawItem, load_item
    from pipeline.preprocess.interpolate import resample_recording

    processed = Path(processed_dir)
    store_dir = layout.ProcessedLayout(processed).skeleton
    if store_dir.is_dir():
        from pipeline.preprocess import store

        if hasattr(store, "read_skeleton"):
            return store.read_skeleton(store_dir, recording_ids=list(recording_ids))
    items_path = layout.ProcessedLayout(processed).items
    if not items_path.is_file():
        raise DataContractError(f"{items_path} not found: cannot recover the joint positions")
    items = {d["item_id"]: RawItem(**d) for d in json.loads(items_path.read_text())}
    p = settings.preprocess
    frames = []
    for rid in recording_ids:
        rec = load_item(items[rid], settings.ingest)
        res, _ = resample_recording(rec, p.sample_rate_hz, p.inferred, p.max_gap_s)
        xyz = np.where(res.valid[..., None], res.positions, np.nan).reshape(res.n_frames, -1)
        df = pd.DataFrame(xyz.astype(np.float32), columns=skeleton_columns())
        df.insert(0, "frame", np.arange(res.n_frames, dtype=np.int32))
        df.insert(0, "recording_id", rid)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def load_feature_tensors(
    processed_dir: str | Path, settings: Settings, feature_set: str | None = None
) -> TensorDataset:
    """``<processed>/tensors.npz`` with ``X`` holding ``feature_set`` (default ``tensors.feature_set``).

    When the tensor file lacks the raw material the feature set needs, it is rebuilt
    once from the angle store and the resampled skeleton (:func:`resampled_skeleton`)
    and cached as ``<processed>/raw_tensors.npz``.

    Raises
    ------
    DataContractError
        No tensor file, or the raw material cannot be recovered.
    """
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles

    processed = Path(processed_dir)
    name = feature_set or settings.tensors.feature_set
    ds = load_tensors(layout.ProcessedLayout(processed).tensors)
    if ds.angles is None and ds.feature_set == name:
        return ds
    if ds.angles is not None and (ds.positions is not None or not needs_positions(name)):
        return with_feature_set(ds, name)
    cache = processed / RAW_TENSORS_FILE
    if cache.is_file() and cache.stat().st_mtime >= layout.ProcessedLayout(processed).tensors.stat().st_mtime:
        cached = load_tensors(cache)
        if list(cached.recording_ids) == list(ds.recording_ids):
            return with_feature_set(cached, name)
    ledger = read_ledger(layout.ProcessedLayout(processed).ledger)
    labels, groups = labels_and_groups_from_ledger(ledger)
    ids = [str(r) for r in ds.recording_ids]
    frames = read_angles(layout.ProcessedLayout(processed).angles, recording_ids=ids)
    skeleton = resampled_skeleton(processed, ids, settings)
    full = build_tensors(
        frames, {r: labels[r] for r in ids}, groups, settings.tensors, ds.classes, skeleton
    )
    save_tensors(full, cache)
    return with_feature_set(full, name)
