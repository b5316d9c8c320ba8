"""Vector-set imitation similarity: WBF and LLF (reference/mapping.md §4, [R]).

* Link set (9 links): Head (Neck→Head), L/R UpperArm, L/R Forearm, L/R Thigh, L/R Shank.
  Human links are unit vectors in the body frames (arms/head in T, legs in P); robot
  links come from NAO direction-only forward kinematics of the angles, torso frame.
* **WBF** = Σ w_i (1 − Δ_i/π) / Σ w_i with Δ_i = ∠(v_i^human, v_i^robot); range [0, 1].
* **LLF_i** = 1 − |β_i^human − β_i^robot| / π with β_i = ∠(v_i, v_parent(i)); parents:
  UpperArm → torso −z, Forearm → UpperArm, Thigh → pelvis −z, Shank → Thigh,
  Head → torso +z. LLF = mean_i LLF_i.

These definitions are the project's, not the paper's (whose formulas are not
recoverable); numbers are not comparable with the paper's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from pipeline.joints import NAO_JOINTS
from pipeline.preprocess.frames import link_vectors, stack_links
from pipeline.preprocess.nao_directions import (
    forearm_direction,
    head_up_direction,
    shank_direction,
    thigh_direction,
    upper_arm_direction,
)

#: The 9 links, in the order of the link axis of every array here.
SIMILARITY_LINKS: tuple[str, ...] = (
    "head", "upper_arm_L", "forearm_L", "upper_arm_R", "forearm_R",
    "thigh_L", "shank_L", "thigh_R", "shank_R",
)  # fmt: skip

_UP = np.array([0.0, 0.0, 1.0])
_DOWN = -_UP
#: Parent of each link for LLF: another link's name, or a fixed body-frame axis.
LLF_PARENTS: dict[str, str | np.ndarray] = {
    "head": _UP,
    "upper_arm_L": _DOWN,
    "forearm_L": "upper_arm_L",
    "upper_arm_R": _DOWN,
    "forearm_R": "upper_arm_R",
    "thigh_L": _DOWN,
    "shank_L": "thigh_L",
    "thigh_R": _DOWN,
    "shank_R": "thigh_R",
}


def _angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between vectors along the last axis, radians in [0, π] (robust atan2 form)."""
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(cross, np.sum(a * b, axis=-1))


