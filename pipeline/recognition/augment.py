"""Label-preserving augmentation of padded motion tensors (small-data training).

Every transform works on the raw (unstandardised) channels of a batch, knows the
channels by name (:mod:`pipeline.preprocess.features`) and draws from a seeded
``numpy.random.Generator``:

* **mirror** (left/right): channel ``L…``/``…Left`` swaps with ``R…``/``…Right``; roll and
  yaw angles (NAO sign conventions: ``LShoulderRoll`` ≥ 0 mirrors ``RShoulderRoll`` ≤ 0)
  and the lateral position axis ``x`` change sign; ``HipYawPitch`` and pitches keep it.
  The label becomes the class's mirror twin (``left_leg_side`` ↔ ``right_leg_side``); a
  class naming a side whose twin is not a class is never mirrored; a class naming no side
  is its own twin (KG-10's merged one-side / other-side classes).
* **rotation** about the vertical (camera y) axis of the position channels;
* **body scale** of the position channels;
* **time warp and crop**: a random sub-window of each sequence, resampled at a smoothly
  varying random speed, placed back by the pad mode.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from pipeline.recognition.sequences import pad_offsets

_SIDE = {"left": "right", "right": "left"}


def _mirror_channel(name: str) -> tuple[str, float]:
    """(partner channel name, sign) of one channel under the left/right mirror."""
    prefix = "d_" if name.startswith("d_") else ""
    base = name[len(prefix) :]
    if "_" in base and base.rsplit("_", 1)[1] in ("x", "y", "z"):
        joint, axis = base.rsplit("_", 1)
        partner = joint.replace("Left", "\0").replace("Right", "Left").replace("\0", "Right")
        return f"{prefix}{partner}_{axis}", -1.0 if axis == "x" else 1.0
    partner = base
    if len(base) > 1 and base[0] in "LR" and base[1].isupper():
        partner = ("R" if base[0] == "L" else "L") + base[1:]
    flips = ("Roll" in base or "Yaw" in base) and "HipYawPitch" not in base
    return prefix + partner, -1.0 if flips else 1.0


def mirror_channels(channel_names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Index permutation and sign of the left/right mirror.

    Returns
    -------
    perm : ndarray of int, shape (channels,)
        ``mirrored[..., c] = sign[c] * x[..., perm[c]]``.
    sign : ndarray of float32, shape (channels,)
    """
    index = {n: i for i, n in enumerate(channel_names)}
    perm, sign = [], []
    for c, name in enumerate(channel_names):
        partner, s = _mirror_channel(name)
        perm.append(index.get(partner, c))
        sign.append(s)
    return np.asarray(perm, dtype=np.int64), np.asarray(sign, dtype=np.float32)


def mirror_twins(classes: list[str]) -> np.ndarray:
    """Class index of each class's mirror twin; -1 where the mirror has no valid label.

    Side words are matched as whole tokens (``_``, ``-``, space or camelCase separated).
    """
    index = {c: i for i, c in enumerate(classes)}
    out = []
    for i, name in enumerate(classes):
        tokens = re.split(r"([_\-\s]+|(?<=[a-z])(?=[A-Z]))", name)
        swapped = [
            (_SIDE[t.lower()].capitalize() if t[:1].isupper() else _SIDE[t.lower()])
            if t.lower() in _SIDE
            else t
            for t in tokens
        ]
        twin = "".join(swapped)
        out.append(i if twin == name else index.get(twin, -1))
    return np.asarray(out, dtype=np.int64)


@dataclass(frozen=True)
class Augmentation:
    """Strengths of the transforms (0 / False = off).

    Attributes
    ----------
    mirror : bool
        Mirror half of the mirrorable sequences.
    rotation_deg : float
        Rotation about the vertical, uniform in ±rotation_deg (position channels).
    scale : float
        Body scale factor uniform in [1 − scale, 1 + scale] (position channels).
    time_warp : float
        Mean speed uniform in [1/(1+w), 1+w], plus a smooth speed change of up to w/2.
    crop : float
        Kept fraction of each sequence uniform in [crop, 1] (1 = no crop).
    """

    mirror: bool = True
    rotation_deg: float = 15.0
    scale: float = 0.1
    time_warp: float = 0.2
    crop: float = 0.85


