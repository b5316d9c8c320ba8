"""Readers of every library export, validating each format's rules.

Each reader returns a DataFrame with ``time_s`` (the file's own keyframe times, seconds)
followed by the file's joint columns in file order, radians, and raises
:class:`~pipeline.errors.DataContractError` naming the file and the rule broken. They
serve the round-trip tests and any consumer that wants to check a library on disk.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS
from pipeline.layout import LIBRARY_FILE
from pipeline.library.exports import WEBOTS_MAX_LINE_CHARS

_WEBOTS_TIME = re.compile(r"^[0-9:]+$")


def _fail(path: str | Path, reason: str) -> DataContractError:
    return DataContractError(f"{path}: {reason}")


def _load_json(path: str | Path) -> Any:
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _fail(path, f"not readable JSON ({exc})") from None


def _strictly_increasing(path: str | Path, t: np.ndarray, what: str) -> None:
    if t.size == 0:
        raise _fail(path, f"{what}: no keyframes")
    if np.any(np.diff(t) <= 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise _fail(path, f"{what}: times not strictly increasing at keyframe {bad}")


def read_trajectory_parquet(path: str | Path) -> pd.DataFrame:
    """Read ``trajectory.parquet``: ``time_s`` (float64) + the 24 NAO joints (float32, rad)."""
    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as exc:
        raise _fail(path, f"not readable Parquet ({exc})") from None
    expected = ["time_s", *NAO_JOINTS]
    if table.column_names != expected:
        raise _fail(path, f"columns {table.column_names} differ from time_s + NAO_JOINTS")
    df = table.to_pandas()
    _strictly_increasing(path, df["time_s"].to_numpy(), "time_s")
    return df


def read_naoqi_json(path: str | Path) -> pd.DataFrame:
    """Read ``naoqi.json`` (``ALMotion.angleInterpolation`` arguments).

    Checks: keys ``names, angleLists, timeLists, isAbsolute`` (true); one angle and one
    time list per name, of equal lengths; the same times for every joint; times > 0 and
    strictly increasing; numeric, finite angles.

    Returns
    -------
    DataFrame
        ``time_s`` (NAOqi keyframe times, s) and one column per name, radians.
    """
    d = _load_json(path)
    if not isinstance(d, dict) or not {"names", "angleLists", "timeLists", "isAbsolute"} <= set(d):
        raise _fail(path, "expected keys names, angleLists, timeLists, isAbsolute")
    if d["isAbsolute"] is not True:
        raise _fail(path, "isAbsolute must be true (absolute angles)")
    names, angles, times = d["names"], d["angleLists"], d["timeLists"]
    if not (isinstance(names, list) and len(names) == len(angles) == len(times) and names):
        raise _fail(path, "names, angleLists and timeLists must be non-empty lists of one length")
    if len(set(names)) != len(names):
        raise _fail(path, "repeated joint names")
    lengths = {len(x) if isinstance(x, list) else -1 for x in (*angles, *times)}
    if len(lengths) != 1 or -1 in lengths:
        raise _fail(path, "every joint needs as many angles as times (one list each)")
    try:
        a = np.array(angles, dtype=np.float64)
        t = np.array(times, dtype=np.float64)
    except (TypeError, ValueError):
        raise _fail(path, "angle and time lists must be equally long lists of numbers") from None
    if a.ndim != 2 or a.shape != t.shape:
        raise _fail(path, "every joint needs as many angles as times")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(t))):
        raise _fail(path, "non-finite angle or time")
    if np.any(t != t[0]):
        raise _fail(path, "joints have different keyframe times")
    _strictly_increasing(path, t[0], "timeLists")
    if t[0, 0] <= 0:
        raise _fail(path, f"first keyframe time {t[0, 0]} s must be > 0 (NAOqi)")
    df = pd.DataFrame(a.T, columns=names)
    df.insert(0, "time_s", t[0])
    return df


def _webots_ms(token: str) -> int | None:
    """Webots' ``[[MM:]SS:]mmm`` time → milliseconds, None if malformed (as motion.c)."""
    if not _WEBOTS_TIME.match(token):
        return None
    parts = token.split(":")
    if len(parts) > 3 or any(p == "" for p in parts):
        return None
    v = [0, 0, 0]
    v[3 - len(parts) :] = [int(p) for p in parts]
    return v[0] * 60_000 + v[1] * 1000 + v[2]


