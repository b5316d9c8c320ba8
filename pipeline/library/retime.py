"""NAO-feasible timing of a balanced trajectory: StandInit lead-in, limits, time stretching.

:func:`playable_trajectory` (contract C2) turns one recording's balanced frames into the
trajectory every export is written from:

1. **Positions**: every joint inside ``NAO_V5_LIMITS`` (and the ankle-roll / ankle-pitch
   table of :mod:`pipeline.robot.model`), both HipYawPitch equal.
2. **Arms and head** are low-passed (Gaussian, sigma ``smooth_s``, zero phase): the
   mapped arm angles carry frame-to-frame jitter (ElbowYaw near a straight elbow) whose
   accelerations would otherwise stretch the whole motion. The legs are left as the
   balance made them (their feet constraints).
3. **Jumps**: where one joint moves more than :data:`JUMP_RATIO` × its (safe) velocity limit
   × the frame time in one frame and more than 3× its steps in the neighbouring frames
   (a step of the path itself, e.g. a mapping branch flip),
   the joint is replaced around the step by a minimum-jerk blend of :data:`JUMP_HALF_FRAMES`
   frames either side, so no time stretching has to absorb a discontinuity.
4. **Lead-in and end**: a minimum-jerk move from :data:`~pipeline.robot.STAND_INIT` to the
   first frame, long enough for the velocity and acceleration bounds (at least
   ``min_lead_in_s``); after the last frame a minimum-jerk return to StandInit
   (``end_pose = "return"``) or nothing (``"hold"``), then ``end_hold_s`` of hold. When
   both ends are in the nominal double-support stance (the planned balance's output),
   the legs of the lead-in and return are solved by the balance IK so the feet stay put
   and the CoM moves on a minimum-jerk line.
5. **Time stretching** (local): every source segment gets a dilation ``λ ≥ 1``; the path
   is resampled on a uniform ``rate_hz`` grid by linear interpolation in the dilated time,
   and wherever a sample's joint speed exceeds ``velocity_safety × NAO_V5_VELOCITY_LIMITS``
   or its second difference exceeds ``accel_limit_rad_s2``, the segments there are slowed
   (λ multiplied by the excess, spread to neighbours and smoothed so the speed changes
   gradually). Repeated until no sample violates a bound; if that does not converge, the
   whole trajectory is slowed uniformly. The stretch factor is the motion's duration
   after / before.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter1d, maximum_filter1d

from pipeline.config import RetimeSettings
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS, NAO_V5_VELOCITY_LIMITS
from pipeline.robot.abtn import enforce_limits
from pipeline.robot.angles import joint_matrix
from pipeline.robot.com_plan import min_jerk
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.posture import stand_init_vector
from pipeline.robot.sag import sag_compensated

#: Peak speed and acceleration of a minimum-jerk move of size D over T: 1.875 D/T, 5.774 D/T².
_MJ_V, _MJ_A = 1.875, 5.7735

VMAX: np.ndarray = np.array([NAO_V5_VELOCITY_LIMITS[j] for j in NAO_JOINTS])


#: Path steps (module docstring, step 3): a joint moving more than ``JUMP_RATIO`` × its
#: safe velocity limit × the frame time in one frame is a jump, blended over
#: ``JUMP_HALF_FRAMES`` frames either side.
JUMP_RATIO = 2.0
JUMP_HALF_FRAMES = 3
#: Rounds of local time stretching before the uniform fallback (step 5).
MAX_ITERATIONS = 40


def retime_settings(settings: Any | None) -> RetimeSettings:
    """Return the ``[retime]`` section of ``settings`` (a Settings or the section), or the defaults.

    The section's fields, defaults and bounds are defined once, on
    :class:`~pipeline.config.RetimeSettings`.
    """
    section = getattr(settings, "retime", settings)
    return RetimeSettings() if section is None else section


@dataclass(frozen=True)
class RetimeInfo:
    """What the retiming did (the library table shows it).

    Attributes
    ----------
    stretch_factor : float
        Duration of the motion part after / before (1 = played at the human's timing).
    lead_in_s, return_s, hold_s, duration_s : float
        Seconds: StandInit → first frame, last frame → StandInit (0 for "hold"), final
        hold, whole trajectory.
    peak_velocity_ratio_before : float
        max |joint speed| / NAO's velocity limit of the balanced frames at their own timing.
    peak_velocity_ratio : float
        The same for the retimed trajectory (≤ ``velocity_safety``).
    peak_accel_rad_s2 : float
        Largest joint acceleration of the retimed samples (second differences).
    n_jumps_smoothed : int
        Path steps replaced by a minimum-jerk blend.
    uniform_fallback : bool
        The local stretching did not converge and the whole motion was slowed uniformly.
    """

    stretch_factor: float
    lead_in_s: float
    return_s: float
    hold_s: float
    duration_s: float
    peak_velocity_ratio_before: float
    peak_velocity_ratio: float
    peak_accel_rad_s2: float
    n_jumps_smoothed: int
    uniform_fallback: bool


def min_jerk_duration(delta: np.ndarray, vmax: np.ndarray, amax: np.ndarray | float, minimum: float = 0.0) -> float:
    """Shortest minimum-jerk duration moving every joint by ``delta`` within the bounds, s."""
    d = np.abs(delta)
    return float(max(minimum, np.max(_MJ_V * d / vmax), np.sqrt(np.max(_MJ_A * d / amax))))


#: Columns the arm/head smoothing applies to (every joint but the legs).
_UPPER = np.array([i for i, j in enumerate(NAO_JOINTS) if j[1:4] not in ("Hip", "Kne", "Ank")])


def accel_bounds(o: RetimeSettings) -> np.ndarray:
    """Return the per-joint acceleration bound, shape (24,), rad/s².

    Legs get ``accel_limit_rad_s2``, the rest
    ``max(upper_accel_limit_rad_s2, accel_limit_rad_s2)``.

    Parameters
    ----------
    o : RetimeSettings
        The ``[retime]`` section.

    Returns
    -------
    ndarray of float64, shape (24,)
        Acceleration bound of each joint in ``NAO_JOINTS`` order, rad/s².
    """
    amax = np.full(len(NAO_JOINTS), float(o.accel_limit_rad_s2))
    amax[_UPPER] = max(o.upper_accel_limit_rad_s2, o.accel_limit_rad_s2)
    return amax


def smooth_upper_body(q: np.ndarray, t: np.ndarray, sigma_s: float) -> np.ndarray:
    """Arms and head (not the legs) low-passed with a Gaussian of ``sigma_s`` seconds, (n, 24)."""
    out = q.copy()
    if sigma_s <= 0 or len(q) < 3:
        return out
    dt = float(np.median(np.diff(t)))
    out[:, _UPPER] = gaussian_filter1d(q[:, _UPPER], sigma_s / dt, axis=0, mode="nearest")
    return out


def smooth_jumps(q: np.ndarray, dt: np.ndarray, vmax: np.ndarray, ratio: float, half: int) -> tuple[np.ndarray, int]:
    """Replace path steps by minimum-jerk blends (module docstring, step 2).

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    dt : ndarray, shape (n − 1,), seconds
    vmax : ndarray, shape (24,), rad/s
    ratio : float
    half : int
        Frames each side of the step that the blend spans.

    Returns
    -------
    q_new : ndarray, shape (n, 24)
    n_jumps : int
    """
    q = q.copy()
    n = len(q)
    if n < 3:
        return q, 0
    step = np.abs(np.diff(q, axis=0))
    pad = np.pad(step, ((1, 1), (0, 0)))
    neighbours = np.maximum(pad[:-2], pad[2:])
    # a jump: too fast for the limit AND an isolated step, 3x its neighbours (a sustained
    # fast motion is no jump: time stretching slows it down instead)
    ks, js = np.nonzero((step / (vmax * dt[:, None]) > ratio) & (step > 3.0 * neighbours))
    for k, j in zip(ks.tolist(), js.tolist(), strict=True):
        a, b = max(0, k - half), min(n - 1, k + 1 + half)
        s = min_jerk(np.linspace(0.0, 1.0, b - a + 1))
        q[a : b + 1, j] = q[a, j] + (q[b, j] - q[a, j]) * s
    return q, int(len(ks))


def _bridge(q_a: np.ndarray, q_b: np.ndarray, duration: float, rate: float, model: RobotModel) -> np.ndarray:
    """Sample a minimum-jerk bridge from ``q_a`` to ``q_b`` (both included), (m, 24).

    The legs come from the balance IK when both ends stand in the nominal stance.
    """
    from pipeline.robot.com_plan import nominal_stance
    from pipeline.robot.leg_ik import solve_legs
    from pipeline.robot.planned import motion_com_world

    m = max(2, int(np.ceil(duration * rate)) + 1)
    s = min_jerk(np.linspace(0.0, 1.0, m))[:, None]
    path = q_a + (q_b - q_a) * s
    ends = np.stack([q_a, q_b])
    stance = nominal_stance(model)
    phase = np.zeros(2, dtype=np.int8)
    com = motion_com_world(ends, model)
    check = solve_legs(ends, phase, com - stance.sole_offset[0], model, stance.width_m, iterations=0)
    if np.nanmax(check.feet_error_m) < 0.002:
        target = com[0] + (com[1] - com[0]) * s - stance.sole_offset[0]
        inner = solve_legs(path[1:-1], np.zeros(m - 2, dtype=np.int8), target[1:-1], model, stance.width_m)
        path[1:-1] = inner.q
    return path


def _resample(path: np.ndarray, tau: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear interpolation of ``path`` (m, 24) at times ``tau`` on a uniform grid (+ the end)."""
    grid = np.arange(0.0, tau[-1], 1.0 / rate)
    if tau[-1] - grid[-1] > 1e-9:
        grid = np.append(grid, tau[-1])
    out = np.column_stack([np.interp(grid, tau, path[:, j]) for j in range(path.shape[1])])
    return grid, out


def _violations(t: np.ndarray, q: np.ndarray, vlim: np.ndarray, amax: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Return the excess factor of each output sample and its time.

    The factor is > 1 where a bound is broken: speed / limit, or √(acceleration / bound),
    since time scaling by λ divides speeds by λ and accelerations by λ².
    """
    dt = np.diff(t)
    v = np.diff(q, axis=0) / dt[:, None]
    rv = np.max(np.abs(v) / vlim, axis=1)
    excess = np.zeros(len(t))
    excess[1:] = np.maximum(excess[1:], rv)
    if len(t) > 2:
        a = np.diff(v, axis=0) / ((dt[1:] + dt[:-1]) / 2)[:, None]
        ra = np.sqrt(np.max(np.abs(a) / amax, axis=1))
        excess[1:-1] = np.maximum(excess[1:-1], ra)
    return excess, t


def _stretch(
    path: np.ndarray, tau: np.ndarray, o: RetimeSettings, model: RobotModel
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Dilate the segments of ``path`` locally in time until the samples meet the bounds.

    The bounds are checked after the position limits are applied to the resampled samples.
    """
    vlim = o.velocity_safety * VMAX
    seg = np.diff(tau)
    lam = np.ones(len(seg))
    for _ in range(MAX_ITERATIONS):
        tw = np.concatenate([[0.0], np.cumsum(seg * lam)])
        t, q = _resample(path, tw, o.rate_hz)
        q = enforce_limits(q, model)
        excess, _ = _violations(t, q, vlim, accel_bounds(o))
        bad = excess > 1.0 + 1e-9
        if not bad.any():
            return t, q, tw, False
        need = np.ones(len(seg))
        idx = np.clip(np.searchsorted(tw, t[bad]) - 1, 0, len(seg) - 1)
        for shift in (-1, 0, 1):
            k = np.clip(idx + shift, 0, len(seg) - 1)
            np.maximum.at(need, k, excess[bad] * 1.05)
        grown = maximum_filter1d(need, size=5)
        lam = lam * np.maximum(need, gaussian_filter1d(grown, 2.0))
    factor = float(excess.max()) * 1.05
    tw = np.concatenate([[0.0], np.cumsum(seg * lam)]) * factor
    t, q = _resample(path, tw, o.rate_hz)
    return t, enforce_limits(q, model), tw, True


def _compose(
    q: np.ndarray, t: np.ndarray, stand: np.ndarray, o: RetimeSettings, model: RobotModel
) -> tuple[np.ndarray, np.ndarray, int, float, int]:
    """Lead-in + motion + return + hold as one path (m, 24) with nominal times (m,).

    Returns the path, its times, the number of lead-in samples before the first frame, the
    return duration (0 for "hold") and the number of hold samples.
    """
    vlim, amax = o.velocity_safety * VMAX, accel_bounds(o)
    t_lead = min_jerk_duration(q[0] - stand, vlim, amax, o.min_lead_in_s)
    lead = _bridge(stand, q[0], t_lead, o.rate_hz, model)
    parts, taus = [lead[:-1], q], [np.linspace(0, t_lead, len(lead))[:-1], t + t_lead]
    t_ret = 0.0
    if o.end_pose == "return":
        t_ret = min_jerk_duration(stand - q[-1], vlim, amax, o.min_lead_in_s)
        ret = _bridge(q[-1], stand, t_ret, o.rate_hz, model)
        parts.append(ret[1:])
        taus.append(taus[-1][-1] + np.linspace(0, t_ret, len(ret))[1:])
    end = np.concatenate(taus)[-1]
    hold_n = max(1, int(round(o.end_hold_s * o.rate_hz))) if o.end_hold_s > 0 else 0
    parts.append(np.repeat(parts[-1][-1:], hold_n, axis=0))
    taus.append(end + np.arange(1, hold_n + 1) * (o.end_hold_s / max(hold_n, 1)))
    return np.concatenate(parts), np.concatenate(taus), len(lead) - 1, t_ret, hold_n


def _source(balanced_df: pd.DataFrame, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    missing = [j for j in NAO_JOINTS if j not in balanced_df.columns]
    if missing or "time_s" not in balanced_df.columns or len(balanced_df) < 1:
        raise DataContractError(f"playable_trajectory needs time_s and all NAO joints (missing {missing[:4]})")
    t = balanced_df["time_s"].to_numpy(dtype=np.float64)
    if np.any(np.diff(t) <= 0) or not np.isfinite(t).all():
        raise DataContractError("playable_trajectory: time_s must be finite and strictly increasing")
    return t - t[0], enforce_limits(joint_matrix(balanced_df), model)


def playable_trajectory(
    balanced_df: pd.DataFrame, settings: Any | None = None, model: RobotModel | None = None
) -> tuple[pd.DataFrame, RetimeInfo]:
    """Return the export trajectory of one recording: StandInit first, NAO-feasible timing.

    Parameters
    ----------
    balanced_df : DataFrame
        One recording's balanced frames in time order: ``time_s`` (s) and the 24
        ``NAO_JOINTS`` (rad); other columns are ignored.
    settings : Settings or RetimeSettings, optional
        ``[retime]``: ``velocity_safety``, ``accel_limit_rad_s2``, ``rate_hz``,
        ``smooth_s``, ``min_lead_in_s``, ``end_pose``, ``end_hold_s``.
    model : RobotModel, optional
        Joint limits and the ankle table (default V5).

    Returns
    -------
    traj_df : DataFrame
        ``time_s`` (float64, from 0, strictly increasing, uniform at ``rate_hz`` but for
        the last step) then the 24 ``NAO_JOINTS`` (float64 rad); row 0 is StandInit.
        Every joint within its limits, every sample's speed within ``velocity_safety`` ×
        the velocity limit and every second difference within ``accel_limit_rad_s2``.
    info : RetimeInfo
    """
    o = retime_settings(settings)
    model = model or robot_model()
    t, q = _source(balanced_df, model)
    vlim = o.velocity_safety * VMAX
    dt = np.diff(t)
    before = float(np.max(np.abs(np.diff(q, axis=0)) / dt[:, None] / VMAX)) if len(q) > 1 else 0.0
    q, n_jumps = smooth_jumps(q, dt, vlim, JUMP_RATIO, JUMP_HALF_FRAMES) if len(q) > 2 else (q, 0)
    q = smooth_upper_body(q, t, o.smooth_s)
    if o.sag_stiffness_nm_per_rad > 0:
        q = enforce_limits(sag_compensated(q, o.sag_stiffness_nm_per_rad, model), model)
    stand = enforce_limits(stand_init_vector()[None], model)[0]
    path, tau, n_lead, t_ret, hold_n = _compose(q, t, stand, o, model)
    grid, out, tw, uniform = _stretch(path, tau, o, model)
    out[0] = stand
    motion_after = tw[n_lead + len(q) - 1] - tw[n_lead]
    motion_before = t[-1] if len(t) > 1 else 0.0
    v = np.abs(np.diff(out, axis=0)) / np.diff(grid)[:, None]
    a = np.abs(np.diff(v, axis=0)) / ((np.diff(grid)[1:] + np.diff(grid)[:-1]) / 2)[:, None]
    info = RetimeInfo(
        stretch_factor=float(motion_after / motion_before) if motion_before > 0 else 1.0,
        lead_in_s=float(tw[n_lead]), return_s=float(t_ret and tw[-1 - hold_n] - tw[n_lead + len(q) - 1]),
        hold_s=float(o.end_hold_s if hold_n else 0.0), duration_s=float(grid[-1]),
        peak_velocity_ratio_before=before, peak_velocity_ratio=float(np.max(v / VMAX)) if len(v) else 0.0,
        peak_accel_rad_s2=float(a.max()) if a.size else 0.0, n_jumps_smoothed=n_jumps,
        uniform_fallback=uniform,
    )  # fmt: skip
    traj = pd.DataFrame(out, columns=list(NAO_JOINTS))
    traj.insert(0, "time_s", grid)
    return traj, info


#: Columns :func:`retime_table` adds per recording (prefixed ``retime_``).
RETIME_COLUMNS: tuple[str, ...] = tuple(f"retime_{f.name}" for f in fields(RetimeInfo))


def retime_table(balanced: pd.DataFrame, settings: Any | None = None) -> pd.DataFrame:
    """:class:`RetimeInfo` of every recording of a balanced frame table.

    Parameters
    ----------
    balanced : DataFrame
        ``recording_id``, ``time_s`` and the NAO joints, rows of a recording in time order.
    settings : Settings or RetimeSettings, optional

    Returns
    -------
    DataFrame
        ``recording_id`` then :data:`RETIME_COLUMNS`, one row per recording (sorted).
    """
    rows = []
    for rid, g in balanced.groupby("recording_id", sort=True):
        _, info = playable_trajectory(g, settings)
        rows.append({"recording_id": rid, **{f"retime_{k}": v for k, v in info.__dict__.items()}})
    return pd.DataFrame(rows, columns=["recording_id", *RETIME_COLUMNS])


def balance_and_retime(
    frames: pd.DataFrame, settings: Any
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Balance every recording (:func:`pipeline.robot.balance_recordings`) and add its retime info.

    Returns
    -------
    balanced, report, per_recording : DataFrame
        As :func:`~pipeline.robot.summary.balance_recordings`; ``per_recording`` gains
        :data:`RETIME_COLUMNS`.
    """
    from pipeline.robot.summary import balance_recordings

    balanced, report, per_rec = balance_recordings(frames, settings.balance)
    per_rec = per_rec.merge(retime_table(balanced, settings), on="recording_id", how="left")
    return balanced, report, per_rec