def _warp_sources(
    lengths: np.ndarray, out_len: int, aug: Augmentation, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Source positions (n, out_len) into each sequence's valid part and the new lengths."""
    n = len(lengths)
    keep = rng.uniform(aug.crop, 1.0, n) * lengths
    start = rng.uniform(0.0, 1.0, n) * (lengths - keep)
    w = aug.time_warp
    speed = np.exp(rng.uniform(-np.log1p(w), np.log1p(w), n))
    new_len = np.clip(np.round(keep / speed), 2, out_len).astype(np.int64)
    u = np.arange(out_len)[None, :] / np.maximum(new_len - 1, 1)[:, None]
    bend = rng.uniform(-w / 2, w / 2, n)[:, None] / np.pi
    u = np.clip(u + bend * np.sin(np.pi * np.clip(u, 0, 1)), 0, 1)
    src = start[:, None] + u * np.maximum(keep - 1, 0)[:, None]
    return np.clip(src, 0, np.maximum(lengths - 1, 0)[:, None]), new_len


def time_warp_crop(
    X: np.ndarray,
    lengths: np.ndarray,
    pad_mode: str,
    aug: Augmentation,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Random crop + smooth time warp of each sequence (linear interpolation).

    Parameters
    ----------
    X : ndarray, shape (n, frames, channels), zero-padded by ``pad_mode``
    lengths : ndarray of int, shape (n,)

    Returns
    -------
    X_new : ndarray, same shape, zero-padded by ``pad_mode``
    lengths_new : ndarray of int, shape (n,)
    """
    n, frames, _ = X.shape
    src, new_len = _warp_sources(np.asarray(lengths), frames, aug, rng)
    src = src + pad_offsets(lengths, frames, pad_mode)[:, None]
    i0 = np.floor(src).astype(np.int64)
    i1 = np.minimum(i0 + 1, frames - 1)
    f = (src - i0)[..., None].astype(np.float32)
    rows = np.arange(n)[:, None]
    out = X[rows, i0] * (1 - f) + X[rows, i1] * f
    t = np.arange(frames)[None, :]
    out[t >= new_len[:, None]] = 0.0
    off = pad_offsets(new_len, frames, pad_mode)
    if pad_mode != "post":
        idx = np.clip(t - off[:, None], 0, frames - 1)
        out = out[rows, idx]
        out[(t < off[:, None]) | (t >= (off + new_len)[:, None])] = 0.0
    return out.astype(np.float32), new_len


class Augmenter:
    """Applies :class:`Augmentation` to training batches.

    Parameters
    ----------
    channel_names : list of str
    classes : list of str
        Class names in label-index order (for the mirror twins).
    aug : Augmentation
    pad_mode : str
    seed : int
    """

    def __init__(
        self,
        channel_names: list[str],
        classes: list[str],
        aug: Augmentation,
        pad_mode: str = "post",
        seed: int = 0,
    ) -> None:
        self.aug = aug
        self.pad_mode = pad_mode
        self.rng = np.random.default_rng(seed)
        self.perm, self.sign = mirror_channels(channel_names)
        self.twins = mirror_twins(classes)
        base = [n.removeprefix("d_") for n in channel_names]
        self.is_pos = np.array([n[-2:] in ("_x", "_y", "_z") for n in base])
        pairs = {n[:-2]: i for i, n in enumerate(channel_names) if n.endswith("_x")}
        self.rot_x = np.array([pairs[k] for k in pairs], dtype=np.int64)
        self.rot_z = np.array(
            [channel_names.index(channel_names[i][:-2] + "_z") for i in self.rot_x], dtype=np.int64
        )

    def __call__(
        self, X: np.ndarray, y: np.ndarray, lengths: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Augmented copies of a batch: (X, y, lengths) of the same shapes."""
        a, rng = self.aug, self.rng
        X, y = X.astype(np.float32, copy=True), y.copy()
        n = len(X)
        if a.mirror:
            flip = (rng.random(n) < 0.5) & (self.twins[y] >= 0)
            X[flip] = X[flip][:, :, self.perm] * self.sign
            y[flip] = self.twins[y[flip]]
        if self.is_pos.any():
            if a.scale:
                X[:, :, self.is_pos] *= rng.uniform(1 - a.scale, 1 + a.scale, n)[:, None, None]
            if a.rotation_deg and len(self.rot_x):
                th = np.deg2rad(rng.uniform(-a.rotation_deg, a.rotation_deg, n))[:, None, None]
                xs, zs = X[:, :, self.rot_x], X[:, :, self.rot_z]
                X[:, :, self.rot_x] = np.cos(th) * xs - np.sin(th) * zs
                X[:, :, self.rot_z] = np.sin(th) * xs + np.cos(th) * zs
        if a.time_warp or a.crop < 1:
            X, lengths = time_warp_crop(X, lengths, self.pad_mode, a, rng)
        return X, y, lengths
