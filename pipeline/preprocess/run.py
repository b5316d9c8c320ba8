"""One recording → NAO angle frames: resample → map (raw) → fill → smooth → clamp.

Order (docs/PREPROCESS.md): the raw, unclamped angles are smoothed and only then
clamped. Clamping first and smoothing after would let the filter overshoot the
limits again (a Savitzky-Golay filter of order 5 rings at a clipped plateau);
clamping last guarantees every stored angle is inside its limit.

* Angles whose input joints are invalid at a frame (NaN from the mapping) are filled
  from the nearest valid frame (forward fill, then back fill for a leading stretch);
  the quality record reports how many frames were filled.
* Angles that can wrap at ±π are unwrapped before smoothing and wrapped back after.
* A recording that cannot be mapped raises :class:`~pipeline.errors.InputFileError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from pipeline.config import ContactsSettings, PreprocessSettings
from pipeline.errors import InputFileError
from pipeline.joints import JOINT_INDEX, KINECT_V2_JOINTS, NAO_JOINTS, NAO_V5_LIMITS
from pipeline.preprocess.contacts import FootContacts, foot_contacts, sdk_floor
from pipeline.preprocess.frames import is_mirrored
from pipeline.preprocess.holds import blend_towards_held, fill_from_nearest
from pipeline.preprocess.interpolate import Resampled, resample_recording
from pipeline.preprocess.mapping import (
    CIRCULAR_JOINTS,
    branch_into_limits,
    conditioning_weight,
    input_joints,
    limit_arrays,
    mapping_conditioning,
    nao_angle_array,
    wrap_angle,
)
from pipeline.preprocess.smoothing import savgol_smooth, savgol_window_used
from pipeline.recording import Recording

#: Foot-contact columns of an angle table (after the joints; True = foot bears load).
CONTACT_COLUMNS: tuple[str, ...] = ("contact_left", "contact_right")
#: Columns of every angle table, in order (``data/processed/angles``).
FRAME_COLUMNS: tuple[str, ...] = ("recording_id", "frame", "time_s", *NAO_JOINTS, *CONTACT_COLUMNS)
#: Position columns of a skeleton table (``data/processed/skeleton``).
SKELETON_COLUMNS: tuple[str, ...] = tuple(f"{j}_{a}" for j in KINECT_V2_JOINTS for a in "xyz")

_CIRCULAR = np.array([j in CIRCULAR_JOINTS for j in NAO_JOINTS])


def float32_limits(
    limits: dict[str, tuple[float, float]] = NAO_V5_LIMITS,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint limits as float32 values that lie inside the float64 limits.

    Rounding a clamped float64 angle to float32 can step just outside its limit; the
    returned bounds are nudged inwards by one float32 step where needed.

    Returns
    -------
    lo, hi : ndarray, shape (24,), float32 (``NAO_JOINTS`` order)
    """
    lo64, hi64 = limit_arrays(limits)
    lo, hi = lo64.astype(np.float32), hi64.astype(np.float32)
    lo = np.where(lo.astype(np.float64) < lo64, np.nextafter(lo, np.float32(np.inf)), lo)
    hi = np.where(hi.astype(np.float64) > hi64, np.nextafter(hi, np.float32(-np.inf)), hi)
    return lo.astype(np.float32), hi.astype(np.float32)


def pelvis_up_for(rec: Recording, settings: PreprocessSettings) -> str:
    """Return the pelvis-frame up joint for a recording: ``v1_pelvis_up`` for Kinect v1 sources."""
    return settings.v1_pelvis_up if rec.kinect_version == 1 else settings.pelvis_up


def _unmappable_reason(
    raw: np.ndarray, res: Resampled, needs: dict[str, tuple[str, ...]]
) -> str | None:
    never = [j for i, j in enumerate(NAO_JOINTS) if np.isnan(raw[:, i]).all()]
    if not never:
        return None
    untracked = sorted(
        {k for j in never for k in needs[j] if not res.valid[:, JOINT_INDEX[k]].any()}
    )
    what = (
        f"joints never tracked: {', '.join(untracked)}"
        if untracked
        else "their joints are never valid together"
    )
    return f"cannot map {', '.join(never)} ({what})"


