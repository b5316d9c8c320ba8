"""Plausibility rules every canonical Recording must pass before preprocessing.

:func:`validate_recording` runs the rules in ``RULES`` order and returns the
recording with exact repeated timestamps dropped (counted in
``extra["n_duplicates_dropped"]``), or raises
:class:`~pipeline.errors.InputFileError` with a stable ``code`` and a reason a
person can act on. Rules (codes):

``too_few_frames``, ``bad_time`` (NaN/inf time), ``time_not_increasing``,
``nan_tracked`` (NaN/inf in a tracked or inferred joint), ``joint_never_tracked``
(a joint the mapping needs), ``millimetres``, ``out_of_volume``, ``bone_length``,
``bone_unstable``, ``mirrored``, and the physical-plausibility rules
``too_long`` (more than ``max_frames`` frames), ``mostly_inferred`` (too few
tracked samples), ``frozen`` (a stalled sensor: the whole skeleton constant for
the whole recording or for over ``max_frozen_s``), ``teleport`` (a tracked joint
faster than ``max_joint_speed_m_s``) and ``mirrored`` for a left/right swap part-way.

The thresholds were set against the real Kinect v1 and v2 corpora (docs/INGEST.md):
real recordings never hold a 0.5 mm-still skeleton for even 0.1 s, never exceed
28 m/s between tracked frames, and never swap shoulders and hips in one frame.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from pipeline.config import IngestSettings
from pipeline.errors import InputFileError
from pipeline.joints import INFERRED, JOINT_INDEX, KINECT_V2_JOINTS, NOT_TRACKED, TRACKED
from pipeline.recording import Recording

#: Joints the human → NAO mapping needs (reference/mapping.md §1.3–1.5).
MAPPING_JOINTS: tuple[str, ...] = (
    "SpineBase", "SpineMid", "SpineShoulder", "Neck", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "ShoulderRight", "ElbowRight", "WristRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
)  # fmt: skip

#: Bones whose lengths are checked (both ends are mapping joints). ``SpineShoulder–Neck``
#: is left out: it is 0 by construction on Kinect v1 sources (Neck = ShoulderCenter)
#: and a few cm on v2.
CHECKED_BONES: tuple[tuple[str, str], ...] = (
    ("SpineBase", "SpineMid"), ("SpineMid", "SpineShoulder"), ("Neck", "Head"),
    ("SpineShoulder", "ShoulderLeft"), ("ShoulderLeft", "ElbowLeft"), ("ElbowLeft", "WristLeft"),
    ("SpineShoulder", "ShoulderRight"), ("ShoulderRight", "ElbowRight"), ("ElbowRight", "WristRight"),
    ("SpineBase", "HipLeft"), ("HipLeft", "KneeLeft"), ("KneeLeft", "AnkleLeft"),
    ("SpineBase", "HipRight"), ("HipRight", "KneeRight"), ("KneeRight", "AnkleRight"),
)  # fmt: skip

#: A median camera depth above this (in file units) means the file is in millimetres:
#: a Kinect sees people between ~0.5 and 8 m, i.e. 500–8000 mm.
MILLIMETRE_MEDIAN_DEPTH = 100.0
#: Bones need this many frames with both ends tracked before their lengths are judged.
MIN_BONE_SAMPLES = 5
#: Scale turning a median absolute deviation into a normal standard deviation.
_MAD_TO_SD = 1.4826

#: Defaults of the physical-plausibility thresholds (``IngestSettings`` fields of the
#: same names override them; see :func:`setting`).
PLAUSIBILITY_DEFAULTS: dict[str, float] = {
    "max_frames": 36_000,  # 20 min at 30 Hz: longer files are sessions, not one motion
    "min_tracked_share": 0.2,  # real v2 data: ≥ 0.87 of mapping-joint samples tracked
    "frozen_tol_m": 5e-4,  # real data: every frame step moves some joint by > 0.5 mm
    "max_frozen_s": 1.0,
    "max_joint_speed_m_s": 40.0,  # real Kinect v1 glitches reach 28 m/s, human limbs ~20
    "max_facing_away_s": 1.5,  # real data: ≤ 0.75 s facing away in a row
}
#: Left/right joint pairs whose exchange in one frame step means the labels swapped.
SWAP_PAIRS: tuple[tuple[str, str], ...] = (
    ("ShoulderLeft", "ShoulderRight"),
    ("HipLeft", "HipRight"),
)
#: A frame step is a swap when exchanging the pairs' labels explains it this much better…
SWAP_RATIO = 0.3
#: …and the pairs moved at least this far in total (metres), i.e. it is not just noise.
SWAP_MIN_MOTION_M = 0.2

_MAP_IDX = np.array([JOINT_INDEX[j] for j in MAPPING_JOINTS])
_BONE_A = np.array([JOINT_INDEX[a] for a, _ in CHECKED_BONES])
_BONE_B = np.array([JOINT_INDEX[b] for _, b in CHECKED_BONES])


def _fail(rec: Recording, reason: str, code: str) -> InputFileError:
    return InputFileError(rec.source_path or rec.recording_id, reason, code)


def setting(settings: IngestSettings, name: str) -> float:
    """Return an ingest threshold: the settings field if it exists, else ``PLAUSIBILITY_DEFAULTS``."""
    return getattr(settings, name, PLAUSIBILITY_DEFAULTS[name])


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the runs of True in a 1-D boolean mask."""
    edges = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def drop_repeated_timestamps(rec: Recording) -> Recording:
    """Drop frames whose timestamp repeats the previous frame's (the first is kept).

    Parameters
    ----------
    rec : Recording

    Returns
    -------
    Recording
        A copy without the repeated frames; ``extra["n_duplicates_dropped"]``
        counts them and ``extra["n_frames_raw"]`` keeps the raw frame count.

    Raises
    ------
    InputFileError
        ``time_not_increasing`` if a timestamp is smaller than the one before.
    """
    t = rec.time_s
    extra = dict(rec.extra)
    extra.setdefault("n_frames_raw", rec.n_frames)
    if t.size == 0:
        extra["n_duplicates_dropped"] = 0
        return dataclasses.replace(rec, extra=extra)
    step = np.diff(t)
    back = np.flatnonzero(step < 0)
    if back.size:
        i = int(back[0])
        raise _fail(
            rec,
            f"timestamps decrease at frame {i + 2}: {t[i + 1]:.6g} s after {t[i]:.6g} s "
            "(frames out of order)",
            "time_not_increasing",
        )
    keep = np.r_[True, step > 0]
    extra["n_duplicates_dropped"] = int((~keep).sum())
    return dataclasses.replace(
        rec, time_s=t[keep], positions=rec.positions[keep], states=rec.states[keep], extra=extra
    )


