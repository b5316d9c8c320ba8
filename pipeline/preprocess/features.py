"""Named feature sets for the recognisers, computed from the tensors' raw material.

The tensor file keeps the raw material (all 24 NAO angles and, where available, the
resampled 3-D joint positions), so a new feature set needs no re-ingest. A feature set
name is one or more parts joined by ``+``:

* ``paper14``: the paper's 14 joint angles (radians), ``pipeline.joints.FEATURE_SETS``;
* ``positions``: body-centred, scale- and heading-normalised 3-D joint positions of the
  20 joints a Kinect v1 and a v2 both track (:func:`normalise_positions`);
* ``vel`` (last): the time derivative (per second) of every channel before it.

Examples: ``paper14`` (the default), ``positions``, ``paper14+positions``,
``paper14+vel``, ``positions+vel``.

Channel names: an angle is its NAO joint (``LShoulderRoll``), a position coordinate is
``<KinectJoint>_<axis>`` (``HandLeft_x``), a velocity is ``d_`` + its channel's name.
These names drive the left/right mirror of :mod:`pipeline.recognition.augment`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.errors import ConfigError, DataContractError
from pipeline.joints import FEATURE_SETS, JOINT_INDEX, NAO_JOINTS

#: Base parts a feature set may combine (``vel`` may follow them).
BASE_PARTS: tuple[str, ...] = ("paper14", "positions")
#: Feature sets the docs and the default grid name (any valid combination is accepted).
FEATURE_SET_NAMES: tuple[str, ...] = (
    "paper14", "positions", "paper14+positions", "paper14+vel", "positions+vel",
)  # fmt: skip
#: Kinect joints of the ``positions`` set: the 20 a Kinect v1 and a v2 both track.
POSITION_JOINTS: tuple[str, ...] = (
    "SpineBase", "SpineMid", "SpineShoulder", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
)  # fmt: skip
AXES = ("x", "y", "z")
#: Camera axis pointing up (Kinect camera space: y up).
UP_AXIS = 1


@dataclass(frozen=True)
class RawMaterial:
    """What every feature set is computed from, padded like the tensors.

    Attributes
    ----------
    angles : ndarray, shape (n, frames, 24), float32, radians
        All NAO joint angles, ``NAO_JOINTS`` order, zero-padded.
    positions : ndarray, shape (n, frames, 25, 3), float32, metres, or None
        Resampled Kinect camera-space positions (``KINECT_V2_JOINTS`` order), NaN where
        a joint was not valid, zero-padded.
    valid : ndarray, shape (n, frames), bool
        Frames holding data (not padding).
    sample_rate_hz : float
    """

    angles: np.ndarray
    positions: np.ndarray | None
    valid: np.ndarray
    sample_rate_hz: float = 30.0


def parse_feature_set(name: str) -> tuple[tuple[str, ...], bool]:
    """Split a feature-set name into (base parts, with velocities).

    Raises
    ------
    ConfigError
        Unknown part, repeated part, ``vel`` not last or alone.
    """
    parts = [p.strip() for p in str(name).split("+")]
    velocity = parts[-1] == "vel"
    bases = tuple(parts[:-1] if velocity else parts)
    if not bases or any(p not in BASE_PARTS for p in bases) or len(set(bases)) != len(bases):
        raise ConfigError(
            f"unknown feature set {name!r}: combine {', '.join(BASE_PARTS)} with '+', "
            "optionally ending in '+vel' (e.g. 'paper14+positions', 'positions+vel')"
        )
    return bases, velocity


def needs_positions(name: str) -> bool:
    """Whether a feature set uses the 3-D joint positions."""
    return "positions" in parse_feature_set(name)[0]


def channel_names(name: str) -> list[str]:
    """Channel names of a feature set, in tensor order."""
    bases, velocity = parse_feature_set(name)
    names: list[str] = []
    for part in bases:
        if part == "paper14":
            names += list(FEATURE_SETS["paper14"])
        else:
            names += [f"{j}_{a}" for j in POSITION_JOINTS for a in AXES]
    return names + [f"d_{n}" for n in names] if velocity else names


def _fill_invalid(p: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """Replace NaN samples by the nearest valid frame's value along axis 1 (0 if none)."""
    n, frames = ok.shape
    idx = np.where(ok, np.arange(frames)[None, :], -1)
    fwd = np.maximum.accumulate(idx, axis=1)
    bwd_src = np.where(ok, np.arange(frames)[None, :], frames)
    bwd = np.flip(np.minimum.accumulate(np.flip(bwd_src, 1), axis=1), 1)
    use = np.where(fwd >= 0, fwd, np.minimum(bwd, frames - 1))
    out = np.take_along_axis(p, use.reshape(use.shape + (1,) * (p.ndim - 2)), axis=1)
    none = ~ok.any(axis=1)
    out[none] = 0.0
    return out