def smooth_angles(
    angles: np.ndarray, settings: PreprocessSettings, wrap: bool = True
) -> np.ndarray:
    """Savitzky-Golay smoothing of finite angles, unwrapping the circular ones.

    Parameters
    ----------
    angles : ndarray, shape (n, 24), radians, finite
        ``NAO_JOINTS`` order.
    settings : PreprocessSettings
        ``savgol_window``, ``savgol_order``, ``short_rule``.
    wrap : bool
        Unwrap the circular columns first and wrap them back into (−π, π] after
        (default). ``False``: the input is already continuous (:func:`continuous_angles`)
        and is smoothed as is; the clamp to the joint limits follows (wrapping first
        would turn an angle leaving its range past ±π into a jump across the range).

    Returns
    -------
    ndarray, shape (n, 24), radians
    """
    x = angles.copy()
    if wrap:
        x[:, _CIRCULAR] = np.unwrap(x[:, _CIRCULAR], axis=0)
    x = savgol_smooth(x, settings.savgol_window, settings.savgol_order, settings.short_rule)
    if wrap:
        x[:, _CIRCULAR] = wrap_angle(x[:, _CIRCULAR])
    return x


def unwrap_where(angles: np.ndarray, well: np.ndarray | None = None) -> np.ndarray:
    """``numpy.unwrap`` along frames, correcting only the steps between ``well`` frames.

    Parameters
    ----------
    angles : ndarray, shape (n, k), radians
    well : ndarray, shape (n, k), bool, optional
        Frames where the angle is well-conditioned (default: all).

    Returns
    -------
    ndarray, shape (n, k)
    """
    x = np.asarray(angles, dtype=np.float64)
    if x.shape[0] < 2:
        return x.copy()
    turns = np.round(np.diff(x, axis=0) / (2.0 * np.pi))
    if well is not None:
        turns = np.where(well[1:] & well[:-1], turns, 0.0)
    out = x.copy()
    out[1:] -= 2.0 * np.pi * np.cumsum(turns, axis=0)
    return out


def continuous_angles(
    angles: np.ndarray, conditioning: np.ndarray | None, settings: PreprocessSettings
) -> np.ndarray:
    """Sequence-level continuity of mapped angles (docs/PREPROCESS.md, "Continuity").

    1. Unwrap the circular columns (no ±π wrap-around), but only across steps between
       two well-conditioned frames: a jump of ~π through a singular pose (a raised arm
       passing the shoulder axis flips ShoulderPitch from +π/2 to −π/2) is a branch
       flip, not a wrap, and is bridged by step 2 within the joint range instead.
    2. Where an angle is ill-conditioned (:func:`~pipeline.preprocess.mapping.mapping_conditioning`
       between ``continuity_low`` and ``continuity_high``), blend it towards its last
       well-conditioned value (:func:`~pipeline.preprocess.holds.blend_towards_held`);
       below ``continuity_low`` it is held. An angle that is never well-conditioned
       in the recording is anchored at its best-conditioned frame.
    3. Move each circular column by the multiple of 2π that puts it nearest its joint
       range (:func:`~pipeline.preprocess.mapping.branch_into_limits`).

    Parameters
    ----------
    angles : ndarray, shape (n, 24), radians, finite (after filling)
    conditioning : ndarray, shape (n, 24), in [0, 1], or None (no blending)
    settings : PreprocessSettings

    Returns
    -------
    ndarray, shape (n, 24), radians (circular columns continuous, not wrapped)
    """
    x = angles.copy()
    well = (
        None
        if conditioning is None
        else np.nan_to_num(conditioning, nan=1.0) >= settings.continuity_low
    )
    x[:, _CIRCULAR] = unwrap_where(x[:, _CIRCULAR], None if well is None else well[:, _CIRCULAR])
    if conditioning is not None:
        w = conditioning_weight(conditioning, settings.continuity_low, settings.continuity_high)
        # An angle never well-conditioned in the recording (a straight arm throughout)
        # is anchored at its best-conditioned frame instead.
        never = ~(w >= 1.0).any(axis=0)
        best = np.argmax(np.nan_to_num(conditioning, nan=-1.0), axis=0)
        w[best[never], np.flatnonzero(never)] = 1.0
        x = blend_towards_held(x, w)
    return branch_into_limits(x, _CIRCULAR)


def angle_frame(
    recording_id: str,
    time_s: np.ndarray,
    angles: np.ndarray,
    contacts: tuple[np.ndarray, np.ndarray] | None = None,
) -> pd.DataFrame:
    """Return the angle table of one recording (``FRAME_COLUMNS``).

    Parameters
    ----------
    recording_id : str
    time_s : ndarray, shape (n,), seconds since the first frame
    angles : ndarray, shape (n, 24), radians, ``NAO_JOINTS`` order
    contacts : (ndarray, ndarray), optional
        Left and right foot contact, bool, shape (n,) each; default: both True.

    Returns
    -------
    pandas.DataFrame
        ``recording_id`` (str), ``frame`` (int32), ``time_s`` (float32), joints
        (float32), ``contact_left``, ``contact_right`` (bool).
    """
    n = angles.shape[0]
    data: dict[str, Any] = {
        "recording_id": pd.Series([recording_id] * n, dtype="string"),
        "frame": np.arange(n, dtype=np.int32),
        "time_s": np.asarray(time_s, dtype=np.float32),
    }
    a32 = np.asarray(angles, dtype=np.float32)
    for i, j in enumerate(NAO_JOINTS):
        data[j] = a32[:, i]
    both = contacts or (np.ones(n, dtype=bool), np.ones(n, dtype=bool))
    for name, c in zip(CONTACT_COLUMNS, both, strict=True):
        data[name] = np.asarray(c, dtype=bool)
    return pd.DataFrame(data, columns=list(FRAME_COLUMNS))


