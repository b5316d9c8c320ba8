"""Feet, support phase, support polygon and stability margin, vectorised over frames.

Quasi-static model: the stance sole lies flat on level ground, so the stance sole frame
is the world frame (z up) and the CoM's ground projection is the (x, y) of the CoM in
that frame. In double support the reference frame is the LEFT sole and the support
polygon is the convex hull of both sole outlines projected onto its ground plane.

Support phase codes: :data:`DOUBLE` (0), :data:`LEFT` (1, standing on the left foot),
:data:`RIGHT` (2). Two rules (``reference/nao.md``, the paper §3.2.2):

* hip roll (Algorithm 2, lines 8-13): ``balanceLeg = LHipRoll − (−RHipRoll)``;
  ``< −threshold`` → the left leg balances, ``> +threshold`` → the right leg balances;
* foot heights: a foot whose sole outline is everywhere more than ``lift_threshold_m``
  above the other sole's plane is lifted; the other foot is the stance foot.

:func:`support_phase` combines them (``rule="both"``): the geometric foot-height rule
wins when it finds a lifted foot; otherwise the paper's hip-roll rule decides.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np

from pipeline.robot.angles import AnglesLike, J, joint_matrix
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, robot_model


class Phase(IntEnum):
    """Support phase codes: both feet down, standing on the left foot, on the right foot."""

    DOUBLE = 0
    LEFT = 1
    RIGHT = 2


DOUBLE, LEFT, RIGHT = Phase.DOUBLE, Phase.LEFT, Phase.RIGHT
#: Phase code → name used in reports.
PHASE_NAMES: tuple[str, str, str] = ("double", "left", "right")

#: Sole outline relative to the ankle's projection on the sole, metres, x forward and
#: y OUTWARD (``reference/nao.md``: toe +110…+114 mm, heel −48…−50 mm, inner edge 38 mm,
#: outer edge 48…50 mm). Counter-clockwise for the left foot (outward = +y).
SOLE_OUTLINE_OUTWARD_M: np.ndarray = np.array([
    [-0.048, -0.038],
    [0.110, -0.038],
    [0.114, -0.015],
    [0.114, 0.020],
    [0.110, 0.048],
    [0.070, 0.050],
    [-0.030, 0.050],
    [-0.048, 0.048],
    [-0.050, 0.020],
    [-0.050, -0.015],
])  # fmt: skip
SOLE_OUTLINE_OUTWARD_M.setflags(write=False)


def sole_outline(foot: str) -> np.ndarray:
    """Sole polygon in its own sole frame, shape (10, 2), metres, counter-clockwise.

    Parameters
    ----------
    foot : {"left", "right"}
        The right sole mirrors the left (outward is −y for the right foot).
    """
    if foot == "left":
        return SOLE_OUTLINE_OUTWARD_M.copy()
    if foot == "right":
        return (SOLE_OUTLINE_OUTWARD_M * [1.0, -1.0])[::-1].copy()
    raise ValueError(f"foot must be 'left' or 'right', got {foot!r}")


def _outline3(foot: str) -> np.ndarray:
    pts = sole_outline(foot)
    return np.column_stack([pts, np.zeros(len(pts))])


def relative_transform(T_ref: np.ndarray, T: np.ndarray) -> np.ndarray:
    """``T_ref⁻¹ · T`` for rigid transforms, shapes (n, 4, 4) → (n, 4, 4)."""
    Rt = np.swapaxes(T_ref[:, :3, :3], 1, 2)
    out = np.zeros_like(T)
    out[:, :3, :3] = Rt @ T[:, :3, :3]
    out[:, :3, 3] = np.einsum("nij,nj->ni", Rt, T[:, :3, 3] - T_ref[:, :3, 3])
    out[:, 3, 3] = 1.0
    return out


def points_in_frame(T_ref: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (n, 3) or (n, m, 3) given in the torso frame, expressed in frames T_ref (n, 4, 4)."""
    d = points - (T_ref[:, None, :3, 3] if points.ndim == 3 else T_ref[:, :3, 3])
    if points.ndim == 3:
        return np.einsum("nji,nmj->nmi", T_ref[:, :3, :3], d)
    return np.einsum("nji,nj->ni", T_ref[:, :3, :3], d)


# --------------------------------------------------------------------------- phases


def support_phase_from_hip_roll(q: np.ndarray, threshold_rad: float) -> np.ndarray:
    """Apply the paper's balance-leg rule (Algorithm 2, lines 8-13) per frame.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    threshold_rad : float
        ``threshValue`` (the paper: 2°).

    Returns
    -------
    ndarray of int8, shape (n,)
        ``LEFT`` where ``LHipRoll + RHipRoll < −threshold`` (the right leg moves sideways,
        the left balances), ``RIGHT`` where it is ``> +threshold``, else ``DOUBLE``.
    """
    balance_leg = q[:, J["LHipRoll"]] - (-q[:, J["RHipRoll"]])
    phase = np.full(len(q), DOUBLE, dtype=np.int8)
    phase[balance_leg < -threshold_rad] = LEFT
    phase[balance_leg > threshold_rad] = RIGHT
    return phase