def _seq_median(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per-sequence median of ``values`` (n, frames) over ``mask``; 1.0 where empty."""
    v = np.where(mask, values, np.nan)
    with np.errstate(all="ignore"):
        out = np.nanmedian(v, axis=1) if v.size else np.ones(len(v))
    return np.where(np.isfinite(out) & (out > 1e-6), out, 1.0)


def normalise_positions(positions: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Body-centred, body-length-scaled, heading-aligned joint positions.

    Per frame every joint is taken relative to the pelvis (``SpineBase``); the pelvis
    channel itself holds the pelvis displacement since the first valid frame (so
    walking and jumping stay visible). Per sequence, all is divided by the body length
    (median over frames of pelvis–neck + neck–head + the mean hip–knee–ankle leg) and
    rotated about the vertical (camera y) so that the mean horizontal right-hip→left-hip
    vector points along +x.

    Parameters
    ----------
    positions : ndarray, shape (n, frames, 25, 3), metres, NaN where invalid
    valid : ndarray, shape (n, frames), bool

    Returns
    -------
    ndarray, shape (n, frames, 20, 3), float32, body lengths; 0 on padding frames
    """
    idx = [JOINT_INDEX[j] for j in POSITION_JOINTS]
    p = np.asarray(positions, dtype=np.float64)[:, :, idx, :]
    ok = valid & np.isfinite(p).all(axis=(2, 3))
    p = _fill_invalid(np.nan_to_num(p), ok)
    j = {name: i for i, name in enumerate(POSITION_JOINTS)}

    def dist(a: str, b: str) -> np.ndarray:
        return np.linalg.norm(p[:, :, j[a]] - p[:, :, j[b]], axis=-1)

    legs = sum(
        dist(f"Hip{s}", f"Knee{s}") + dist(f"Knee{s}", f"Ankle{s}") for s in ("Left", "Right")
    )
    length = dist("SpineBase", "SpineShoulder") + dist("SpineShoulder", "Head") + legs / 2
    scale = _seq_median(length, ok)
    first = np.argmax(ok, axis=1)
    root = p[:, :, j["SpineBase"]]
    rel = p - root[:, :, None, :]
    rel[:, :, j["SpineBase"]] = root - root[np.arange(len(p)), first][:, None, :]
    hips = np.where(ok[..., None], p[:, :, j["HipLeft"]] - p[:, :, j["HipRight"]], 0.0).sum(axis=1)
    horiz = [a for a in range(3) if a != UP_AXIS]
    theta = np.arctan2(hips[:, horiz[1]], hips[:, horiz[0]])
    c, s = np.cos(-theta)[:, None, None], np.sin(-theta)[:, None, None]
    out = rel.copy()
    out[..., horiz[0]] = c * rel[..., horiz[0]] - s * rel[..., horiz[1]]
    out[..., horiz[1]] = s * rel[..., horiz[0]] + c * rel[..., horiz[1]]
    out /= scale[:, None, None, None]
    out[~valid] = 0.0
    return out.astype(np.float32)


def velocities(x: np.ndarray, valid: np.ndarray, sample_rate_hz: float = 30.0) -> np.ndarray:
    """Frame-to-frame derivative (per second) of each channel over the valid frames.

    Parameters
    ----------
    x : ndarray, shape (n, frames, channels)
    valid : ndarray, shape (n, frames), bool
        Contiguous valid frames per sequence.

    Returns
    -------
    ndarray, shape (n, frames, channels), float32; 0 on padding and at each first frame
    """
    d = np.zeros_like(x, dtype=np.float32)
    both = valid[:, 1:] & valid[:, :-1]
    d[:, 1:] = np.where(both[..., None], (x[:, 1:] - x[:, :-1]) * sample_rate_hz, 0.0)
    return d


def feature_tensor(raw: RawMaterial, name: str) -> tuple[np.ndarray, list[str]]:
    """Compute the (n, frames, channels) tensor of a feature set and its channel names.

    Raises
    ------
    DataContractError
        The feature set needs positions and the raw material has none.
    """
    bases, velocity = parse_feature_set(name)
    blocks = []
    for part in bases:
        if part == "paper14":
            cols = [NAO_JOINTS.index(j) for j in FEATURE_SETS["paper14"]]
            blocks.append(np.asarray(raw.angles, dtype=np.float32)[:, :, cols])
        else:
            if raw.positions is None:
                raise DataContractError(
                    f"feature set {name!r} needs joint positions, which these tensors lack"
                )
            pos = normalise_positions(raw.positions, raw.valid)
            blocks.append(pos.reshape(pos.shape[0], pos.shape[1], -1))
    x = np.concatenate(blocks, axis=2)
    if velocity:
        x = np.concatenate([x, velocities(x, raw.valid, raw.sample_rate_hz)], axis=2)
    x[~raw.valid] = 0.0
    return x.astype(np.float32), channel_names(name)