def _webots_tokens(line: str) -> list[str]:
    return [tok for tok in re.split(r"[,\r]", line) if tok]


def _webots_rows(
    path: str | Path, lines: list[str], joints: list[str]
) -> tuple[list[int], list[str], list[list[float]]]:
    """Return the times (ms), pose names and values of the pose lines.

    The lines are checked as Webots' reader does.
    """
    times: list[int] = []
    poses: list[str] = []
    values: list[list[float]] = []
    for number, line in enumerate(lines[1:], start=2):
        toks = _webots_tokens(line)
        if not toks:
            break
        ms = _webots_ms(toks[0])
        if ms is None:
            raise _fail(path, f"line {number}: expected a time, found {toks[0]!r}")
        if times and ms <= times[-1]:
            raise _fail(path, f"line {number}: non-increasing time sequence")
        if len(toks) != len(joints) + 2:
            raise _fail(path, f"line {number}: {len(toks) - 2} values for {len(joints)} joints")
        try:
            row = [np.nan if tok == "*" else float(tok) for tok in toks[2:]]
        except ValueError:
            raise _fail(path, f"line {number}: non-numeric joint value") from None
        times.append(ms)
        poses.append(toks[1])
        values.append(row)
    return times, poses, values


def read_webots_motion(path: str | Path) -> pd.DataFrame:
    """Read a Webots ``.motion`` file with the rules of Webots' own reader.

    Checks: header ``#WEBOTS_MOTION,V1.0,<joints>``; every line ≤ 4,094 characters (Webots'
    4,096-byte line buffer); each row ``time,pose name,<one value per joint>`` with a
    ``[[MM:]SS:]mmm`` time, strictly increasing; values numeric (``*`` = unspecified → NaN);
    no extra fields. A blank line ends the poses, as in Webots.

    Returns
    -------
    DataFrame
        ``time_s`` (s), ``pose`` (name) and one column per joint, radians.
    """
    try:
        text = Path(path).read_text(encoding="ascii")
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(path, f"not a readable ASCII text file ({exc})") from None
    lines = text.split("\n")
    for number, line in enumerate(lines, start=1):
        if len(line) > WEBOTS_MAX_LINE_CHARS:
            raise _fail(
                path, f"line {number} has {len(line)} characters (limit {WEBOTS_MAX_LINE_CHARS})"
            )

    head = _webots_tokens(lines[0]) if lines else []
    if len(head) < 2 or head[0] != "#WEBOTS_MOTION":
        raise _fail(path, "invalid header (expected #WEBOTS_MOTION,V1.0,<joints>)")
    if head[1] != "V1.0":
        raise _fail(path, f"unsupported version {head[1]!r}")
    joints = head[2:]
    if not joints:
        raise _fail(path, "header names no joint")
    times, poses, values = _webots_rows(path, lines, joints)
    if not times:
        raise _fail(path, "no pose")
    df = pd.DataFrame(np.array(values, dtype=np.float64), columns=joints)
    df.insert(0, "pose", poses)
    df.insert(0, "time_s", np.array(times, dtype=np.float64) / 1000.0)
    return df


