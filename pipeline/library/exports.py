"""Exports of a library trajectory for NAOqi, Webots, ROS and Parquet.

A *library trajectory* is a DataFrame with ``time_s`` (seconds from the start of the
export, ≥ 0, strictly increasing, float64) and the 24 :data:`~pipeline.joints.NAO_JOINTS`
(radians, float32), as built by :func:`library_trajectory` from the retimed trajectory of
:func:`pipeline.library.retime.playable_trajectory`, whose first row is StandInit at
t = 0. L/RHipYawPitch are one motor on the robot, so the library sets
``RHipYawPitch = LHipYawPitch``. Every file is written with the trajectory's times
(measured from its first row, which is t = 0 for a retimed trajectory); no lead-in is
added by default (the retimed trajectory holds it; ``lead_in_s`` is an optional offset).

Formats (docs/LIBRARY.md):

* **NAOqi** ``naoqi.json``: the arguments of ``ALMotion.angleInterpolation(names,
  angleLists, timeLists, isAbsolute)``; 23 joints (``RHipYawPitch`` omitted: NAOqi drives
  the shared motor through ``LHipYawPitch``); keyframe times = ``time_s`` (+ an optional
  extra ``lead_in_s``, default 0); NAOqi requires times > 0, so a keyframe at t = 0 (the
  StandInit row: the robot is put in StandInit first, ``goToPosture("StandInit")``) is
  left out; times rounded to 1 µs, angles to 1e-7 rad.
* **Webots** ``<motion>.motion``: ``#WEBOTS_MOTION,V1.0,<joints>`` then
  ``MM:SS:mmm,PoseN,<radians>`` rows at ``time_s`` (``00:00:000`` = StandInit); all 24 joints (Webots' NAO has a
  separate device per HipYawPitch); angles with 7 decimals. Webots stores times in whole
  milliseconds and rejects a non-increasing sequence, so frames whose time rounds to the
  same millisecond as an earlier kept frame are dropped (the first one is kept); every
  line is shorter than Webots' 4,096-byte line buffer.
* **ROS** ``ros_trajectory.json``: the fields of ``trajectory_msgs/JointTrajectory``
  (ROS 1 naming: ``time_from_start`` = ``{"secs", "nsecs"}``), 24 joints, times =
  ``time_s`` (+ the optional ``lead_in_s``), the t = 0 point included.
* **Parquet** ``trajectory.parquet``: the library trajectory itself.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from pipeline import layout
from pipeline.atomic import write_json_atomic, write_text_atomic, write_with_atomic
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS

#: Joints sent to NAOqi (one HipYawPitch motor, driven as LHipYawPitch).
NAOQI_JOINTS: tuple[str, ...] = tuple(j for j in NAO_JOINTS if j != "RHipYawPitch")
#: Webots' motion reader uses a 4,096-byte fgets buffer: a line plus its newline and the
#: terminating NUL must fit, so a line holds at most 4,094 characters.
WEBOTS_MAX_LINE_CHARS = 4094
WEBOTS_HEADER = "#WEBOTS_MOTION,V1.0"
#: Decimal places of angles in the text exports (precision 5e-8 rad).
ANGLE_DECIMALS = 7
#: Extra NAOqi / ROS time offset, seconds: 0, the retimed trajectory starts with its own
#: lead-in from StandInit.
DEFAULT_LEAD_IN_S = 0.0

FILE_NAMES = {
    "parquet": layout.TRAJECTORY_FILE,
    "naoqi": layout.NAOQI_FILE,
    "ros": layout.ROS_TRAJECTORY_FILE,
}


def motion_slug(motion: str) -> str:
    """Return a file-system-safe folder / file stem for a motion name.

    Runs of other characters than letters, digits, ``_``, ``.`` and ``-`` become ``_``
    (``"Jumping Jack"`` → ``"Jumping_Jack"``); leading / trailing ``.`` and ``_`` are
    stripped; an empty result is ``"motion"``.

    Parameters
    ----------
    motion : str
        The motion name.

    Returns
    -------
    str
    """
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(motion)).strip("._")
    return slug or "motion"


def library_trajectory(angles: pd.DataFrame, time_s: np.ndarray | None = None) -> pd.DataFrame:
    """Return the playable trajectory of an entry: ``time_s`` + all NAO joints.

    Parameters
    ----------
    angles : DataFrame, n frames
        Balanced angles with every column of :data:`NAO_JOINTS`, radians; its ``time_s``
        column is used unless ``time_s`` is given.
    time_s : array-like, shape (n,), seconds, optional
        Frame times (strictly increasing).

    Returns
    -------
    DataFrame
        ``time_s`` (float64) then :data:`NAO_JOINTS` (float32) in that order, index 0..n-1,
        with ``RHipYawPitch`` set to ``LHipYawPitch`` (one motor).

    Raises
    ------
    DataContractError
        Missing joints or times, NaN/inf values, fewer than one frame, or times that are
        not strictly increasing.
    """
    missing = [j for j in NAO_JOINTS if j not in angles.columns]
    if missing:
        raise DataContractError(f"trajectory lacks joint column(s) {missing}")
    if time_s is None:
        if "time_s" not in angles.columns:
            raise DataContractError("trajectory has no time_s column and no times were given")
        time_s = angles["time_s"].to_numpy()
    t = np.asarray(time_s, dtype=np.float64)
    values = angles[list(NAO_JOINTS)].to_numpy(dtype=np.float64)
    if t.shape != (len(angles),) or len(angles) < 1:
        raise DataContractError(
            f"need one time per frame (≥ 1 frame), got {t.shape} for {len(angles)}"
        )
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(values))):
        raise DataContractError("trajectory holds NaN or infinite times / angles")
    if np.any(np.diff(t) <= 0):
        raise DataContractError("trajectory times are not strictly increasing")
    out = pd.DataFrame(values.astype(np.float32), columns=list(NAO_JOINTS))
    out["RHipYawPitch"] = out["LHipYawPitch"]
    out.insert(0, "time_s", t)
    return out


def _check_trajectory(traj: pd.DataFrame) -> tuple[np.ndarray, pd.DataFrame]:
    """Return the times from the first row (seconds, strictly increasing) and the frame.

    A retimed trajectory already starts at 0 (StandInit).
    """
    if "time_s" not in traj.columns:
        raise DataContractError("library trajectory lacks time_s")
    t = traj["time_s"].to_numpy(dtype=np.float64)
    if t.size < 1 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise DataContractError("library trajectory times must be finite and strictly increasing")
    return t - t[0], traj.reset_index(drop=True)


def _first_of_each_tick(ticks: np.ndarray) -> np.ndarray:
    """Mask keeping the first frame of every run of equal (non-decreasing) integer ticks."""
    return np.concatenate([[True], np.diff(ticks) > 0])


def _rounded(values: np.ndarray) -> list[Any]:
    return np.round(values.astype(np.float64), ANGLE_DECIMALS).tolist()


def naoqi_payload(traj: pd.DataFrame, lead_in_s: float = DEFAULT_LEAD_IN_S) -> dict[str, Any]:
    """Arguments of ``ALMotion.angleInterpolation`` for a library trajectory.

    Parameters
    ----------
    traj : DataFrame
        From :func:`library_trajectory`.
    lead_in_s : float
        Extra offset added to every time, seconds (≥ 0; default 0).

    Returns
    -------
    dict
        ``{"names": [23 joints], "angleLists": [[rad, ...] per joint], "timeLists": [[s, ...]
        per joint], "isAbsolute": true}``; every time list is the same, strictly increasing
        and > 0 (a keyframe at t = 0, the StandInit start, is left out).

    Raises
    ------
    ValueError
        Negative ``lead_in_s``.
    DataContractError
        No keyframe after t = 0.
    """
    if lead_in_s < 0:
        raise ValueError("lead_in_s must be ≥ 0")
    t, traj = _check_trajectory(traj)
    ticks = np.round((t + lead_in_s) * 1e6).astype(np.int64)  # microseconds
    keep = _first_of_each_tick(ticks) & (ticks > 0)
    if not keep.any():
        raise DataContractError("NAOqi export needs a keyframe after t = 0")
    times = np.round(ticks[keep] / 1e6, 6).tolist()
    values = traj.loc[keep, list(NAOQI_JOINTS)].to_numpy()
    return {
        "names": list(NAOQI_JOINTS),
        "angleLists": [_rounded(values[:, c]) for c in range(values.shape[1])],
        "timeLists": [list(times) for _ in NAOQI_JOINTS],
        "isAbsolute": True,
    }


def _webots_time(ms: np.ndarray) -> np.ndarray:
    minutes, rest = np.divmod(ms, 60_000)
    seconds, millis = np.divmod(rest, 1000)
    return np.char.add(
        np.char.add(np.char.add(np.char.zfill(minutes.astype(str), 2), ":"),
                    np.char.add(np.char.zfill(seconds.astype(str), 2), ":")),
        np.char.zfill(millis.astype(str), 3),
    )  # fmt: skip


def webots_motion_text(traj: pd.DataFrame, joints: tuple[str, ...] = NAO_JOINTS) -> str:
    """Return the text of a Webots ``.motion`` file for a library trajectory.

    Parameters
    ----------
    traj : DataFrame
        From :func:`library_trajectory`.
    joints : tuple of str
        Columns written, in this order (Webots device names).

    Returns
    -------
    str
        Header line then one ``MM:SS:mmm,PoseN,<radians>...`` line per kept frame (frames
        colliding at millisecond resolution dropped), newline-terminated.

    Raises
    ------
    DataContractError
        A line would exceed :data:`WEBOTS_MAX_LINE_CHARS`.
    """
    t, traj = _check_trajectory(traj)
    ms = np.round(t * 1000.0).astype(np.int64)
    keep = _first_of_each_tick(ms)
    values = traj.loc[keep, list(joints)].to_numpy(dtype=np.float64)
    cells = np.char.mod(f"%.{ANGLE_DECIMALS}f", values)
    poses = np.char.add("Pose", np.arange(1, values.shape[0] + 1).astype(str))
    prefix = np.char.add(np.char.add(_webots_time(ms[keep]), ","), poses)
    rows = [",".join([p, *c]) for p, c in zip(prefix.tolist(), cells.tolist(), strict=True)]
    lines = [",".join([WEBOTS_HEADER, *joints]), *rows]
    longest = max(len(line) for line in lines)
    if longest > WEBOTS_MAX_LINE_CHARS:
        raise DataContractError(
            f"a Webots motion line would be {longest} characters (limit {WEBOTS_MAX_LINE_CHARS})"
        )
    return "\n".join(lines) + "\n"


def ros_trajectory_payload(
    traj: pd.DataFrame, lead_in_s: float = DEFAULT_LEAD_IN_S, frame_id: str = ""
) -> dict[str, Any]:
    """Return a ``trajectory_msgs/JointTrajectory``-shaped dict for a library trajectory.

    Parameters
    ----------
    traj : DataFrame
        From :func:`library_trajectory`.
    lead_in_s : float
        Extra offset added to every ``time_from_start``, seconds (≥ 0; default 0).
    frame_id : str
        ``header.frame_id``.

    Returns
    -------
    dict
        ``{"header": {"stamp": {"secs", "nsecs"}, "frame_id"}, "joint_names": [24],
        "points": [{"positions", "velocities": [], "accelerations": [], "effort": [],
        "time_from_start": {"secs", "nsecs"}}]}`` with strictly increasing times.
    """
    if lead_in_s < 0:
        raise ValueError("lead_in_s must be ≥ 0")
    t, traj = _check_trajectory(traj)
    ns = np.round((t + lead_in_s) * 1e9).astype(np.int64)
    keep = _first_of_each_tick(ns)
    secs, nsecs = np.divmod(ns[keep], 1_000_000_000)
    values = np.round(traj.loc[keep, list(NAO_JOINTS)].to_numpy(dtype=np.float64), ANGLE_DECIMALS)
    points = [
        {
            "positions": pos,
            "velocities": [],
            "accelerations": [],
            "effort": [],
            "time_from_start": {"secs": s, "nsecs": n},
        }
        for pos, s, n in zip(values.tolist(), secs.tolist(), nsecs.tolist(), strict=True)
    ]
    return {
        "header": {"stamp": {"secs": 0, "nsecs": 0}, "frame_id": frame_id},
        "joint_names": list(NAO_JOINTS),
        "points": points,
    }


def write_trajectory_parquet(
    path: str | Path, traj: pd.DataFrame, metadata: Mapping[str, str] | None = None
) -> Path:
    """Write a library trajectory as Parquet (explicit schema, atomic).

    Parameters
    ----------
    path : str or Path
    traj : DataFrame
        From :func:`library_trajectory`.
    metadata : mapping of str to str, optional
        Stored in the Parquet schema metadata (e.g. motion, recording_id).
    """
    _check_trajectory(traj)
    schema = pa.schema(
        [pa.field("time_s", pa.float64())] + [pa.field(j, pa.float32()) for j in NAO_JOINTS],
        metadata={
            "units": "time_s: s; joints: rad",
            **{k: str(v) for k, v in (metadata or {}).items()},
        },
    )
    table = pa.Table.from_pandas(traj[["time_s", *NAO_JOINTS]], schema=schema, preserve_index=False)
    return write_with_atomic(path, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")


def write_naoqi_json(
    path: str | Path, traj: pd.DataFrame, lead_in_s: float = DEFAULT_LEAD_IN_S
) -> Path:
    """Write :func:`naoqi_payload` as JSON (atomic)."""
    return write_text_atomic(path, json.dumps(naoqi_payload(traj, lead_in_s)) + "\n")


def write_webots_motion(path: str | Path, traj: pd.DataFrame) -> Path:
    """Write :func:`webots_motion_text` (atomic)."""
    return write_text_atomic(path, webots_motion_text(traj))


def write_ros_trajectory(
    path: str | Path, traj: pd.DataFrame, lead_in_s: float = DEFAULT_LEAD_IN_S
) -> Path:
    """Write :func:`ros_trajectory_payload` as JSON (atomic)."""
    return write_json_atomic(path, ros_trajectory_payload(traj, lead_in_s))


def export_entry(
    traj: pd.DataFrame,
    library_dir: str | Path,
    folder: str,
    *,
    lead_in_s: float = DEFAULT_LEAD_IN_S,
    metadata: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """Write all four exports of one entry under ``library_dir/folder``.

    Returns
    -------
    dict
        ``{"parquet", "naoqi", "webots", "ros"}`` → path relative to ``library_dir``
        (POSIX separators), as library.json records them.
    """
    root = Path(library_dir)
    files = {
        "parquet": f"{folder}/{FILE_NAMES['parquet']}",
        "naoqi": f"{folder}/{FILE_NAMES['naoqi']}",
        "webots": layout.webots_motion_file(folder),
        "ros": f"{folder}/{FILE_NAMES['ros']}",
    }
    write_trajectory_parquet(root / files["parquet"], traj, metadata)
    write_naoqi_json(root / files["naoqi"], traj, lead_in_s)
    write_webots_motion(root / files["webots"], traj)
    write_ros_trajectory(root / files["ros"], traj, lead_in_s)
    return files
