"""Partitioned Parquet angle store."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from numpy.testing import assert_allclose

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS
from pipeline.preprocess.run import angle_frame
from pipeline.preprocess.store import ANGLES_SCHEMA, read_angles, write_angles


def frames(rid: str, n: int, rng: np.random.Generator) -> pd.DataFrame:
    return angle_frame(rid, np.arange(n) / 30.0, rng.uniform(-1, 1, (n, len(NAO_JOINTS))))


def test_round_trip_partitions_and_filters(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    a, b, c = frames("kg-a", 5, rng), frames("kg-b", 7, rng), frames("ut-c", 3, rng)
    root = tmp_path / "angles"
    p1 = write_angles(pd.concat([b, a]), root, "kinder-gator", "Raise-your-hand", "batch1")
    p2 = write_angles(c, root, "utk", "walk/run = odd", "batch1")
    assert p1 == root / "dataset=kinder-gator" / "motion=Raise-your-hand" / "batch1.parquet"
    assert p2.parent.name.startswith("motion=") and "/" not in p2.parent.name
    assert pq.read_schema(p1).equals(ANGLES_SCHEMA, check_metadata=False)
    assert not [p for p in root.rglob("*") if p.name.startswith(".")]  # no temporary left

    df = read_angles(root)
    assert list(df.columns) == ["dataset", "motion", *ANGLES_SCHEMA.names]
    assert len(df) == 15
    assert list(df["recording_id"].unique()) == ["kg-a", "kg-b", "ut-c"]
    assert set(df.loc[df["recording_id"] == "ut-c", "motion"]) == {"walk/run = odd"}
    assert df["dataset"].map(type).eq(str).all() and df["motion"].map(type).eq(str).all()
    assert not isinstance(df["motion"].dtype, pd.CategoricalDtype)
    assert df["LKneePitch"].dtype == np.float32
    got_a = df[df["recording_id"] == "kg-a"]
    assert_allclose(got_a[list(NAO_JOINTS)].to_numpy(), a[list(NAO_JOINTS)].to_numpy())
    assert_allclose(got_a["frame"], np.arange(5))

    sub = read_angles(root, recording_ids=["kg-b"], columns=["recording_id", "frame", "HeadPitch"])
    assert list(sub.columns) == ["recording_id", "frame", "HeadPitch"] and len(sub) == 7
    assert read_angles(root, recording_ids=[]).empty


def test_rewrite_replaces_the_part(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    write_angles(frames("r", 4, rng), tmp_path, "d", "m", "p")
    write_angles(frames("r", 6, rng), tmp_path, "d", "m", "p")
    assert len(read_angles(tmp_path)) == 6


def test_contract_errors(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    with pytest.raises(DataContractError, match="lacks columns"):
        write_angles(frames("r", 3, rng).drop(columns="HeadYaw"), tmp_path, "d", "m", "p")
    with pytest.raises(DataContractError, match="no angle dataset"):
        read_angles(tmp_path / "missing")
    write_angles(frames("r", 3, rng), tmp_path, "d", "m", "p")
    with pytest.raises(DataContractError, match="unknown angle columns"):
        read_angles(tmp_path, columns=["Elbow"])
    with pytest.raises(ValueError, match="part"):
        write_angles(frames("r", 3, rng), tmp_path, "d", "m", ".hidden")


def test_contacts_skeleton_floors_and_old_files(tmp_path: Path) -> None:
    from pipeline.preprocess.run import skeleton_frame
    from pipeline.preprocess.store import (
        SKELETON_COLUMNS,
        read_floors,
        read_skeleton,
        skeleton_positions,
        write_floors,
        write_skeleton,
    )

    rng = np.random.default_rng(3)
    n = 6
    contacts = (np.array([1, 1, 0, 0, 1, 1], bool), np.ones(n, bool))
    new = angle_frame("new", np.arange(n) / 30.0, rng.uniform(-1, 1, (n, 24)), contacts)
    write_angles(new, tmp_path / "angles", "d", "m", "p1")
    # a file written before the contact columns existed
    old = new.drop(columns=["contact_left", "contact_right"]).assign(recording_id="old")
    pq.write_table(
        pa.Table.from_pandas(old, preserve_index=False),
        tmp_path / "angles" / "dataset=d" / "motion=m" / "p0.parquet",
    )
    df = read_angles(tmp_path / "angles")
    assert list(df.columns[-2:]) == ["contact_left", "contact_right"]
    got = df[df["recording_id"] == "new"]
    assert got["contact_left"].tolist() == contacts[0].tolist()
    assert df.loc[df["recording_id"] == "old", "contact_left"].isna().all()
    assert df[list(NAO_JOINTS)].shape == (2 * n, 24)  # selecting joints by name still works

    pos = rng.normal(size=(n, 25, 3))
    pos[2, 5] = np.nan
    write_skeleton(
        skeleton_frame("new", np.arange(n) / 30.0, pos), tmp_path / "skeleton", "d", "m", "p1"
    )
    sk = read_skeleton(tmp_path / "skeleton", recording_ids=["new"])
    assert list(sk.columns[:5]) == ["dataset", "motion", "recording_id", "frame", "time_s"]
    assert tuple(sk.columns[5:]) == SKELETON_COLUMNS and sk["SpineBase_x"].dtype == np.float32
    assert_allclose(skeleton_positions(sk), pos.astype(np.float32), equal_nan=True)
    with pytest.raises(DataContractError, match="no skeleton"):
        read_skeleton(tmp_path / "nothing")

    row = {
        "recording_id": "new",
        "normal_x": 0.0,
        "normal_y": 1.0,
        "normal_z": 0.0,
        "offset_m": 0.8,
        "source": "fit",
    }
    fl = read_floors(write_floors([row], tmp_path / "floors.parquet"))
    assert fl.to_dict("records") == [row]