def check_time(rec: Recording, settings: IngestSettings) -> None:
    """Timestamps must be finite (``bad_time``)."""
    bad = np.flatnonzero(~np.isfinite(rec.time_s))
    if bad.size:
        raise _fail(rec, f"timestamp of frame {bad[0] + 1} is not a number", "bad_time")


def check_frame_count(rec: Recording, settings: IngestSettings) -> None:
    """At least ``settings.min_frames`` frames (``too_few_frames``), at most ``max_frames`` (``too_long``)."""
    minimum = settings.min_frames
    if rec.n_frames < minimum:
        raise _fail(
            rec,
            f"only {rec.n_frames} frames, at least {minimum} needed (ingest.min_frames)",
            "too_few_frames",
        )
    maximum = int(setting(settings, "max_frames"))
    if rec.n_frames > maximum:
        raise _fail(
            rec,
            f"{rec.n_frames} frames, more than {maximum} (ingest.max_frames): a session, not "
            "one motion — split it into one file per motion",
            "too_long",
        )


def check_finite_tracked(rec: Recording, settings: IngestSettings) -> None:
    """Check that a tracked or inferred joint holds finite coordinates (``nan_tracked``)."""
    bad = (rec.states != NOT_TRACKED) & ~np.isfinite(rec.positions).all(axis=-1)
    if bad.any():
        frames, joints = np.nonzero(bad)
        names = sorted({KINECT_V2_JOINTS[j] for j in joints})
        shown = ", ".join(names[:4]) + (", …" if len(names) > 4 else "")
        raise _fail(
            rec,
            f"NaN/inf coordinates in a tracked joint ({shown}) in {np.unique(frames).size} "
            f"frame(s), first at frame {frames[0] + 1}",
            "nan_tracked",
        )


def check_mapping_joints(rec: Recording, settings: IngestSettings) -> None:
    """Every joint the mapping needs is tracked or inferred in some frame."""
    seen = (rec.states[:, _MAP_IDX] != NOT_TRACKED).any(axis=0)
    if not seen.all():
        names = [MAPPING_JOINTS[i] for i in np.flatnonzero(~seen)]
        raise _fail(
            rec,
            f"joint(s) never tracked but needed by the mapping: {', '.join(names)}",
            "joint_never_tracked",
        )


