"""The processed stores: per-frame NAO angles, resampled skeletons, per-recording floors.

* **Angles** (``<processed>/angles/``): a hive-partitioned Parquet dataset,
  ``<angles_dir>/dataset=<dataset>/motion=<motion>/<part>.parquet``, one row per frame,
  columns and types fixed by :data:`ANGLES_SCHEMA` (``recording_id`` string, ``frame``
  int32, ``time_s`` float32, every ``NAO_JOINTS`` angle as float32 radians, then the
  foot contacts ``contact_left``, ``contact_right`` as bool, True = that foot bears
  load). Files written before the contact columns existed still read: their contact
  values come back as missing (pandas ``"boolean"`` dtype, ``<NA>``).
* **Skeleton** (``<processed>/skeleton/``): the same partitioning, one row per
  resampled frame, :data:`SKELETON_SCHEMA` (``recording_id``, ``frame``, ``time_s``,
  then ``<Joint>_x``, ``<Joint>_y``, ``<Joint>_z`` float32 metres in Kinect camera space
  for the 25 ``KINECT_V2_JOINTS``; null/NaN where the joint was not valid): the positions
  that fed the mapping.
* **Floors** (``<processed>/floors.parquet``): one row per recording,
  :data:`FLOORS_SCHEMA` (``recording_id``, unit up normal ``normal_x/y/z``,
  ``offset_m``: height above the floor of a point p is ``normal · p + offset_m``,
  ``source``: "sdk" or "fit").

Partition values are URI-encoded in the folder names (pyarrow decodes them), so any
motion name is safe. Files are written atomically (temporary ``.<name>.*`` file, then
rename; pyarrow ignores dot-files while reading).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from urllib.parse import quote

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq

from pipeline.atomic import write_with_atomic
from pipeline.errors import DataContractError
from pipeline.joints import KINECT_V2_JOINTS, NAO_JOINTS

#: Foot-contact columns of the angle store (after the joints; True = foot bears load).
CONTACT_COLUMNS: tuple[str, ...] = ("contact_left", "contact_right")
_KEY_FIELDS = [
    pa.field("recording_id", pa.string(), nullable=False),
    pa.field("frame", pa.int32(), nullable=False),
    pa.field("time_s", pa.float32(), nullable=False),
]
#: Schema of every angle file (the fixed, documented column order).
ANGLES_SCHEMA = pa.schema(
    [
        *_KEY_FIELDS,
        *[pa.field(j, pa.float32(), nullable=False) for j in NAO_JOINTS],
        *[pa.field(c, pa.bool_(), nullable=True) for c in CONTACT_COLUMNS],
    ]
)
#: ``<Joint>_x, <Joint>_y, <Joint>_z`` for the 25 Kinect v2 joints, in order.
SKELETON_COLUMNS: tuple[str, ...] = tuple(f"{j}_{a}" for j in KINECT_V2_JOINTS for a in "xyz")
#: Schema of every skeleton file.
SKELETON_SCHEMA = pa.schema(
    [*_KEY_FIELDS, *[pa.field(c, pa.float32(), nullable=True) for c in SKELETON_COLUMNS]]
)
#: Schema of ``floors.parquet``.
FLOORS_SCHEMA = pa.schema(
    [
        pa.field("recording_id", pa.string(), nullable=False),
        pa.field("normal_x", pa.float64(), nullable=False),
        pa.field("normal_y", pa.float64(), nullable=False),
        pa.field("normal_z", pa.float64(), nullable=False),
        pa.field("offset_m", pa.float64(), nullable=False),
        pa.field("source", pa.string(), nullable=False),
    ]
)
#: Hive partition keys, read back as plain string columns.
PARTITION_SCHEMA = pa.schema([pa.field("dataset", pa.string()), pa.field("motion", pa.string())])


def _partition_value(name: str, value: str) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return quote(value, safe="")


def _table(frame: pd.DataFrame, schema: pa.Schema, what: str) -> pa.Table:
    optional = set(CONTACT_COLUMNS)
    missing = [f.name for f in schema if f.name not in frame.columns and f.name not in optional]
    if missing:
        raise DataContractError(f"{what} frame lacks columns {missing}")
    frame = frame.assign(
        **{c: None for c in optional if c in schema.names and c not in frame.columns}
    )
    try:
        return pa.Table.from_pandas(frame[list(schema.names)], schema=schema, preserve_index=False)
    except (pa.ArrowInvalid, pa.ArrowTypeError, ValueError) as exc:
        name = what.upper() + "_SCHEMA"
        raise DataContractError(f"{what} frame does not match {name}: {exc}") from None


def angles_table(frames_df: pd.DataFrame) -> pa.Table:
    """Convert an angle frame to a pyarrow Table with :data:`ANGLES_SCHEMA`.

    Missing contact columns are written as nulls (read back as ``<NA>``).

    Raises
    ------
    DataContractError
        Columns missing, or values that cannot be cast to the schema (e.g. NaN ids).
    """
    return _table(frames_df, ANGLES_SCHEMA, "angle")


def skeleton_table(skeleton_df: pd.DataFrame) -> pa.Table:
    """Convert a skeleton frame to a pyarrow Table with :data:`SKELETON_SCHEMA`.

    Raises
    ------
    DataContractError
        Columns missing or not castable.
    """
    return _table(skeleton_df, SKELETON_SCHEMA, "skeleton")


def angles_path(angles_dir: str | Path, dataset: str, motion: str, part: str) -> Path:
    """Where :func:`write_angles` (or :func:`write_skeleton`) puts one part file."""
    if not part or "/" in part or part.startswith((".", "_")):
        raise ValueError(
            f"part must be a plain file stem not starting with '.' or '_', got {part!r}"
        )
    return (
        Path(angles_dir)
        / f"dataset={_partition_value('dataset', dataset)}"
        / f"motion={_partition_value('motion', motion)}"
        / f"{part}.parquet"
    )


def _write(table: pa.Table, root: str | Path, dataset: str, motion: str, part: str) -> Path:
    target = angles_path(root, dataset, motion, part)
    return write_with_atomic(target, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")


def write_angles(
    frames_df: pd.DataFrame, angles_dir: str | Path, dataset: str, motion: str, part: str
) -> Path:
    """Write angle frames of one (dataset, motion) partition atomically.

    Parameters
    ----------
    frames_df : pandas.DataFrame
        Rows of one or more recordings with the :data:`ANGLES_SCHEMA` columns
        (extra columns are dropped; missing contact columns are written as nulls).
    angles_dir : str or Path
        Root of the angle dataset (``data/processed/angles``).
    dataset, motion : str
        Partition values.
    part : str
        File stem, unique within the partition (e.g. a batch hash); an existing
        part of that name is replaced.

    Returns
    -------
    Path
        The Parquet file written.
    """
    return _write(angles_table(frames_df), angles_dir, dataset, motion, part)


def write_skeleton(
    skeleton_df: pd.DataFrame, skeleton_dir: str | Path, dataset: str, motion: str, part: str
) -> Path:
    """Write resampled skeleton frames of one (dataset, motion) partition atomically.

    Parameters
    ----------
    skeleton_df : pandas.DataFrame
        :data:`SKELETON_SCHEMA` columns (extra columns are dropped).
    skeleton_dir : str or Path
        Root of the skeleton dataset (``<processed>/skeleton``).
    dataset, motion, part : str
        As :func:`write_angles`.

    Returns
    -------
    Path
    """
    return _write(skeleton_table(skeleton_df), skeleton_dir, dataset, motion, part)


def _read(
    root: Path,
    schema: pa.Schema,
    recording_ids: Sequence[str] | None,
    columns: Sequence[str] | None,
    what: str,
) -> pd.DataFrame:
    """Read a partitioned dataset (``what``: "angle" or "skeleton", for the messages).

    Raises
    ------
    DataContractError
        ``root`` does not exist, or unknown columns were requested.
    """
    if not root.is_dir():
        raise DataContractError(f"no {what} dataset at {root}")
    _check_columns(columns, schema, what)
    known = list(PARTITION_SCHEMA.names) + list(schema.names)
    cols = known if columns is None else list(columns)
    dataset = pads.dataset(
        root,
        schema=pa.unify_schemas([schema, PARTITION_SCHEMA]),
        format="parquet",
        partitioning=pads.partitioning(PARTITION_SCHEMA, flavor="hive"),
    )
    filt = None
    if recording_ids is not None:
        filt = pads.field("recording_id").isin(pa.array(list(recording_ids), type=pa.string()))
    df = dataset.to_table(columns=cols, filter=filt).to_pandas()
    for c in ("recording_id", "dataset", "motion"):
        if c in df.columns:
            df[c] = df[c].astype(str)
    for c in CONTACT_COLUMNS:
        if c in df.columns:
            has_na = df[c].isna().any()
            df[c] = df[c].astype("boolean") if has_na else df[c].astype(bool)
    if "recording_id" in df.columns and "frame" in df.columns:
        df = df.sort_values(["recording_id", "frame"], kind="stable", ignore_index=True)
    return df


def _check_columns(columns: Sequence[str] | None, schema: pa.Schema, what: str) -> None:
    known = list(PARTITION_SCHEMA.names) + list(schema.names)
    unknown = [c for c in columns or () if c not in known]
    if unknown:
        raise DataContractError(f"unknown {what} columns {unknown} (known: {known})")


def read_angles(
    angles_dir: str | Path,
    recording_ids: Sequence[str] | None = None,
    columns: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Read the angle dataset (optionally a subset of recordings and columns).

    Parameters
    ----------
    angles_dir : str or Path
        Root written by :func:`write_angles`.
    recording_ids : sequence of str, optional
        Keep only these recordings (pushed down as a filter).
    columns : sequence of str, optional
        Columns to return (any of ``ANGLES_SCHEMA`` names, ``dataset``, ``motion``);
        default all: ``dataset``, ``motion``, then the schema columns.

    Returns
    -------
    pandas.DataFrame
        Sorted by ``recording_id`` then ``frame`` when both are read; ``dataset`` and
        ``motion`` as plain string columns, angles float32; ``contact_left``,
        ``contact_right`` bool (pandas ``"boolean"`` with ``<NA>`` where a file
        predates them).

    Raises
    ------
    DataContractError
        The folder does not exist, or unknown columns were requested.
    """
    return _read(Path(angles_dir), ANGLES_SCHEMA, recording_ids, columns, "angle")