def foot_lift_heights(soles: np.ndarray) -> np.ndarray:
    """How far each sole is above the other sole's plane, shape (n, 2), metres.

    Column 0: the lowest point of the LEFT sole outline measured along the right sole's z;
    column 1: the lowest point of the RIGHT sole outline along the left sole's z.

    Parameters
    ----------
    soles : ndarray, shape (n, 2, 4, 4)
        Sole frames in the torso frame (:func:`~pipeline.robot.kinematics.sole_transforms`).
    """
    T_l, T_r = soles[:, 0], soles[:, 1]
    out = np.empty((len(soles), 2))
    for col, (T_ref, T_other, foot) in enumerate(((T_r, T_l, "left"), (T_l, T_r, "right"))):
        rel = relative_transform(T_ref, T_other)
        z = np.einsum("nj,mj->nm", rel[:, 2, :3], _outline3(foot)) + rel[:, 2, 3][:, None]
        out[:, col] = z.min(axis=1)
    return out


def support_phase_from_feet(soles: np.ndarray, lift_threshold_m: float) -> np.ndarray:
    """Support phase from foot heights: a foot more than ``lift_threshold_m`` up is lifted.

    Parameters
    ----------
    soles : ndarray, shape (n, 2, 4, 4)
    lift_threshold_m : float, metres

    Returns
    -------
    ndarray of int8, shape (n,)
        ``LEFT`` when the right foot is lifted, ``RIGHT`` when the left foot is, else
        ``DOUBLE``. If both exceed the threshold (tilted feet) the higher one is lifted.
    """
    h = foot_lift_heights(soles)
    phase = np.full(len(soles), DOUBLE, dtype=np.int8)
    left_up = (h[:, 0] > lift_threshold_m) & (h[:, 0] >= h[:, 1])
    right_up = (h[:, 1] > lift_threshold_m) & ~left_up
    phase[right_up] = LEFT
    phase[left_up] = RIGHT
    return phase


def combine_phases(hip_roll: np.ndarray, feet: np.ndarray, rule: str = "both") -> np.ndarray:
    """Combine the two support-phase rules.

    Parameters
    ----------
    hip_roll, feet : ndarray of int8, shape (n,)
    rule : {"both", "hip_roll", "feet"}
        ``"both"``: the foot-height phase where it found a lifted foot, else the
        hip-roll phase.
    """
    if rule == "hip_roll":
        return hip_roll.copy()
    if rule == "feet":
        return feet.copy()
    if rule != "both":
        raise ValueError(f"rule must be 'both', 'hip_roll' or 'feet', got {rule!r}")
    return np.where(feet != DOUBLE, feet, hip_roll).astype(np.int8)