def skeleton_frame(recording_id: str, time_s: np.ndarray, positions: np.ndarray) -> pd.DataFrame:
    """Return the skeleton table of one recording (skeleton store, ``SKELETON_COLUMNS``).

    Parameters
    ----------
    recording_id : str
    time_s : ndarray, shape (n,), seconds since the first frame
    positions : ndarray, shape (n, 25, 3), metres, Kinect camera space (NaN = not valid)

    Returns
    -------
    pandas.DataFrame
        ``recording_id`` (str), ``frame`` (int32), ``time_s`` (float32), then
        ``<Joint>_x/_y/_z`` (float32).
    """
    n = positions.shape[0]
    flat = np.asarray(positions, dtype=np.float32).reshape(n, -1)
    data: dict[str, Any] = {
        "recording_id": pd.Series([recording_id] * n, dtype="string"),
        "frame": np.arange(n, dtype=np.int32),
        "time_s": np.asarray(time_s, dtype=np.float32),
    }
    data |= {c: flat[:, i] for i, c in enumerate(SKELETON_COLUMNS)}
    return pd.DataFrame(data)


@dataclass(frozen=True)
class PreprocessedRecording:
    """Everything the preprocess stage stores for one recording.

    Attributes
    ----------
    angles : pandas.DataFrame
        The angle table (``FRAME_COLUMNS``), see :func:`preprocess_recording`.
    skeleton : pandas.DataFrame
        The resampled positions that fed the mapping (:func:`skeleton_frame`).
    floor : dict
        The ``floors.parquet`` row: ``recording_id``, ``normal_x/y/z``, ``offset_m``,
        ``source``.
    contacts : FootContacts
        Foot contacts with their heights, speeds and floor.
    quality : dict
        See :func:`preprocess_recording`.
    """

    angles: pd.DataFrame
    skeleton: pd.DataFrame
    floor: dict[str, Any]
    contacts: FootContacts
    quality: dict[str, Any]


def _raw_angles(rec: Recording, res: Resampled, s: PreprocessSettings) -> tuple[np.ndarray, str]:
    """Unclamped mapped angles (n, 24) and the pelvis-up joint; raises when unmappable."""
    pelvis_up = pelvis_up_for(rec, s)
    raw = nao_angle_array(
        res.positions, res.valid, s.hip_yaw_pitch, s.ankle_mode, s.wrist_yaw, clamp=False,
        foot_calibration_frames=s.foot_calibration_frames, pelvis_up=pelvis_up,
    )  # fmt: skip
    needs = input_joints(s.hip_yaw_pitch, s.ankle_mode, s.wrist_yaw, pelvis_up)
    reason = _unmappable_reason(raw, res, needs)
    if reason:
        raise InputFileError(rec.source_path, reason, "joint_never_valid")
    n_complete = int((~np.isnan(raw).any(axis=1)).sum())
    if n_complete < 2:
        raise InputFileError(
            rec.source_path,
            f"only {n_complete} of {res.n_frames} resampled frames have every angle valid; need at least 2",
            "too_few_valid_frames",
        )
    return raw, pelvis_up


def _contacts(rec: Recording, res: Resampled, settings: ContactsSettings) -> FootContacts:
    floor = sdk_floor(rec.extra.get("floor_clip_plane")) if rec.extra else None
    positions = np.where(res.valid[:, :, None], res.positions, np.nan)
    return foot_contacts(positions, res.time_s, settings, floor)


def _contact_quality(fc: FootContacts) -> dict[str, Any]:
    return {
        "floor_source": fc.floor.source,
        "double_support_fraction": float((fc.left & fc.right).mean()),
        "flight_fraction": float((~fc.left & ~fc.right).mean()),
        "contact_reliable_fraction": float(fc.reliable.mean()),
    }