def read_skeleton(
    skeleton_dir: str | Path,
    recording_ids: Sequence[str] | None = None,
    columns: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Read the skeleton dataset (optionally a subset of recordings and columns).

    Parameters
    ----------
    skeleton_dir : str or Path
        Root written by :func:`write_skeleton` (``<processed>/skeleton``).
    recording_ids : sequence of str, optional
        Keep only these recordings.
    columns : sequence of str, optional
        Any of ``SKELETON_SCHEMA`` names, ``dataset``, ``motion``; default all.

    Returns
    -------
    pandas.DataFrame
        ``dataset``, ``motion``, ``recording_id``, ``frame`` (int32), ``time_s``
        (float32), then :data:`SKELETON_COLUMNS` (float32 metres, NaN = joint not
        valid), sorted by ``recording_id``, ``frame``.

    Raises
    ------
    DataContractError
        The folder does not exist, or unknown columns were requested.
    """
    return _read(Path(skeleton_dir), SKELETON_SCHEMA, recording_ids, columns, "skeleton")


def skeleton_positions(skeleton_df: pd.DataFrame) -> np.ndarray:
    """Return the joint positions of skeleton rows as an array.

    Parameters
    ----------
    skeleton_df : pandas.DataFrame
        Rows with :data:`SKELETON_COLUMNS` (e.g. one recording of :func:`read_skeleton`).

    Returns
    -------
    ndarray, shape (n, 25, 3), float64, metres (``KINECT_V2_JOINTS`` order)
    """
    values = skeleton_df[list(SKELETON_COLUMNS)].to_numpy(dtype=np.float64)
    return values.reshape(len(skeleton_df), len(KINECT_V2_JOINTS), 3)


def write_floors(rows: Sequence[dict], path: str | Path) -> Path:
    """Write ``floors.parquet`` (one row per recording, :data:`FLOORS_SCHEMA`) atomically.

    Parameters
    ----------
    rows : sequence of dict
        ``recording_id``, ``normal_x``, ``normal_y``, ``normal_z``, ``offset_m``,
        ``source`` ("sdk" or "fit").
    path : str or Path

    Returns
    -------
    Path
    """
    frame = pd.DataFrame(list(rows), columns=list(FLOORS_SCHEMA.names))
    table = _table(frame, FLOORS_SCHEMA, "floors")
    return write_with_atomic(path, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")


def read_floors(path: str | Path) -> pd.DataFrame:
    """Read ``floors.parquet`` (:data:`FLOORS_SCHEMA` columns).

    Raises
    ------
    DataContractError
        The file does not exist.
    """
    if not Path(path).is_file():
        raise DataContractError(f"no floors table at {path}")
    df = pq.read_table(path).to_pandas()
    for c in ("recording_id", "source"):
        df[c] = df[c].astype(str)
    return df