def _runs(values: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start index and length of the runs of equal ``values`` within equal ``groups``."""
    n = len(values)
    cut = np.flatnonzero((values[1:] != values[:-1]) | (groups[1:] != groups[:-1])) + 1
    starts = np.concatenate([[0], cut])
    return starts, np.diff(np.concatenate([starts, [n]]))


def debounce_phases(
    phase: np.ndarray, feet: np.ndarray, groups: np.ndarray, min_frames: int
) -> np.ndarray:
    """Remove support-phase flicker shorter than ``min_frames`` frames (1 = off).

    Two safe rules, applied within each group (recording) in row order:

    1. a single-support run shorter than ``min_frames`` that the foot-height rule does not
       confirm anywhere (the hip-roll rule alone flagged it) becomes double support;
    2. a double-support run shorter than ``min_frames`` between two single-support runs
       on the same foot becomes single support on that foot (balancing over one sole also
       keeps the CoM inside the double-support hull).

    Parameters
    ----------
    phase, feet : ndarray of int, shape (n,)
        Combined phase and the foot-height rule's phase.
    groups : ndarray, shape (n,)
        Recording of each row; runs never cross a group boundary.
    min_frames : int

    Returns
    -------
    ndarray of int8, shape (n,)
    """
    out = phase.astype(np.int8).copy()
    if min_frames <= 1 or len(out) == 0:
        return out
    starts, lengths = _runs(out, groups)
    confirmed = np.add.reduceat((feet != DOUBLE).astype(np.int64), starts) > 0
    drop = (out[starts] != DOUBLE) & (lengths < min_frames) & ~confirmed
    out[np.repeat(drop, lengths)] = DOUBLE
    starts, lengths = _runs(out, groups)
    val, grp = out[starts], groups[starts]
    inner = np.zeros(len(starts), dtype=bool)
    inner[1:-1] = (
        (val[1:-1] == DOUBLE) & (lengths[1:-1] < min_frames)
        & (val[:-2] == val[2:]) & (val[:-2] != DOUBLE)
        & (grp[:-2] == grp[1:-1]) & (grp[2:] == grp[1:-1])
    )  # fmt: skip
    fill = np.repeat(np.where(inner, np.roll(val, 1), -1), lengths)
    return np.where(fill >= 0, fill, out).astype(np.int8)


def support_phase(
    angles: AnglesLike,
    threshold_deg: float = 2.0,
    lift_threshold_m: float = 0.01,
    rule: str = "both",
    model: RobotModel | None = None,
) -> np.ndarray:
    """Support phase per frame (``DOUBLE``, ``LEFT``, ``RIGHT``), shape (n,) int8.

    Parameters
    ----------
    angles : DataFrame, mapping or array of NAO joint angles, radians
    threshold_deg : float
        The paper's hip-roll threshold, degrees.
    lift_threshold_m : float
        Foot-height threshold, metres.
    rule : {"both", "hip_roll", "feet"}
        See :func:`combine_phases`.
    model : RobotModel, optional
    """
    model = model or robot_model()
    q = joint_matrix(angles)
    soles = sole_transforms_matrix(q, model)
    return combine_phases(
        support_phase_from_hip_roll(q, np.radians(threshold_deg)),
        support_phase_from_feet(soles, lift_threshold_m),
        rule,
    )


# --------------------------------------------------------------------------- polygons


def _pseudo_angle(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return a cheap, strictly increasing stand-in for ``atan2(y, x) mod 2π``, in [0, 4)."""
    ax, ay = np.abs(x), np.abs(y)
    r = np.divide(y, ax + ay, out=np.zeros_like(x), where=(ax + ay) > 0)
    p = np.where(x >= 0, r, 2.0 - r)
    return np.where(p < 0, p + 4.0, p)


def convex_hull_batch(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hulls of many small point sets at once (gift wrapping, vectorised).

    Parameters
    ----------
    points : ndarray, shape (n, m, 2)

    Returns
    -------
    vertices : ndarray, shape (n, m, 2)
        Hull vertices counter-clockwise, padded by repeating the first vertex (padding
        adds zero-length edges, harmless to :func:`signed_distance_to_polygon`).
    count : ndarray of int, shape (n,)
        Number of hull vertices.
    """
    n, m, _ = points.shape
    start = np.argmin(points[:, :, 0] + 1e-9 * points[:, :, 1], axis=1)
    idx = np.repeat(start[:, None], m, axis=1)
    count = np.ones(n, dtype=np.intp)
    active = np.arange(n)  # frames whose hull is still open
    cur = start.copy()
    direction = np.tile([0.0, -1.0], (n, 1))  # leftmost point: the hull goes down first
    for k in range(1, m):
        pts = points[active]
        v = pts - pts[np.arange(len(active)), cur[active]][:, None, :]
        dx, dy = direction[active, 0:1], direction[active, 1:2]
        dot = dx * v[..., 0] + dy * v[..., 1]
        cross = dx * v[..., 1] - dy * v[..., 0]
        dist = np.abs(v[..., 0]) + np.abs(v[..., 1])
        ang = _pseudo_angle(dot, cross)
        ang = np.where(ang > 4.0 - 1e-12, 0.0, ang)
        key = np.where(dist > 1e-12, ang - 1e-9 * dist, np.inf)  # farthest of collinear
        nxt = np.argmin(key, axis=1)
        closed = nxt == start[active]
        grow = active[~closed]
        if grow.size == 0:
            break
        nxt = nxt[~closed]
        idx[grow, k] = nxt
        count[grow] += 1
        step = points[grow, nxt] - points[grow, cur[grow]]
        direction[grow] = step / np.hypot(step[:, 0], step[:, 1])[:, None]
        cur[grow] = nxt
        active = grow
    return np.take_along_axis(points, idx[:, :, None], axis=1), count


def signed_distance_to_polygon(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Signed distance of points to convex polygons, positive inside, metres.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
    vertices : ndarray, shape (n, k, 2) or (k, 2)
        Convex polygons, counter-clockwise (repeated vertices allowed).

    Returns
    -------
    ndarray, shape (n,)
        The Euclidean distance to the polygon's boundary, positive when the point is
        inside (or on the boundary), negative outside.
    """
    V = np.broadcast_to(vertices, (len(points),) + vertices.shape[-2:])
    E = np.roll(V, -1, axis=1) - V
    W = points[:, None, :] - V
    ee = np.einsum("nkj,nkj->nk", E, E)
    t = np.clip(np.einsum("nkj,nkj->nk", W, E) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    d = np.hypot(W[..., 0] - t * E[..., 0], W[..., 1] - t * E[..., 1]).min(axis=1)
    cross = E[..., 0] * W[..., 1] - E[..., 1] * W[..., 0]
    inside = np.all((cross >= 0) | (ee == 0), axis=1)
    return np.where(inside, d, -d)


def polygon_centroid(vertices: np.ndarray) -> np.ndarray:
    """Area centroids of polygons (n, k, 2) (counter-clockwise), shape (n, 2)."""
    x, y = vertices[..., 0], vertices[..., 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cr = x * yn - xn * y
    area = cr.sum(axis=1) / 2
    safe = np.where(np.abs(area) > 1e-12, area, 1.0)
    cx = ((x + xn) * cr).sum(axis=1) / (6 * safe)
    cy = ((y + yn) * cr).sum(axis=1) / (6 * safe)
    return np.column_stack([cx, cy])


def reference_soles(soles: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Return the reference sole frame per frame: the stance sole; the left one in double support.

    Parameters
    ----------
    soles : ndarray, shape (n, 2, 4, 4)
    phase : ndarray of int, shape (n,)

    Returns
    -------
    ndarray, shape (n, 4, 4)
    """
    return np.where((phase == RIGHT)[:, None, None], soles[:, 1], soles[:, 0])


def support_polygons(soles: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Support polygon of every frame in its reference sole frame, shape (n, 20, 2), metres.

    Single support: the stance sole outline (padded). Double support: the convex hull
    of both sole outlines, the right one projected onto the left sole's ground plane.
    Counter-clockwise, padded by repeating a vertex.
    """
    n = len(soles)
    out = np.empty((n, 20, 2))
    left, right = sole_outline("left"), sole_outline("right")
    out[phase == LEFT] = np.concatenate([left, np.repeat(left[:1], 10, axis=0)])
    out[phase == RIGHT] = np.concatenate([right, np.repeat(right[:1], 10, axis=0)])
    dbl = phase == DOUBLE
    if dbl.any():
        rel = relative_transform(soles[dbl, 0], soles[dbl, 1])
        r_in_l = np.einsum("nij,mj->nmi", rel[:, :2, :3], _outline3("right")) + rel[:, None, :2, 3]
        pts = np.concatenate([np.broadcast_to(left, r_in_l.shape), r_in_l], axis=1)
        out[dbl], _ = convex_hull_batch(pts)
    return out


def com_and_soles(q: np.ndarray, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Whole-body CoM (n, 3) and sole frames (n, 2, 4, 4) in the torso frame, metres."""
    return com_matrix(q, model), sole_transforms_matrix(q, model)


class SupportState(NamedTuple):
    """CoM, ground projection, support polygon and margin of angle frames.

    Attributes
    ----------
    com : ndarray, shape (n, 3)
        Whole-body CoM, torso frame, metres.
    soles : ndarray, shape (n, 2, 4, 4)
    com_ref : ndarray, shape (n, 3)
        CoM in the reference sole frame.
    polygon : ndarray, shape (n, 20, 2)
    centroid : ndarray, shape (n, 2)
    margin : ndarray, shape (n,)
        Metres, positive inside.
    """

    com: np.ndarray
    soles: np.ndarray
    com_ref: np.ndarray
    polygon: np.ndarray
    centroid: np.ndarray
    margin: np.ndarray


def support_state(q: np.ndarray, phase: np.ndarray, model: RobotModel) -> SupportState:
    """CoM, its ground projection, the support polygon and the margin for an angle matrix.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    phase : ndarray of int, shape (n,)
    model : RobotModel

    Returns
    -------
    SupportState
    """
    com, soles = com_and_soles(q, model)
    ref = reference_soles(soles, phase)
    com_ref = points_in_frame(ref, com)
    poly = support_polygons(soles, phase)
    return SupportState(
        com=com, soles=soles, com_ref=com_ref, polygon=poly, centroid=polygon_centroid(poly),
        margin=signed_distance_to_polygon(com_ref[:, :2], poly),
    )


def stability_margin(
    angles: AnglesLike,
    phase: np.ndarray | None = None,
    model: RobotModel | None = None,
    threshold_deg: float = 2.0,
    lift_threshold_m: float = 0.01,
) -> np.ndarray:
    """Signed distance of the CoM's ground projection to the support polygon's edge.

    Parameters
    ----------
    angles : DataFrame, mapping or array of NAO joint angles, radians
    phase : ndarray of int, shape (n,), optional
        Support phase per frame; default :func:`support_phase` with the given thresholds.
    model : RobotModel, optional

    Returns
    -------
    ndarray, shape (n,), metres
        Positive inside the polygon, negative outside.
    """
    model = model or robot_model()
    q = joint_matrix(angles)
    if phase is None:
        phase = support_phase(q, threshold_deg, lift_threshold_m, model=model)
    return support_state(q, np.asarray(phase), model).margin