def check_units(rec: Recording, settings: IngestSettings) -> None:
    """Refuse millimetres (a median depth in the hundreds or thousands)."""
    z = rec.positions[..., 2][rec.states != NOT_TRACKED]
    z = z[np.isfinite(z)]
    if z.size and (depth := float(np.median(np.abs(z)))) > MILLIMETRE_MEDIAN_DEPTH:
        raise _fail(
            rec,
            f"values look like millimetres (median depth {depth:.0f}) — convert to metres",
            "millimetres",
        )


def check_volume(rec: Recording, settings: IngestSettings) -> None:
    """Every used sample lies in the plausible Kinect camera volume (``out_of_volume``)."""
    used = rec.states != NOT_TRACKED
    p = rec.positions
    outside = used & (
        (np.abs(p[..., 0]) > settings.max_abs_xy_m)
        | (np.abs(p[..., 1]) > settings.max_abs_xy_m)
        | (p[..., 2] < settings.z_min_m)
        | (p[..., 2] > settings.z_max_m)
    )
    if outside.any():
        frames, joints = np.nonzero(outside)
        f, j = int(frames[0]), int(joints[0])
        x, y, z = p[f, j]
        raise _fail(
            rec,
            f"{outside.sum()} joint sample(s) outside the camera volume (|x|,|y| ≤ "
            f"{settings.max_abs_xy_m:g} m, {settings.z_min_m:g} ≤ z ≤ {settings.z_max_m:g} m), "
            f"first {KINECT_V2_JOINTS[j]} at frame {f + 1}: ({x:.3g}, {y:.3g}, {z:.3g})",
            "out_of_volume",
        )


def bone_length_stats(rec: Recording) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median length and robust spread of each ``CHECKED_BONES`` bone.

    Only frames where both ends are tracked (state 2) count.

    Returns
    -------
    median : ndarray, shape (n_bones,), metres (NaN with fewer than ``MIN_BONE_SAMPLES``)
    robust_cv : ndarray, shape (n_bones,)
        1.4826 × median absolute deviation / median.
    n_samples : ndarray, shape (n_bones,), int
    """
    lengths = np.linalg.norm(rec.positions[:, _BONE_A] - rec.positions[:, _BONE_B], axis=-1)
    ok = (rec.states[:, _BONE_A] == TRACKED) & (rec.states[:, _BONE_B] == TRACKED)
    lengths = np.where(ok, lengths, np.nan)
    n = ok.sum(axis=0)
    enough = n >= MIN_BONE_SAMPLES
    median = np.full(len(CHECKED_BONES), np.nan)
    cv = np.full(len(CHECKED_BONES), np.nan)
    if enough.any():
        sub = lengths[:, enough]
        med = np.nanmedian(sub, axis=0)
        mad = np.nanmedian(np.abs(sub - med), axis=0)
        median[enough] = med
        with np.errstate(divide="ignore", invalid="ignore"):
            cv[enough] = _MAD_TO_SD * mad / med
    return median, cv, n


def check_bones(rec: Recording, settings: IngestSettings) -> None:
    """Median bone lengths in bounds (``bone_length``), stable over time (``bone_unstable``)."""
    median, cv, _ = bone_length_stats(rec)
    lo, hi = settings.min_bone_length_m, settings.max_bone_length_m
    bad = np.flatnonzero((median < lo) | (median > hi))
    if bad.size:
        parts = [f"{'–'.join(CHECKED_BONES[i])} {median[i]:.3f} m" for i in bad[:3]]
        raise _fail(
            rec,
            f"implausible bone length (median outside [{lo:g}, {hi:g}] m): {', '.join(parts)}",
            "bone_length",
        )
    bad = np.flatnonzero(cv > settings.max_bone_length_cv)
    if bad.size:
        parts = [f"{'–'.join(CHECKED_BONES[i])} {cv[i]:.2f}" for i in bad[:3]]
        raise _fail(
            rec,
            f"bone length changes wildly within the recording (robust CV > "
            f"{settings.max_bone_length_cv:g}): {', '.join(parts)}",
            "bone_unstable",
        )


def check_tracked_share(rec: Recording, settings: IngestSettings) -> None:
    """Enough of the mapping joints' samples are tracked, not inferred (``mostly_inferred``)."""
    states = rec.states[:, _MAP_IDX]
    share = float(np.mean(states == TRACKED)) if states.size else 0.0
    minimum = setting(settings, "min_tracked_share")
    if share < minimum:
        inferred = float(np.mean(states == INFERRED)) if states.size else 0.0
        raise _fail(
            rec,
            f"only {share:.0%} of the mapping joints' samples are tracked ({inferred:.0%} "
            f"inferred), at least {minimum:.0%} needed (ingest.min_tracked_share)",
            "mostly_inferred",
        )


