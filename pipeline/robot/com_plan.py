"""A planned CoM ground-projection trajectory from per-frame foot support.

The planned balance (:mod:`pipeline.robot.planned`) keeps NAO's feet in a fixed
**nominal stance** (StandInit's: soles flat, parallel, ``2 · HipOffsetY`` apart) whenever
both feet are down, and plans where the CoM's ground projection must be:

* **double support**: where the motion's own CoM is (its projection relative to the
  midpoint of the mapped soles, smoothed over ``smooth_s``), clamped into the two-sole
  hull shrunk by ``com_margin_m``;
* **before a foot lifts**: a minimum-jerk transfer of ``transfer_s`` seconds (shorter when
  the double-support gap is shorter: half of it between two runs, all the time since the
  recording's start before the first run) to the centre of the stance sole, reached at
  the first single-support frame;
* **single support**: over the centre of the stance sole;
* **after touch-down**: a minimum-jerk transfer back (same duration rule). Between two
  single-support runs on the same foot with a gap shorter than two transfers, the CoM
  stays over that foot.

World frame ("stance frame"): origin midway between the nominal soles, x forward, y left,
z up; the left sole frame sits at (0, +w/2, 0), the right at (0, −w/2, 0), both axes
parallel to the world's.

Phases (:class:`~pipeline.robot.support.Phase`): the support rule gives them per frame;
:func:`planned_phases` then makes them plannable: flight (no foot down) becomes double
support (NAO cannot jump), single-support runs shorter than ``min_single_s`` become
double support (the foot stays down), a run that starts within ``min_lead_s`` of the
recording's start (or ends within it of the end) is shortened, so every recording starts
and ends on both feet with time to move the CoM, and a switch from one stance foot to
the other (a step, a lunge) gets at least ``min_switch_s`` (two transfers) of double
support between them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter1d

from pipeline.robot.model import RobotModel
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    RIGHT,
    convex_hull_batch,
    polygon_centroid,
    sole_outline,
)


def min_jerk(x: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile ``10x³ − 15x⁴ + 6x⁵`` of ``x`` clipped to [0, 1] (0 → 0, 1 → 1)."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10.0 - 15.0 * x + 6.0 * x**2)


class Stance(NamedTuple):
    """The nominal stance in the world (stance) frame, metres.

    Attributes
    ----------
    width_m : float
        Distance between the two sole origins (y).
    sole_offset : ndarray, shape (3, 2)
        Ground position of the reference sole frame per phase code (DOUBLE → left sole,
        LEFT → left sole, RIGHT → right sole).
    sole_centre : ndarray, shape (3, 2)
        Planned CoM ground point in single support per phase code (row DOUBLE unused:
        the hull centroid): the centroid of that sole's outline, world frame.
    hull : ndarray, shape (k, 2)
        The double-support polygon (convex hull of both soles), world frame, CCW.
    """

    width_m: float
    sole_offset: np.ndarray
    sole_centre: np.ndarray
    hull: np.ndarray


def nominal_stance(model: RobotModel, single_target_x_m: float | None = None) -> Stance:
    """Return the StandInit stance of ``model``: soles ``2 · HipOffsetY`` apart (100 mm on NAO).

    ``single_target_x_m``: the single-support CoM target lies this far ahead of the stance
    ankle's ground projection, on its line (y = 0 in the sole frame); None = the sole's
    centroid (32 mm ahead, 6 mm outward). Near the ankle axis the stance ankle needs the
    least torque (the CoM 32 mm ahead costs 1.7 N·m of NAO's ~3 N·m static), and the CoM
    still stays >= 38 mm from every sole edge.
    """
    w = 2.0 * model.dims.hip_offset_y
    p_l, p_r = np.array([0.0, w / 2]), np.array([0.0, -w / 2])
    left, right = sole_outline("left") + p_l, sole_outline("right") + p_r
    verts, count = convex_hull_batch(np.concatenate([left, right])[None])
    hull = verts[0, : int(count[0])]
    offset = np.stack([p_l, p_l, p_r])
    centre = np.stack([polygon_centroid(hull[None])[0],
                       polygon_centroid(left[None])[0], polygon_centroid(right[None])[0]])
    if single_target_x_m is not None:
        centre[1:] = offset[1:] + [single_target_x_m, 0.0]
    return Stance(w, offset, centre, hull)


def inset_polygon(vertices: np.ndarray, margin: float) -> np.ndarray:
    """Shrink a convex CCW polygon (k, 2) by ``margin`` metres (halfplane clipping).

    Each edge is moved inward by ``margin`` and the polygon is clipped by it
    (Sutherland-Hodgman), so short edges vanish instead of inverting. Returns (m, 2);
    empty when the margin swallows the polygon.
    """
    poly = [tuple(p) for p in vertices]
    k = len(vertices)
    for i in range(k):
        a, b = vertices[i], vertices[(i + 1) % k]
        e = b - a
        length = float(np.hypot(*e))
        if length < 1e-12:
            continue
        nrm = np.array([-e[1], e[0]]) / length  # inward for CCW
        c = float(nrm @ a) + margin

        def keep(p: np.ndarray, nrm: np.ndarray = nrm, c: float = c) -> float:
            return float(nrm @ p) - c

        out: list[tuple[float, float]] = []
        for j in range(len(poly)):
            p, r = np.asarray(poly[j]), np.asarray(poly[(j + 1) % len(poly)])
            fp, fr = keep(p), keep(r)
            if fp >= 0:
                out.append(tuple(p))
            if fp * fr < 0:
                out.append(tuple(p + (r - p) * (fp / (fp - fr))))
        poly = out
        if not poly:
            return np.empty((0, 2))
    return np.array(poly)


def clamp_into_polygon(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Points (n, 2) moved to the nearest point of a convex CCW polygon (k, 2) if outside."""
    E = np.roll(vertices, -1, axis=0) - vertices
    W = points[:, None, :] - vertices[None]
    ee = np.maximum(np.einsum("kj,kj->k", E, E), 1e-18)
    t = np.clip(np.einsum("nkj,kj->nk", W, E) / ee, 0.0, 1.0)
    near = vertices[None] + t[..., None] * E[None]
    d = np.hypot(*(points[:, None, :] - near).transpose(2, 0, 1))
    best = near[np.arange(len(points)), np.argmin(d, axis=1)]
    inside = np.all(E[None, :, 0] * W[..., 1] - E[None, :, 1] * W[..., 0] >= 0, axis=1)
    return np.where(inside[:, None], points, best)


# --------------------------------------------------------------------------- phases


def phases_from_contacts(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Support phase from per-frame foot contacts (contract C1).

    Parameters
    ----------
    left, right : ndarray of bool, shape (n,)
        The foot bears load.

    Returns
    -------
    phase : ndarray of int8, shape (n,)
        LEFT where only the left foot is down, RIGHT where only the right, else DOUBLE.
    flight : ndarray of bool, shape (n,)
        Neither foot down (planned as double support: NAO cannot jump).
    """
    left, right = np.asarray(left, dtype=bool), np.asarray(right, dtype=bool)
    phase = np.full(len(left), DOUBLE, dtype=np.int8)
    phase[left & ~right] = LEFT
    phase[right & ~left] = RIGHT
    return phase, ~left & ~right


def _run_table(phase: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = len(phase)
    cut = np.flatnonzero((phase[1:] != phase[:-1]) | (groups[1:] != groups[:-1])) + 1
    starts = np.concatenate([[0], cut]).astype(np.int64)
    return starts, np.diff(np.concatenate([starts, [n]]))


def _widen_switches(phase: np.ndarray, t: np.ndarray, groups: np.ndarray, min_gap_s: float) -> None:
    """Widen, in place, the double support between single-support runs on different feet.

    At least ``min_gap_s`` of double support is left between them (the single runs are
    shortened on both sides of a short gap), so the CoM has time to cross from one sole to
    the other with both feet down.
    """
    starts, lengths = _run_table(phase, groups)
    ends = starts + lengths - 1
    for k in range(len(starts) - 1):
        a, b = k, k + 1
        if phase[starts[a]] == DOUBLE:
            continue
        if phase[starts[b]] == DOUBLE and b + 1 < len(starts):
            b += 1
        same_group = groups[ends[a]] == groups[starts[b]]
        sides = phase[starts[a]], phase[starts[b]]
        if not same_group or sides[1] == DOUBLE or sides[0] == sides[1]:
            continue
        t_end, t_start = t[ends[a]], t[starts[b]]
        missing = min_gap_s - (t_start - t_end)
        if missing <= 0:
            continue
        lo, hi = t_end - missing / 2, t_start + missing / 2
        span = slice(starts[a], ends[b] + 1)
        window = (t[span] >= lo) & (t[span] <= hi)
        phase[span][window] = DOUBLE


def planned_phases(
    phase: np.ndarray,
    time_s: np.ndarray,
    groups: np.ndarray,
    min_single_s: float = 0.2,
    min_lead_s: float = 0.5,
    min_switch_s: float = 1.2,
) -> np.ndarray:
    """Make a support-phase sequence plannable (module docstring).

    Parameters
    ----------
    phase : ndarray of int, shape (n,)
        DOUBLE / LEFT / RIGHT per frame (flight already double).
    time_s : ndarray, shape (n,), seconds
    groups : ndarray, shape (n,)
        Recording per row; rows of a recording contiguous and in time order.
    min_single_s : float
        Single-support runs shorter than this become double support.
    min_lead_s : float
        Double support kept at each recording's start and end, seconds.
    min_switch_s : float
        Shortest double support between lifts of different feet (a direct left → right
        switch is widened to it), seconds: two full transfers.

    Returns
    -------
    ndarray of int8, shape (n,)
    """
    out = np.asarray(phase, dtype=np.int8).copy()
    if len(out) == 0:
        return out
    t = np.asarray(time_s, dtype=np.float64)
    g = pd.Series(t).groupby(groups)
    t0, t1 = g.transform("min").to_numpy(), g.transform("max").to_numpy()
    out[(t - t0 < min_lead_s) | (t1 - t < min_lead_s)] = DOUBLE
    _widen_switches(out, t, groups, min_switch_s)
    starts, lengths = _run_table(out, groups)
    ends = starts + lengths - 1
    span = t[ends] - t[starts]
    step = np.divide(span, lengths - 1, out=np.zeros_like(span), where=lengths > 1)
    dur = span + step  # the run's frames times one frame period
    short = (out[starts] != DOUBLE) & (dur < min_single_s)
    out[np.repeat(short, lengths)] = DOUBLE
    return out


# --------------------------------------------------------------------------- CoM plan


class ComPlan(NamedTuple):
    """The planned CoM ground projection, world (stance) frame.

    Attributes
    ----------
    target : ndarray, shape (n, 2), metres
    weight_stance : ndarray, shape (n,)
        Share of the stance-sole centre in the target (1 in single support, 0 where the
        motion's own CoM is used, min-jerk in between).
    double_target : ndarray, shape (n, 2), metres
        The clamped, smoothed motion CoM used in double support.
    """

    target: np.ndarray
    weight_stance: np.ndarray
    double_target: np.ndarray


def _neighbour_runs(phase: np.ndarray, t: np.ndarray, groups: np.ndarray) -> dict[str, np.ndarray]:
    """Return, per frame, the time and side of the neighbouring single-support runs.

    These are the previous run's end (its first double frame after) and the next run's
    start (its first single frame), within the group.
    """
    single = phase != DOUBLE
    prev_single = np.concatenate([[False], single[:-1]]) & (
        np.concatenate([[-1], groups[:-1]]) == groups
    )
    first_after = ~single & prev_single
    first_single = single & ~prev_single
    side_prev = np.concatenate([[DOUBLE], phase[:-1]])
    df = pd.DataFrame({
        "t_end": np.where(first_after, t, np.nan),
        "s_end": np.where(first_after, side_prev, np.nan),
        "t_start": np.where(first_single, t, np.nan),
        "s_start": np.where(first_single, phase, np.nan),
    })  # fmt: skip
    grp = df.groupby(groups)
    prev = grp[["t_end", "s_end"]].ffill()
    nxt = grp[["t_start", "s_start"]].bfill()
    return {
        "t_end": prev["t_end"].to_numpy(), "s_end": prev["s_end"].to_numpy(),
        "t_start": nxt["t_start"].to_numpy(), "s_start": nxt["s_start"].to_numpy(),
    }  # fmt: skip


def transfer_weights(
    phase: np.ndarray, time_s: np.ndarray, groups: np.ndarray, transfer_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Weight and side of the stance-sole centre in the CoM target, per frame.

    Returns
    -------
    weight : ndarray, shape (n,), in [0, 1]
    side : ndarray of int8, shape (n,)
        LEFT / RIGHT whose sole centre the weight refers to (DOUBLE where weight is 0).
    """
    t = np.asarray(time_s, dtype=np.float64)
    nb = _neighbour_runs(phase, t, groups)
    te, se, ts, ss = nb["t_end"], nb["s_end"], nb["t_start"], nb["s_start"]
    has_e, has_s = np.isfinite(te), np.isfinite(ts)
    gap = np.where(has_e & has_s, ts - te, np.inf)
    same = has_e & has_s & (se == ss)
    ramp = np.minimum(transfer_s, np.where(same, np.inf, gap / 2))
    # the first transfer starts no earlier than the recording, the last ends by its end
    g = pd.Series(t).groupby(groups)
    t_first, t_last = g.transform("min").to_numpy(), g.transform("max").to_numpy()
    ramp_s = np.maximum(np.where(has_e, ramp, np.minimum(transfer_s, ts - t_first)), 1e-9)
    ramp_e = np.maximum(np.where(has_s, ramp, np.minimum(transfer_s, t_last - te)), 1e-9)
    w_end = np.where(has_e, 1.0 - min_jerk((t - te) / ramp_e), 0.0)
    w_start = np.where(has_s, min_jerk(1.0 - (ts - t) / ramp_s), 0.0)
    stay = same & (gap < 2 * transfer_s)
    w_end = np.where(stay, 1.0, w_end)
    w_start = np.where(stay, 0.0, w_start)
    single = phase != DOUBLE
    weight = np.where(single, 1.0, np.maximum(w_end, w_start))
    side = np.where(single, phase, np.where(w_end >= w_start, se, ss))
    side = np.where(weight > 0, np.nan_to_num(side, nan=DOUBLE), DOUBLE).astype(np.int8)
    return weight, side


def smooth_in_time(x: np.ndarray, t: np.ndarray, groups: np.ndarray, sigma_s: float) -> np.ndarray:
    """Gaussian smoothing along time within each group (edges: nearest), shape of x."""
    out = np.asarray(x, dtype=np.float64).copy()
    bounds = np.flatnonzero(np.concatenate([[True], groups[1:] != groups[:-1], [True]]))
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if b - a < 2 or sigma_s <= 0:
            continue
        dt = float(np.median(np.diff(t[a:b])))
        if dt > 0:
            out[a:b] = gaussian_filter1d(out[a:b], sigma_s / dt, axis=0, mode="nearest")
    return out


def plan_com(
    motion_com: np.ndarray,
    phase: np.ndarray,
    time_s: np.ndarray,
    groups: np.ndarray,
    stance: Stance,
    *,
    transfer_s: float = 0.6,
    com_margin_m: float = 0.02,
    smooth_s: float = 0.1,
) -> ComPlan:
    """Plan the CoM ground projection of every frame (module docstring).

    Parameters
    ----------
    motion_com : ndarray, shape (n, 2), metres
        The motion's own CoM ground projection in the world frame.
    phase : ndarray of int, shape (n,)
        Planned phases (:func:`planned_phases`).
    time_s : ndarray, shape (n,), seconds
    groups : ndarray, shape (n,)
        Recording per row (contiguous, time order).
    stance : Stance
    transfer_s : float
        Duration of a weight transfer, seconds.
    com_margin_m : float
        Safe margin inside the double-support hull, metres.
    smooth_s : float
        Gaussian smoothing (standard deviation, seconds) of the motion's CoM.
    """
    t = np.asarray(time_s, dtype=np.float64)
    inner = inset_polygon(stance.hull, com_margin_m)
    if len(inner) < 3:
        inner = stance.hull
    # smooth, clamp, smooth again: a Gaussian average of points inside the convex polygon
    # stays inside it, and the second pass removes the clamp's corners (ZMP spikes)
    smoothed = clamp_into_polygon(smooth_in_time(motion_com, t, groups, smooth_s), inner)
    dbl = smooth_in_time(smoothed, t, groups, smooth_s)
    weight, side = transfer_weights(phase, t, groups, transfer_s)
    centre = stance.sole_centre[side]
    target = (1.0 - weight)[:, None] * dbl + weight[:, None] * centre
    return ComPlan(target, weight, dbl)