def read_ros_trajectory(path: str | Path) -> pd.DataFrame:
    """Read ``ros_trajectory.json`` (``trajectory_msgs/JointTrajectory`` fields).

    Checks: ``joint_names`` and ``points``; each point has one position per joint and a
    ``time_from_start`` ``{"secs", "nsecs"}`` with integer ``0 ≤ nsecs < 1e9``; times
    strictly increasing.

    Returns
    -------
    DataFrame
        ``time_s`` (time_from_start, s) and one column per joint, radians.
    """
    d = _load_json(path)
    if not isinstance(d, dict) or not {"joint_names", "points"} <= set(d):
        raise _fail(path, "expected keys joint_names and points")
    names, points = d["joint_names"], d["points"]
    if not names or not isinstance(points, list) or not points:
        raise _fail(path, "joint_names and points must be non-empty")
    pos = np.full((len(points), len(names)), np.nan)
    ns = np.zeros(len(points), dtype=np.int64)
    for k, point in enumerate(points):
        try:
            p = np.asarray(point["positions"], dtype=np.float64)
            secs, nsecs = point["time_from_start"]["secs"], point["time_from_start"]["nsecs"]
        except (KeyError, TypeError, ValueError):
            raise _fail(
                path, f"point {k}: needs positions and time_from_start.secs/nsecs"
            ) from None
        if p.shape != (len(names),):
            raise _fail(path, f"point {k}: {p.size} positions for {len(names)} joints")
        if not (isinstance(secs, int) and isinstance(nsecs, int) and 0 <= nsecs < 1_000_000_000):
            raise _fail(path, f"point {k}: secs/nsecs must be integers with 0 ≤ nsecs < 1e9")
        pos[k] = p
        ns[k] = secs * 1_000_000_000 + nsecs
    _strictly_increasing(path, ns, "time_from_start")
    df = pd.DataFrame(pos, columns=names)
    df.insert(0, "time_s", ns / 1e9)
    return df


#: Keys of library.json and of each entry (docs/CONTRACTS.md).
LIBRARY_KEYS = ("version", "dataset", "synthetic", "created_utc", "selection", "entries")
ENTRY_KEYS = (
    "motion", "recording_id", "subject", "n_frames", "duration_s", "score", "reason",
    "stability", "fidelity", "files",
)  # fmt: skip
ENTRY_SUBKEYS = {
    "score": ("total", "confidence", "typicality", "stability"),
    "stability": (
        "min_margin_before_m", "min_margin_after_m", "fraction_inside_before",
        "fraction_inside_after", "n_infeasible",
    ),
    "fidelity": ("wbf_before", "wbf_after", "llf_before", "llf_after", "mean_abs_change_rad"),
    "files": ("parquet", "naoqi", "webots", "ros"),
}  # fmt: skip


def read_library(path: str | Path, check_files: bool = True) -> dict[str, Any]:
    """Read and validate ``library.json`` against docs/CONTRACTS.md.

    Parameters
    ----------
    path : str or Path
        The library.json file.
    check_files : bool
        Also check that every entry's files exist (relative to the library folder).
    """
    d = _load_json(path)
    if not isinstance(d, dict) or any(k not in d for k in LIBRARY_KEYS):
        raise _fail(path, f"{LIBRARY_FILE} needs keys {list(LIBRARY_KEYS)}")
    if not isinstance(d["synthetic"], bool):
        raise _fail(path, "synthetic must be true or false")
    if not {"weights", "rule"} <= set(d["selection"]):
        raise _fail(path, "selection needs weights and rule")
    root = Path(path).parent
    for k, entry in enumerate(d["entries"]):
        missing = [key for key in ENTRY_KEYS if key not in entry]
        if missing:
            raise _fail(path, f"entry {k} lacks {missing}")
        for key, subkeys in ENTRY_SUBKEYS.items():
            lacking = [s for s in subkeys if s not in entry[key]]
            if lacking:
                raise _fail(path, f"entry {k} ({entry['motion']}): {key} lacks {lacking}")
        if check_files:
            for kind, rel in entry["files"].items():
                if not (root / rel).is_file():
                    raise _fail(path, f"entry {entry['motion']}: {kind} file {rel} is missing")
    return d