def still_steps(rec: Recording, tol_m: float) -> np.ndarray:
    """Which frame steps leave the whole skeleton in place.

    Parameters
    ----------
    rec : Recording
    tol_m : float
        A step is still when no joint used (state ≠ 0) in both frames moves more
        than this, in metres.

    Returns
    -------
    ndarray, shape (n_frames - 1,), bool
        False where no joint is used in both frames.
    """
    used = (rec.states[1:] != NOT_TRACKED) & (rec.states[:-1] != NOT_TRACKED)
    with np.errstate(invalid="ignore"):
        moved = np.linalg.norm(np.diff(rec.positions, axis=0), axis=-1)
    moved = np.where(used, moved, -np.inf)
    return used.any(axis=1) & (moved.max(axis=1, initial=-np.inf) <= tol_m)


def check_frozen(rec: Recording, settings: IngestSettings) -> None:
    """Check that the skeleton is never constant for over ``max_frozen_s``, nor all along (``frozen``)."""
    if rec.n_frames < 3:
        return
    tol = setting(settings, "frozen_tol_m")
    still = still_steps(rec, tol)
    if still.mean() >= 0.9:
        raise _fail(
            rec,
            f"frozen skeleton: no joint moves more than {tol * 1000:g} mm in {int(still.sum())} "
            f"of {still.size} frame steps (a stalled sensor or a copied frame)",
            "frozen",
        )
    starts, ends = _runs(still)
    if not starts.size:
        return
    span = rec.time_s[ends] - rec.time_s[starts]
    worst = int(np.argmax(span))
    if span[worst] > (limit := setting(settings, "max_frozen_s")):
        raise _fail(
            rec,
            f"skeleton frozen for {span[worst]:.2f} s (frames {starts[worst] + 1}–"
            f"{ends[worst] + 1}): no joint moves more than {tol * 1000:g} mm (a stalled "
            f"sensor; at most {limit:g} s allowed, ingest.max_frozen_s)",
            "frozen",
        )


def joint_speeds(rec: Recording) -> np.ndarray:
    """Speed of each joint between consecutive frames where it is tracked in both.

    The time step is floored at the median step, so that jittered timestamps
    (two frames 2 ms apart) do not make a small move look fast.

    Returns
    -------
    ndarray, shape (n_frames - 1, 25), m/s
        NaN where the joint is not tracked in both frames.
    """
    dt = np.diff(rec.time_s)
    dt = np.maximum(dt, np.median(dt) if dt.size else 0.0)
    tracked = (rec.states[1:] == TRACKED) & (rec.states[:-1] == TRACKED)
    with np.errstate(invalid="ignore", divide="ignore"):
        speed = np.linalg.norm(np.diff(rec.positions, axis=0), axis=-1) / dt[:, None]
    return np.where(tracked & np.isfinite(speed), speed, np.nan)


def check_speed(rec: Recording, settings: IngestSettings) -> None:
    """No tracked joint moves faster than ``max_joint_speed_m_s`` (``teleport``)."""
    if rec.n_frames < 2:
        return
    speed = joint_speeds(rec)
    limit = setting(settings, "max_joint_speed_m_s")
    fast = np.nan_to_num(speed, nan=0.0) > limit
    if fast.any():
        frames, joints = np.nonzero(fast)
        f, j = int(frames[0]), int(joints[0])
        jump = float(np.linalg.norm(rec.positions[f + 1, j] - rec.positions[f, j]))
        raise _fail(
            rec,
            f"teleporting joint: {KINECT_V2_JOINTS[j]} jumps {jump:.2f} m between frames {f + 1} "
            f"and {f + 2} ({speed[f, j]:.0f} m/s; {int(fast.sum())} such step(s), physically "
            f"possible at most {limit:g} m/s, ingest.max_joint_speed_m_s)",
            "teleport",
        )


