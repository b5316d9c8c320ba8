"""Per-frame foot contacts from the Kinect feet: floor, foot lift, foot speed, hysteresis.

For each frame, each foot is *in contact* (bears load on the floor) or not; both feet
off is flight. The rule (docs/PREPROCESS.md, "Foot contacts"):

1. **Floor.** The source's floor plane where it has one (Kinect v2 SDK
   ``FloorClipPlane``, ``Recording.extra["floor_clip_plane"]``; ``source="sdk"``).
   Otherwise a per-recording fit (``source="fit"``): the normal is the body's "up"
   (the median direction mid-ankle → SpineShoulder over the most upright frames),
   tilted to a plane through the lowest foot samples when the feet cover enough floor
   area (walking); the offset puts the floor at a low percentile of the Foot joints.
2. **Lift.** Kinect puts the Ankle and Foot joints some centimetres above the sole, by
   an amount that differs by foot, subject and sensor, so each joint's resting height
   above the floor is its own low percentile over the recording. A foot's lift is the
   smaller of its two joints' heights above their resting heights (a heel raise keeps
   the toes down and vice versa).
3. **Speed.** Speed of the slower of the foot's two joints (Savitzky-Golay derivative).
4. **Reliability.** Kinect loses the feet when they are occluded or when a hand is at
   the foot (touching the toes) and then returns a collapsed leg (knee at the ankle's
   height). Where the foot joints are invalid, the leg is collapsed or a hand is
   within ``hand_clearance_m`` of the foot, the measurement is not used: the contact
   state is carried over from the last reliable frame (contact before the first).
5. **Hysteresis.** A foot touches down when its lift is below ``height_on_m`` and its
   speed below ``speed_on_mps``; it lifts off when its lift exceeds ``height_off_m``,
   its speed exceeds ``speed_off_mps`` or it slides more than ``slip_m`` along the
   floor within ``slip_window_s`` (a loaded foot does not slide; :func:`foot_slip`).
   On < off, so noise near one threshold cannot toggle the state. Phases shorter
   than ``min_phase_s`` are merged into their neighbours.
6. **Flight from the hip** (``hip_flight``). Kinect v1 keeps the foot joints near the
   floor through many jumps; a hip higher than standing legs can hold it, reached at
   a take-off speed with the torso upright, lifts both feet (:func:`hip_flight`).

Everything is vectorised over frames (no per-frame Python loop).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from pipeline.config import ContactsSettings
from pipeline.joints import JOINT_INDEX
from pipeline.preprocess.holds import fill_from_nearest, hold_previous
from pipeline.preprocess.savgol import savgol_filter  # numpy operators, same results as SciPy

SIDES = ("Left", "Right")
#: Floor sources: the sensor's own plane, or a fit to the skeleton.
FLOOR_SOURCES = ("sdk", "fit")


@dataclass(frozen=True)
class Floor:
    """A floor plane in Kinect camera space: ``height(p) = normal · p + offset_m``.

    Attributes
    ----------
    normal : ndarray, shape (3,)
        Unit normal pointing up (away from the floor).
    offset_m : float
        Height of the camera origin above the floor, metres (the SDK's ``w``).
    source : {"sdk", "fit"}
    """

    normal: np.ndarray
    offset_m: float
    source: str = "fit"

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed height above the floor, metres; ``points`` shape (..., 3) → (...)."""
        return np.asarray(points, dtype=np.float64) @ self.normal + self.offset_m

    def to_row(self) -> dict[str, Any]:
        """Return the ``floors.parquet`` columns (without ``recording_id``)."""
        nx, ny, nz = (float(v) for v in self.normal)
        return {"normal_x": nx, "normal_y": ny, "normal_z": nz,
                "offset_m": float(self.offset_m), "source": self.source}  # fmt: skip


class FootContacts(NamedTuple):
    """Per-frame foot contacts of one recording.

    Attributes
    ----------
    left, right : ndarray, shape (n,), bool
        True where that foot is in contact (bears load); both False = flight.
    height_m : ndarray, shape (n, 2), metres
        Lift of the left / right foot above its resting height (NaN where not measured).
    speed_mps : ndarray, shape (n, 2), m/s
        Speed of the left / right foot (slower of its Ankle and Foot joints).
    reliable : ndarray, shape (n, 2), bool
        Where the foot reading was used (elsewhere the state is carried over).
    floor : Floor
        The floor used.
    """

    left: np.ndarray
    right: np.ndarray
    height_m: np.ndarray
    speed_mps: np.ndarray
    reliable: np.ndarray
    floor: Floor


def _odd_window(seconds: float, dt: float, n: int) -> int:
    w = int(round(seconds / dt)) | 1
    w = min(max(w, 3), n if n % 2 else n - 1)
    return w if w >= 3 else 0


def smooth_positions(
    positions: np.ndarray, dt: float, window_s: float, deriv: int = 0
) -> np.ndarray:
    """Savitzky-Golay (order 2) smoothing or differentiation of joint tracks.

    Parameters
    ----------
    positions : ndarray, shape (n, k, 3), metres
        NaN where unknown (filled from the nearest known frame first).
    dt : float
        Frame interval, seconds.
    window_s : float
        Window, seconds (an odd number of frames ≥ 3; shrunk for short recordings).
    deriv : {0, 1}
        0: smoothed positions (m); 1: velocities (m/s).

    Returns
    -------
    ndarray, shape (n, k, 3)
        NaN where the input was NaN.
    """
    p = np.asarray(positions, dtype=np.float64)
    n = p.shape[0]
    missing = ~np.isfinite(p)
    flat = fill_from_nearest(p.reshape(n, -1))
    flat = np.where(np.isfinite(flat), flat, 0.0)
    w = _odd_window(window_s, dt, n)
    if w == 0:
        out = np.zeros_like(flat) if deriv else flat
    else:
        out = savgol_filter(flat, w, 2, deriv=deriv, delta=dt, axis=0, mode="interp")
    out = out.reshape(p.shape)
    out[missing] = np.nan
    return out


def _joint(p: np.ndarray, name: str) -> np.ndarray:
    return p[:, JOINT_INDEX[name]]


def upright_frames(positions: np.ndarray, upright_fraction: float = 0.3) -> np.ndarray:
    """Return the most upright frames: the longest mid-ankle → SpineShoulder vectors.

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres (NaN = unknown)
    upright_fraction : float
        Share of the frames with that vector known to return.

    Returns
    -------
    ndarray, shape (n,), bool
        Standing straight on both feet: a lifted foot, a bend or a squat shortens the
        vector. All False when no frame has the joints.
    """
    p = np.asarray(positions, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        ankles = np.stack([_joint(p, "AnkleLeft"), _joint(p, "AnkleRight")])
        mid = np.nanmean(ankles, axis=0) if np.isfinite(ankles).any() else ankles[0]
        length = np.linalg.norm(_joint(p, "SpineShoulder") - mid, axis=1)
    ok = np.isfinite(length) & (length > 1e-6)
    if not ok.any():
        return ok
    return ok & (length >= np.percentile(length[ok], 100.0 * (1.0 - upright_fraction)))


def body_up(positions: np.ndarray, upright_fraction: float = 0.3) -> np.ndarray:
    """Return the body's "up" direction in camera space, from its most upright frames.

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres
        NaN where a joint is unknown.
    upright_fraction : float
        Share of the frames (:func:`upright_frames`) whose median mid-ankle →
        SpineShoulder direction is "up".

    Returns
    -------
    ndarray, shape (3,)
        Unit vector; Kinect's +y when no frame has the joints.
    """
    p = np.asarray(positions, dtype=np.float64)
    top = upright_frames(p, upright_fraction)
    if not top.any():
        return np.array([0.0, 1.0, 0.0])
    with np.errstate(invalid="ignore"):
        mid = np.nanmean(np.stack([_joint(p, "AnkleLeft"), _joint(p, "AnkleRight")]), axis=0)
    d = (_joint(p, "SpineShoulder") - mid)[top]
    u = np.median(d / np.linalg.norm(d, axis=1, keepdims=True), axis=0)
    norm = np.linalg.norm(u)
    return u / norm if norm > 1e-9 else np.array([0.0, 1.0, 0.0])


def foot_reliability(
    positions: np.ndarray, up: np.ndarray, settings: ContactsSettings
) -> np.ndarray:
    """Where each foot's reading can be trusted (module docstring, rule 4).

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres (NaN = unknown)
    up : ndarray, shape (3,)
        Unit up direction.
    settings : ContactsSettings
        ``hand_clearance_m``, ``min_shank_rise``.

    Returns
    -------
    ndarray, shape (n, 2), bool
        Left, right: Ankle, Foot and Knee known; the knee above the ankle by at least
        ``min_shank_rise`` × the recording's median shank length; no hand or wrist
        within ``hand_clearance_m`` of the Ankle or Foot joint, nor below the knee
        (the body folded over the legs hides the feet from a frontal sensor).
    """
    p = np.asarray(positions, dtype=np.float64)
    hands = p[:, [JOINT_INDEX[j] for j in ("HandLeft", "HandRight", "WristLeft", "WristRight")]]
    with np.errstate(invalid="ignore"):
        hand_low = np.where(np.isfinite(hands).all(2), hands @ up, np.inf).min(axis=1)
    out = np.zeros((p.shape[0], 2), dtype=bool)
    with np.errstate(invalid="ignore"):
        for k, side in enumerate(SIDES):
            ankle, foot, knee = (_joint(p, f"{j}{side}") for j in ("Ankle", "Foot", "Knee"))
            known = np.isfinite(ankle).all(1) & np.isfinite(foot).all(1) & np.isfinite(knee).all(1)
            shank = np.linalg.norm(knee - ankle, axis=1)
            typical = np.median(shank[known]) if known.any() else np.nan
            upright = (knee - ankle) @ up >= settings.min_shank_rise * typical
            gaps = np.linalg.norm(
                hands[:, :, None, :] - np.stack([ankle, foot], 1)[:, None], axis=3
            )
            gaps = np.where(np.isfinite(gaps), gaps, np.inf).min(axis=(1, 2))
            clear = (gaps >= settings.hand_clearance_m) & (hand_low >= knee @ up)
            out[:, k] = known & upright & clear
    return out


def _cell_lows(xy: np.ndarray, h: np.ndarray, cell_m: float, q: float) -> np.ndarray:
    """Per floor cell (≥ 5 samples): centre x, y and the q-quantile height; shape (k, 3)."""
    cells = np.floor(xy / cell_m).astype(np.int64)
    _, inv = np.unique(cells, axis=0, return_inverse=True)
    inv = inv.ravel()
    counts = np.bincount(inv)
    order = np.lexsort((h, inv))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    low = h[order[starts + np.floor(q * (counts - 1)).astype(np.int64)]]
    cx = np.bincount(inv, xy[:, 0]) / counts
    cy = np.bincount(inv, xy[:, 1]) / counts
    keep = counts >= 5
    return np.column_stack([cx, cy, low])[keep]


def _tilted_normal(points: np.ndarray, up: np.ndarray, settings: ContactsSettings) -> np.ndarray:
    """Tilt ``up`` to the plane through the lowest foot samples, if they are wide enough.

    They are when they span at least ``floor_min_extent_m`` in both floor directions.
    """
    e1 = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    xy = np.column_stack([points @ e1, points @ e2])
    lows = _cell_lows(xy, points @ up, settings.floor_cell_m, settings.floor_percentile / 100.0)
    if lows.shape[0] < 3:
        return up
    centred = lows[:, :2] - lows[:, :2].mean(axis=0)
    _, vecs = np.linalg.eigh(centred.T @ centred)
    coords = centred @ vecs
    spans = np.ptp(coords, axis=0) >= settings.floor_min_extent_m
    if not spans.all():
        return up
    design = np.column_stack([coords[:, spans], np.ones(lows.shape[0])])
    coef, *_ = np.linalg.lstsq(design, lows[:, 2], rcond=None)
    slope_xy = vecs[:, spans] @ coef[:-1]
    normal = up - slope_xy[0] * e1 - slope_xy[1] * e2
    normal /= np.linalg.norm(normal)
    tilt = np.degrees(np.arccos(np.clip(normal @ up, -1.0, 1.0)))
    return normal if tilt <= settings.max_floor_tilt_deg else up


def fit_floor(
    positions: np.ndarray,
    reliable: np.ndarray | None = None,
    settings: ContactsSettings | None = None,
    up: np.ndarray | None = None,
) -> Floor:
    """Return a per-recording floor plane from the skeleton (``source="fit"``).

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres (NaN = unknown)
    reliable : ndarray, shape (n, 2), bool, optional
        Foot readings to use (default: every known one).
    settings : ContactsSettings, optional
    up : ndarray, shape (3,), optional
        The body's up (default :func:`body_up`).

    Returns
    -------
    Floor
        Normal: ``up``, tilted to the lowest foot samples when they span at least
        ``floor_min_extent_m`` in both directions (and by at most
        ``max_floor_tilt_deg``); offset: the ``floor_percentile`` of the Foot joints'
        heights is 0 (the Ankle joints when no Foot joint is known, any joint last).
    """
    s = settings or ContactsSettings()
    p = np.asarray(positions, dtype=np.float64)
    u = body_up(p, s.upright_fraction) if up is None else np.asarray(up, dtype=np.float64)
    use = np.ones((p.shape[0], 2), dtype=bool) if reliable is None else np.asarray(reliable)
    pts = np.zeros((0, 3))
    for joints in (("FootLeft", "FootRight"), ("AnkleLeft", "AnkleRight")):
        pts = np.concatenate([_joint(p, j)[use[:, k]] for k, j in enumerate(joints)])
        pts = pts[np.isfinite(pts).all(axis=1)]
        if pts.shape[0]:
            break
    if not pts.shape[0]:
        pts = p.reshape(-1, 3)
        pts = pts[np.isfinite(pts).all(axis=1)]
    if not pts.shape[0]:
        return Floor(u, 0.0, "fit")
    normal = _tilted_normal(pts, u, s)
    offset = -float(np.percentile(pts @ normal, s.floor_percentile))
    return Floor(normal, offset, "fit")


def sdk_floor(plane: Any) -> Floor | None:
    """Return a Kinect SDK ``FloorClipPlane`` (x, y, z, w) as a :class:`Floor`, if usable.

    Parameters
    ----------
    plane : sequence of 4 floats or None
        ``(x, y, z, w)``: the floor is ``x·X + y·Y + z·Z + w = 0`` in camera space, the
        normal points up and ``w`` is the sensor's height above the floor (m). The SDK
        reports all zeros when it has not found the floor.

    Returns
    -------
    Floor or None
        None when absent, not finite or zero.
    """
    if plane is None:
        return None
    v = np.asarray(plane, dtype=np.float64).ravel()
    if v.shape != (4,) or not np.isfinite(v).all():
        return None
    norm = np.linalg.norm(v[:3])
    if norm < 1e-6:
        return None
    return Floor(v[:3] / norm, float(v[3] / norm), "sdk")


def hysteresis(enter: np.ndarray, leave: np.ndarray, initial: bool = True) -> np.ndarray:
    """Two-threshold state: True from an ``enter`` frame until the next ``leave`` frame.

    Parameters
    ----------
    enter, leave : ndarray of bool, shape (n,) or (n, k)
        Never both True at a frame (on/off thresholds are apart).
    initial : bool
        State before the first event.

    Returns
    -------
    ndarray of bool, same shape
    """
    event = np.where(enter, 1.0, np.where(leave, 0.0, np.nan))
    return hold_previous(event, np.isnan(event), float(initial)) > 0.5


def _flip_short_runs(state: np.ndarray, min_frames: int, value: bool) -> np.ndarray:
    n = state.shape[0]
    change = np.flatnonzero(state[1:] != state[:-1]) + 1
    if change.size == 0:
        return state
    starts = np.concatenate([[0], change])
    lengths = np.diff(np.concatenate([starts, [n]]))
    flip = (state[starts] == value) & (lengths < min_frames)
    return np.where(np.repeat(flip, lengths), not value, state)


def merge_short_phases(state: np.ndarray, min_frames: int) -> np.ndarray:
    """Remove phases shorter than ``min_frames``: short swings first, then short contacts.

    Parameters
    ----------
    state : ndarray of bool, shape (n,)
    min_frames : int

    Returns
    -------
    ndarray of bool, shape (n,)
        A run shorter than ``min_frames`` takes its neighbours' value (when the
        recording has more than one run).
    """
    s = np.asarray(state, dtype=bool)
    if min_frames <= 1 or s.shape[0] < 2:
        return s.copy()
    return _flip_short_runs(_flip_short_runs(s, min_frames, False), min_frames, True)


def _speeds(velocity: np.ndarray) -> np.ndarray:
    """Speed of the slower of each foot's Ankle and Foot joints, m/s, shape (n, 2)."""
    with np.errstate(invalid="ignore"):
        return np.column_stack([
            np.fmin(*(np.linalg.norm(_joint(velocity, f"{j}{side}"), axis=1) for j in ("Ankle", "Foot")))
            for side in SIDES
        ])  # fmt: skip


def foot_slip(
    smoothed: np.ndarray,
    up: np.ndarray,
    dt: float,
    window_s: float,
    reliable: np.ndarray | None = None,
) -> np.ndarray:
    """Horizontal displacement of each foot across a centred window, metres, shape (n, 2).

    A foot bearing load does not slide. The slip at ``t`` is the smaller of its
    displacements along the floor from ``t − window_s/2`` to ``t`` and from ``t`` to
    ``t + window_s/2`` (a foot moving on both sides of ``t``; a stance foot next to its
    touch-down or lift-off is still on one side), the smaller of its Ankle and Foot
    joints'. NaN where unknown or where the window's ends or ``t`` are not
    ``reliable`` (shape (n, 2), optional).
    """
    n = smoothed.shape[0]
    half = max(int(round(0.5 * window_s / dt)), 1)
    i = np.arange(n)
    i0, i1 = np.clip(i - half, 0, n - 1), np.clip(i + half, 0, n - 1)
    out = np.full((n, 2), np.nan)
    with np.errstate(invalid="ignore"):
        for k, side in enumerate(SIDES):
            moves = []
            for name in (f"Ankle{side}", f"Foot{side}"):
                x = _joint(smoothed, name)
                x = x - (x @ up)[:, None] * up
                back = np.linalg.norm(x - x[i0], axis=1)
                ahead = np.linalg.norm(x[i1] - x, axis=1)
                moves.append(np.minimum(back, ahead))
            out[:, k] = np.fmin(*moves)
    if reliable is not None:
        out[~(reliable[i0] & reliable[i1] & reliable)] = np.nan
    return out


def _foot_signals(
    smoothed: np.ndarray, velocity: np.ndarray, floor: Floor, usable: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Lift (m) and speed (m/s) of both feet, shape (n, 2) each.

    A joint's resting height is its median height over the ``usable`` frames of its
    foot (standing and reliable), else over all its known frames.
    """
    n = smoothed.shape[0]
    lift, speed = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    with np.errstate(invalid="ignore"):
        for k, side in enumerate(SIDES):
            lifts, speeds = [], []
            for name in (f"Ankle{side}", f"Foot{side}"):
                h = floor.height(_joint(smoothed, name))
                base = h[usable[:, k] & np.isfinite(h)]
                if not base.size:
                    base = h[np.isfinite(h)]
                rest = float(np.median(base)) if base.size else 0.0
                lifts.append(h - rest)
                speeds.append(np.linalg.norm(_joint(velocity, name), axis=1))
            lift[:, k] = np.fmin(*lifts)
            speed[:, k] = np.fmin(*speeds)
    return lift, speed


def torso_tilt_deg(smoothed: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Angle of SpineBase → SpineShoulder from ``up``, degrees, shape (n,) (NaN unknown)."""
    torso = _joint(smoothed, "SpineShoulder") - _joint(smoothed, "SpineBase")
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = (torso @ up) / np.linalg.norm(torso, axis=1)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def hip_flight(
    smoothed: np.ndarray,
    velocity: np.ndarray,
    floor: Floor,
    lift: np.ndarray,
    both_down: np.ndarray,
    dt: float,
    settings: ContactsSettings,
) -> np.ndarray:
    """Frames where the hip is higher than legs standing on the floor can hold it: flight.

    Kinect v1 tends to keep the Ankle and Foot joints near the floor through a jump,
    so the feet alone miss flight. The hip cannot: with both feet on the floor,
    SpineBase stays within its straight-legged standing height plus what the feet
    rose (heel raise included). A frame is flight when the hip is more than
    ``flight_hip_rise_m`` above that, the torso is upright (within
    ``flight_max_tilt_deg``: bending and reaching move Kinect's hip estimate) and the
    hip rose at a take-off speed (above ``flight_takeoff_mps`` within
    ``flight_window_s``): a jump leaves the floor fast, a tracking drift does not.

    Parameters
    ----------
    smoothed, velocity : ndarray, shape (n, 25, 3)
        Smoothed joint positions (m) and their velocities (m/s).
    floor : Floor
    lift : ndarray, shape (n, 2), metres
        Foot lifts above their resting heights (NaN unknown).
    both_down : ndarray, shape (n,), bool
        Frames the feet alone call double support (they define standing).
    dt : float
        Frame period, seconds.
    settings : ContactsSettings

    Returns
    -------
    ndarray, shape (n,), bool
        All False when fewer than 5 frames show the person standing still upright.
    """
    s = settings
    n = smoothed.shape[0]
    hip = floor.height(_joint(smoothed, "SpineBase"))
    upright = torso_tilt_deg(smoothed, floor.normal) < s.flight_max_tilt_deg
    with np.errstate(invalid="ignore"):
        foot_lift = np.fmax(np.nanmax(np.where(np.isfinite(lift), lift, -np.inf), axis=1), 0.0)
        still = _speeds(velocity).max(axis=1) < s.speed_on_mps
        standing = both_down & still & upright & (foot_lift < s.height_on_m) & np.isfinite(hip)
        if np.count_nonzero(standing) < 5:
            return np.zeros(n, dtype=bool)
        rise = hip - float(np.median(hip[standing])) - foot_lift
        rising = (velocity[:, JOINT_INDEX["SpineBase"]] @ floor.normal) > s.flight_takeoff_mps
    half = int(round(s.flight_window_s / dt)) if dt > 0 else 0
    window = np.ones(2 * half + 1)
    near_takeoff = np.convolve(rising.astype(np.float64), window, "full")[half : half + n] > 0
    return (rise > s.flight_hip_rise_m) & upright & near_takeoff


def foot_contacts(
    positions: np.ndarray,
    time_s: np.ndarray,
    settings: ContactsSettings | None = None,
    floor: Floor | None = None,
) -> FootContacts:
    """Left and right foot contact per frame (module docstring).

    Parameters
    ----------
    positions : ndarray, shape (n, 25, 3), metres
        Kinect camera-space joints in ``KINECT_V2_JOINTS`` order, NaN where unknown
        (e.g. ``Resampled.positions``).
    time_s : ndarray, shape (n,), seconds
        Frame times (uniform, e.g. the 30 Hz grid).
    settings : ContactsSettings, optional
        The ``[contacts]`` settings (default: ``ContactsSettings()``).
    floor : Floor, optional
        The source's floor plane (e.g. :func:`sdk_floor`); fitted when omitted.

    Returns
    -------
    FootContacts
    """
    s = settings or ContactsSettings()
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(time_s, dtype=np.float64)
    n = p.shape[0]
    if p.ndim != 3 or p.shape[1:] != (25, 3) or t.shape != (n,):
        raise ValueError(f"positions must be (n, 25, 3) and time_s (n,), got {p.shape}, {t.shape}")
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0 / 30.0
    smoothed = smooth_positions(p, dt, s.smooth_s)
    velocity = smooth_positions(p, dt, s.smooth_s, deriv=1)
    up = body_up(smoothed, s.upright_fraction) if floor is None else floor.normal
    reliable = foot_reliability(smoothed, up, s)
    if floor is None:
        floor = fit_floor(smoothed, reliable, s, up)
    still = _speeds(velocity) < s.speed_on_mps
    standing = reliable & still & upright_frames(smoothed, s.upright_fraction)[:, None]
    lift, speed = _foot_signals(smoothed, velocity, floor, standing)
    with np.errstate(invalid="ignore"):
        reliable = reliable & (lift >= -s.max_sink_m)
        slip = foot_slip(smoothed, floor.normal, dt, s.slip_window_s, reliable)
        enter = reliable & (speed < s.speed_on_mps) & (lift < s.height_on_m)
        moved = (lift > s.height_off_m) | (speed > s.speed_off_mps) | (slip > s.slip_m)
        leave = reliable & ~enter & moved
    min_frames = int(round(s.min_phase_s / dt)) if dt > 0 else 1
    if s.hip_flight:
        first = hysteresis(enter, leave, initial=True)
        cue = hip_flight(smoothed, velocity, floor, lift, first[:, 0] & first[:, 1], dt, s)
        cue = _flip_short_runs(cue, min_frames, True)
        enter = enter & ~cue[:, None]
        leave = leave | cue[:, None]
    state = hysteresis(enter, leave, initial=True)
    left = merge_short_phases(state[:, 0], min_frames)
    right = merge_short_phases(state[:, 1], min_frames)
    return FootContacts(left, right, lift, speed, reliable, floor)