def preprocess_outputs(
    rec: Recording,
    settings: PreprocessSettings | None = None,
    contacts: ContactsSettings | None = None,
) -> PreprocessedRecording:
    """Resample, map, smooth and clamp one recording; its skeleton, floor and foot contacts.

    Parameters and errors as :func:`preprocess_recording`.

    Returns
    -------
    PreprocessedRecording
    """
    s = settings or PreprocessSettings()
    res, quality = resample_recording(rec, s.sample_rate_hz, s.inferred, s.max_gap_s)
    if res.n_frames < 2:
        raise InputFileError(
            rec.source_path,
            f"only {res.n_frames} frame after resampling at {s.sample_rate_hz:g} Hz "
            f"({quality['duration_s']:.3f} s of data); need at least 2",
            "too_short",
        )
    raw, pelvis_up = _raw_angles(rec, res, s)
    missing = np.isnan(raw)
    frame_missing = missing.any(axis=1)
    filled = fill_from_nearest(raw) if frame_missing.any() else raw
    if s.continuity:
        cond = mapping_conditioning(res.positions, res.valid, pelvis_up)
        smoothed = smooth_angles(continuous_angles(filled, cond, s), s, wrap=False)
    else:
        smoothed = smooth_angles(filled, s)
    lo, hi = float32_limits()
    a32 = smoothed.astype(np.float32)
    clamped = np.clip(a32, lo, hi)
    window = savgol_window_used(res.n_frames, s.savgol_window, s.savgol_order, s.short_rule)
    fc = _contacts(rec, res, contacts or ContactsSettings())
    quality |= {
        "frames_filled": int(frame_missing.sum()),
        "filled_fraction": float(frame_missing.mean()),
        "filled_joints": [j for i, j in enumerate(NAO_JOINTS) if missing[:, i].any()],
        "savgol_window": int(window),
        "smoothing": "none"
        if window == 0
        else ("savgol" if window == s.savgol_window else "savgol_shrunk"),
        "n_clamped": int(np.sum(clamped != a32)),
        "mirrored_fraction": float(is_mirrored(res.positions, res.valid).mean()),
        "pelvis_up": pelvis_up,
        **_contact_quality(fc),
    }
    t = res.time_s - res.time_s[0]
    return PreprocessedRecording(
        angles=angle_frame(rec.recording_id, t, clamped, (fc.left, fc.right)),
        skeleton=skeleton_frame(
            rec.recording_id, t, np.where(res.valid[:, :, None], res.positions, np.nan)
        ),
        floor={"recording_id": rec.recording_id, **fc.floor.to_row()},
        contacts=fc,
        quality=quality,
    )


def preprocess_recording(
    rec: Recording,
    settings: PreprocessSettings | None = None,
    contacts: ContactsSettings | None = None,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Resample, map, smooth and clamp one recording; detect its foot contacts.

    Parameters
    ----------
    rec : Recording
        Canonical recording (Kinect v2 joint set; v1 sources after ingest). A Kinect v2
        SDK floor plane in ``rec.extra["floor_clip_plane"]`` (x, y, z, w) is used for
        the contacts; otherwise the floor is fitted.
    settings : PreprocessSettings, optional
        Default: ``PreprocessSettings()`` (30 Hz, SG order 5 / window 13, ...).
    contacts : ContactsSettings, optional
        Foot-contact rule (default ``ContactsSettings()``).

    Returns
    -------
    frames_df : pandas.DataFrame, shape (n, 29)
        ``recording_id``, ``frame`` (int32, 0…n−1), ``time_s`` (float32, seconds since
        the first resampled frame), then ``NAO_JOINTS`` (float32 radians, inside the
        NAO V5 limits), then ``contact_left``, ``contact_right`` (bool).
    quality : dict
        The resampling quality (``n_frames``, ``duration_s``, ``max_gap_s``,
        ``n_long_gaps``, ...; see :func:`~pipeline.preprocess.interpolate.resample_recording`)
        plus ``frames_filled`` / ``filled_fraction`` (frames where some angle was filled
        from the nearest valid frame), ``filled_joints``, ``savgol_window`` (0 = not
        smoothed), ``smoothing`` ("savgol", "savgol_shrunk" or "none"), ``n_clamped``
        (angle samples moved onto a limit), ``mirrored_fraction``, ``pelvis_up`` (the
        pelvis frame's up joint used, see :func:`pelvis_up_for`), ``floor_source``
        ("sdk" or "fit"), ``double_support_fraction``, ``flight_fraction``,
        ``contact_reliable_fraction``.

    Raises
    ------
    InputFileError
        With ``rec.source_path`` and a code: ``no_valid_samples``, ``non_increasing_time``,
        ``too_short`` (< 2 resampled frames), ``joint_never_valid`` (an angle's input
        joints are never valid together), ``too_few_valid_frames`` (< 2 frames where
        every angle is valid).
    """
    out = preprocess_outputs(rec, settings, contacts)
    return out.angles, out.quality