def torso_forward_z(rec: Recording) -> np.ndarray:
    """Z component (Kinect camera space) of the upper-torso forward axis x_T per frame.

    x_T = y_T × z_T with z_T = unit(SpineShoulder − SpineMid) and y_T the
    orthogonalised unit(ShoulderLeft − ShoulderRight) (reference/mapping.md §1.3).
    For a user facing the sensor it is negative.

    Returns
    -------
    ndarray, shape (n_frames,)
        NaN where one of the four joints is not tracked or the frame is degenerate.
    """
    p = rec.positions
    idx = [JOINT_INDEX[j] for j in ("SpineShoulder", "SpineMid", "ShoulderLeft", "ShoulderRight")]
    usable = (rec.states[:, idx] != NOT_TRACKED).all(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        up = p[:, idx[0]] - p[:, idx[1]]
        z_t = up / np.linalg.norm(up, axis=-1, keepdims=True)
        side = p[:, idx[2]] - p[:, idx[3]]
        side = side - np.sum(side * z_t, axis=-1, keepdims=True) * z_t
        y_t = side / np.linalg.norm(side, axis=-1, keepdims=True)
        x_t = np.cross(y_t, z_t)
    fz = x_t[:, 2]
    return np.where(usable & np.isfinite(fz), fz, np.nan)


def swap_steps(rec: Recording) -> np.ndarray:
    """Frame steps at which the left and right joints of ``SWAP_PAIRS`` exchange places.

    Returns
    -------
    ndarray, shape (n_frames - 1,), bool
        True where relabelling left ↔ right explains the step ``1 / SWAP_RATIO``
        times better than keeping the labels, and the joints moved at least
        ``SWAP_MIN_MOTION_M`` (a real skeleton never does this; a swapped file does).
    """
    left = [JOINT_INDEX[a] for a, _ in SWAP_PAIRS]
    right = [JOINT_INDEX[b] for _, b in SWAP_PAIRS]
    p = rec.positions
    l0, l1, r0, r1 = p[:-1, left], p[1:, left], p[:-1, right], p[1:, right]
    same = (np.linalg.norm(l1 - l0, axis=-1) + np.linalg.norm(r1 - r0, axis=-1)).sum(axis=-1)
    swapped = (np.linalg.norm(l1 - r0, axis=-1) + np.linalg.norm(r1 - l0, axis=-1)).sum(axis=-1)
    with np.errstate(invalid="ignore"):
        return (same > SWAP_MIN_MOTION_M) & (swapped < SWAP_RATIO * same)


def check_mirrored(rec: Recording, settings: IngestSettings) -> None:
    """Check that the torso faces the sensor and that left/right never swap part-way (``mirrored``, mapping.md §1.5)."""
    if not settings.mirror_check:
        return
    fz = torso_forward_z(rec)
    finite = fz[np.isfinite(fz)]
    if finite.size and (share := float(np.mean(finite > 0))) > 0.5:
        raise _fail(
            rec,
            f"mirrored skeleton (left/right swapped or x flipped): the torso faces away "
            f"from the sensor in {share:.0%} of frames",
            "mirrored",
        )
    if rec.n_frames >= 2 and (swaps := np.flatnonzero(swap_steps(rec))).size:
        k = int(swaps[0])
        raise _fail(
            rec,
            f"left/right swapped part-way: shoulders and hips exchange places between frames "
            f"{k + 1} and {k + 2}",
            "mirrored",
        )
    starts, ends = _runs(np.nan_to_num(fz, nan=0.0) > 0)
    if starts.size:
        span = rec.time_s[ends - 1] - rec.time_s[starts]
        worst = int(np.argmax(span))
        limit = setting(settings, "max_facing_away_s")
        if span[worst] > limit and (ends[worst] - starts[worst]) >= 0.2 * rec.n_frames:
            raise _fail(
                rec,
                f"left/right swapped part-way: the torso faces away from the sensor for "
                f"{span[worst]:.1f} s (frames {starts[worst] + 1}–{ends[worst]}; at most "
                f"{limit:g} s, ingest.max_facing_away_s)",
                "mirrored",
            )


Rule = Callable[[Recording, IngestSettings], None]

#: The rules, in the order they run (the first failure is the reason reported).
RULES: tuple[Rule, ...] = (
    check_time,
    check_frame_count,
    check_finite_tracked,
    check_mapping_joints,
    check_tracked_share,
    check_units,
    check_volume,
    check_frozen,
    check_mirrored,
    check_speed,
    check_bones,
)


def validate_recording(rec: Recording, settings: IngestSettings) -> Recording:
    """Drop repeated timestamps, then run every rule of ``RULES``.

    Parameters
    ----------
    rec : Recording
        A freshly read recording.
    settings : IngestSettings
        Thresholds.

    Returns
    -------
    Recording
        The recording without repeated-timestamp frames; ``extra`` gains
        ``n_frames_raw`` (if absent) and ``n_duplicates_dropped``.

    Raises
    ------
    InputFileError
        The first rule that fails, with its ``code``.
    """
    check_time(rec, settings)
    rec = drop_repeated_timestamps(rec)
    for rule in RULES:
        rule(rec, settings)
    return rec