def human_link_vectors(
    positions: np.ndarray, valid: np.ndarray | None = None, pelvis_up: str = "auto"
) -> np.ndarray:
    """Human link unit vectors of the 9 similarity links.

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres, Kinect camera space
    valid : array-like, shape (n, 25), bool, optional
    pelvis_up : {"auto", "SpineMid", "SpineShoulder"}
        Pelvis frame up axis, as in the mapping ("auto": "SpineShoulder" for Kinect v1
        input, detected by Neck ≡ SpineShoulder).

    Returns
    -------
    ndarray, shape (n, 9, 3)
        In ``SIMILARITY_LINKS`` order; arms and head in T, legs in P; NaN where invalid.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        links = link_vectors(positions, valid, SIMILARITY_LINKS, pelvis_up)
    return stack_links(links, SIMILARITY_LINKS)


def robot_link_vectors(angles_df: pd.DataFrame) -> np.ndarray:
    """Robot link unit vectors from joint angles alone (NAO direction-only FK, §1.2).

    Parameters
    ----------
    angles_df : pandas.DataFrame, shape (n, ≥ 24)
        Columns include the ``NAO_JOINTS`` used by the links (radians); commanded or
        measured angles.

    Returns
    -------
    ndarray, shape (n, 9, 3)
        Unit vectors in the NAO torso frame, ``SIMILARITY_LINKS`` order.
    """
    a = {j: angles_df[j].to_numpy(dtype=np.float64) for j in NAO_JOINTS if j in angles_df}
    out = [head_up_direction(a["HeadYaw"], a["HeadPitch"])]
    for s in ("L", "R"):
        sp, sr = a[f"{s}ShoulderPitch"], a[f"{s}ShoulderRoll"]
        out.append(upper_arm_direction(sp, sr))
        out.append(forearm_direction(sp, sr, a[f"{s}ElbowYaw"], a[f"{s}ElbowRoll"]))
    for s in ("L", "R"):
        g, hr, hp = a[f"{s}HipYawPitch"], a[f"{s}HipRoll"], a[f"{s}HipPitch"]
        out.append(thigh_direction(s, g, hr, hp))
        out.append(shank_direction(s, g, hr, hp, a[f"{s}KneePitch"]))
    return np.stack(out, axis=1)


def link_angle_errors(human: np.ndarray, robot: np.ndarray) -> np.ndarray:
    """Δ_i = ∠(v_i^human, v_i^robot), shape (n, 9), radians."""
    return _angle_between(np.asarray(human, float), np.asarray(robot, float))


def inter_link_angles(links: np.ndarray) -> np.ndarray:
    """β_i = ∠(v_i, v_parent(i)) of mapping.md §4, shape (n, 9), radians.

    Parameters
    ----------
    links : ndarray, shape (n, 9, 3)
        Link vectors in ``SIMILARITY_LINKS`` order.
    """
    index = {k: i for i, k in enumerate(SIMILARITY_LINKS)}
    parents = np.empty_like(links)
    for i, name in enumerate(SIMILARITY_LINKS):
        parent = LLF_PARENTS[name]
        parents[:, i] = links[:, index[parent]] if isinstance(parent, str) else parent
    return _angle_between(links, parents)


def wbf_score(
    human: np.ndarray, robot: np.ndarray, weights: Sequence[float] | None = None
) -> np.ndarray:
    """Whole-Body-Focused score per frame.

    Parameters
    ----------
    human, robot : ndarray, shape (n, 9, 3)
        Link vectors (``SIMILARITY_LINKS`` order), each in its body frame.
    weights : sequence of 9 floats, optional
        Link weights w_i (default 1, e.g. link lengths as an option).

    Returns
    -------
    ndarray, shape (n,), in [0, 1] (NaN where a link is NaN)
    """
    w = np.ones(len(SIMILARITY_LINKS)) if weights is None else np.asarray(weights, dtype=float)
    delta = link_angle_errors(human, robot)
    return (1.0 - delta / np.pi) @ w / w.sum()


def llf_link_scores(human: np.ndarray, robot: np.ndarray) -> np.ndarray:
    """LLF_i = 1 − |β_i^human − β_i^robot| / π per frame and link, shape (n, 9)."""
    return 1.0 - np.abs(inter_link_angles(human) - inter_link_angles(robot)) / np.pi


def mean_abs_angle_error(
    angles_a: pd.DataFrame, angles_b: pd.DataFrame, joints: Sequence[str] | None = None
) -> pd.Series:
    """Mean absolute joint-angle error per joint (the plain baseline of §4).

    Parameters
    ----------
    angles_a, angles_b : pandas.DataFrame, shape (n, ...)
        Angles in radians, rows aligned frame by frame.
    joints : sequence of str, optional
        Joints to compare (default: the ``NAO_JOINTS`` present in both).

    Returns
    -------
    pandas.Series
        Joint → mean |a − b|, radians (NaN frames ignored).
    """
    joints = (
        list(joints)
        if joints is not None
        else [j for j in NAO_JOINTS if j in angles_a and j in angles_b]
    )
    diff = np.abs(angles_a[joints].to_numpy(float) - angles_b[joints].to_numpy(float))
    return pd.Series(_nanmean(diff, axis=0), index=joints, name="mean_abs_error_rad")


def _nanmean(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """Mean over finite values (NaN where there is none), without warnings."""
    finite = np.isfinite(x)
    count = finite.sum(axis=axis)
    total = np.where(finite, x, 0.0).sum(axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / count, np.nan)


def _mean_sd(x: np.ndarray) -> tuple[float, float]:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan")
    return float(x.mean()), float(x.std(ddof=1)) if x.size > 1 else 0.0


def imitation_scores(
    positions: np.ndarray,
    angles_df: pd.DataFrame,
    valid: np.ndarray | None = None,
    reference_angles: pd.DataFrame | None = None,
    weights: Sequence[float] | None = None,
    pelvis_up: str = "auto",
) -> dict:
    """Score robot angles against the human skeleton they imitate.

    Parameters
    ----------
    positions : array-like, shape (n, 25, 3), metres, Kinect camera space
        The human motion (e.g. ``Resampled.positions``).
    angles_df : pandas.DataFrame, n rows
        Robot angles (mapped, smoothed, clamped or balanced), radians, ``NAO_JOINTS``.
    valid : array-like, shape (n, 25), bool, optional
        Joint validity of ``positions``.
    reference_angles : pandas.DataFrame, optional
        Angles to compare ``angles_df`` with joint by joint (e.g. the mapped angles
        before balancing): adds the mean absolute joint-angle error.
    weights : sequence of 9 floats, optional
        WBF link weights.
    pelvis_up : {"auto", "SpineMid", "SpineShoulder"}
        Pelvis frame up axis, as used for the mapping; "auto" (default) detects a
        Kinect v1 source (Neck ≡ SpineShoulder) and then uses "SpineShoulder".

    Returns
    -------
    dict
        ``wbf`` (n,), ``llf`` (n,), ``llf_links`` DataFrame (n, 9), ``link_errors_rad``
        DataFrame (n, 9) of Δ_i; ``wbf_mean``, ``wbf_sd``, ``llf_mean``, ``llf_sd``;
        ``llf_link_mean`` (link → mean LLF_i); with ``reference_angles`` also
        ``angle_mae_rad`` (joint → mean |error|) and ``angle_mae_mean_rad``.
    """
    positions = np.asarray(positions, dtype=np.float64)
    if len(angles_df) != positions.shape[0]:
        raise ValueError(f"{positions.shape[0]} skeleton frames but {len(angles_df)} angle rows")
    human = human_link_vectors(positions, valid, pelvis_up)
    robot = robot_link_vectors(angles_df)
    wbf = wbf_score(human, robot, weights)
    llf_links = llf_link_scores(human, robot)
    llf = llf_links.mean(axis=1)
    cols = list(SIMILARITY_LINKS)
    out: dict = {
        "wbf": wbf,
        "llf": llf,
        "llf_links": pd.DataFrame(llf_links, columns=cols),
        "link_errors_rad": pd.DataFrame(link_angle_errors(human, robot), columns=cols),
    }
    out["wbf_mean"], out["wbf_sd"] = _mean_sd(wbf)
    out["llf_mean"], out["llf_sd"] = _mean_sd(llf)
    link_means = _nanmean(llf_links, axis=0)
    out["llf_link_mean"] = dict(zip(cols, map(float, link_means), strict=True))
    if reference_angles is not None:
        mae = mean_abs_angle_error(reference_angles, angles_df)
        out["angle_mae_rad"] = mae.to_dict()
        out["angle_mae_mean_rad"] = float(_nanmean(mae.to_numpy()))
    return out
