"""The angle store: a hive-partitioned Parquet dataset of per-frame NAO angles.

Layout: ``<angles_dir>/dataset=<dataset>/motion=<motion>/<part>.parquet``, one row per
frame, columns and types fixed by :data:`ANGLES_SCHEMA` (``recording_id`` string,
``frame`` int32, ``time_s`` float32, then every ``NAO_JOINTS`` angle as float32
radians). Partition values are URI-encoded in the folder names (pyarrow decodes
them), so any motion name is safe. Files are written atomically (temporary
``.<name>.*`` file, then rename; pyarrow ignores dot-files while reading).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from urllib.parse import quote

import pandas as pd
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq

from pipeline.atomic import write_with_atomic
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS

#: Schema of every angle file (the fixed, documented column order).
ANGLES_SCHEMA = pa.schema(
    [
        pa.field("recording_id", pa.string(), nullable=False),
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("time_s", pa.float32(), nullable=False),
        *[pa.field(j, pa.float32(), nullable=False) for j in NAO_JOINTS],
    ]
)
#: Hive partition keys, read back as plain string columns.
PARTITION_SCHEMA = pa.schema([pa.field("dataset", pa.string()), pa.field("motion", pa.string())])


def _partition_value(name: str, value: str) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return quote(value, safe="")


def angles_table(frames_df: pd.DataFrame) -> pa.Table:
    """Convert an angle frame to a pyarrow Table with :data:`ANGLES_SCHEMA`.

    Raises
    ------
    DataContractError
        Columns missing, or values that cannot be cast to the schema (e.g. NaN ids).
    """
    missing = [f.name for f in ANGLES_SCHEMA if f.name not in frames_df.columns]
    if missing:
        raise DataContractError(f"angle frame lacks columns {missing}")
    try:
        return pa.Table.from_pandas(
            frames_df[list(ANGLES_SCHEMA.names)], schema=ANGLES_SCHEMA, preserve_index=False
        )
    except (pa.ArrowInvalid, pa.ArrowTypeError, ValueError) as exc:
        raise DataContractError(f"angle frame does not match ANGLES_SCHEMA: {exc}") from None


def angles_path(angles_dir: str | Path, dataset: str, motion: str, part: str) -> Path:
    """Where :func:`write_angles` puts one part file."""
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


def write_angles(
    frames_df: pd.DataFrame, angles_dir: str | Path, dataset: str, motion: str, part: str
) -> Path:
    """Write angle frames of one (dataset, motion) partition atomically.

    Parameters
    ----------
    frames_df : pandas.DataFrame
        Rows of one or more recordings with the :data:`ANGLES_SCHEMA` columns
        (extra columns are dropped).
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
    table = angles_table(frames_df)
    target = angles_path(angles_dir, dataset, motion, part)
    return write_with_atomic(target, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")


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
        ``motion`` as plain string columns, angles float32.

    Raises
    ------
    DataContractError
        The folder does not exist, or unknown columns were requested.
    """
    root = Path(angles_dir)
    if not root.is_dir():
        raise DataContractError(f"no angle dataset at {root}")
    known = list(PARTITION_SCHEMA.names) + list(ANGLES_SCHEMA.names)
    cols = known if columns is None else list(columns)
    unknown = [c for c in cols if c not in known]
    if unknown:
        raise DataContractError(f"unknown angle columns {unknown} (known: {known})")
    dataset = pads.dataset(
        root,
        schema=pa.unify_schemas([ANGLES_SCHEMA, PARTITION_SCHEMA]),
        format="parquet",
        partitioning=pads.partitioning(PARTITION_SCHEMA, flavor="hive"),
    )
    filt = None
    if recording_ids is not None:
        filt = pads.field("recording_id").isin(pa.array(list(recording_ids), type=pa.string()))
    table = dataset.to_table(columns=cols, filter=filt)
    df = table.to_pandas()
    for c in ("recording_id", "dataset", "motion"):
        if c in df.columns:
            df[c] = df[c].astype(str)
    if "recording_id" in df.columns and "frame" in df.columns:
        df = df.sort_values(["recording_id", "frame"], kind="stable", ignore_index=True)
    return df
