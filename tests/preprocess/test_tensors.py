"""Padding, long-sequence rules and the tensor files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.config import TensorSettings
from pipeline.errors import DataContractError
from pipeline.joints import FEATURE_SETS, NAO_JOINTS
from pipeline.preprocess.run import angle_frame
from pipeline.preprocess.tensors import (
    build_tensors,
    labels_and_groups_from_ledger,
    load_tensors,
    pad_sequences,
    save_tensors,
    time_normalise,
)

PAPER14 = list(FEATURE_SETS["paper14"])


@pytest.mark.parametrize(("mode", "start"), [("post", 0), ("pre", 5), ("centre", 2)])
def test_pad_sequences_modes(mode: str, start: int) -> None:
    seq = np.arange(6, dtype=float).reshape(3, 2) + 1
    x, lengths = pad_sequences([seq, np.ones((8, 2))], length=8, mode=mode)
    assert x.shape == (2, 8, 2) and x.dtype == np.float32
    assert_allclose(lengths, [3, 8])
    assert_allclose(x[0, start : start + 3], seq)
    assert np.count_nonzero(x[0]) == 6
    assert_allclose(x[1], 1.0)


def test_pad_sequences_never_cuts() -> None:
    with pytest.raises(ValueError, match="longer than length"):
        pad_sequences([np.ones((9, 2))], length=8)


def test_time_normalise_is_linear_interpolation() -> None:
    seq = np.c_[np.arange(11.0), np.arange(11.0) ** 2]
    got = time_normalise(seq, 6)
    pos = np.linspace(0, 10, 6)
    assert_allclose(got[:, 0], pos)
    assert_allclose(got[:, 1], np.interp(pos, np.arange(11), seq[:, 1]))


def corpus(lengths: dict[str, int], seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    parts = [
        angle_frame(r, np.arange(n) / 30, rng.normal(size=(n, len(NAO_JOINTS))))
        for r, n in lengths.items()
    ]
    return pd.concat(parts[::-1], ignore_index=True).sample(
        frac=1.0, random_state=0
    )  # shuffled rows


def test_build_tensors_resample_rule() -> None:
    lens = {"r1": 50, "r2": 130, "r3": 120, "r4": 10}
    df = corpus(lens)
    labels = {"r1": "bow", "r2": "wave", "r3": "bow", "r4": "", "r9": "bow"}
    groups = {"r1": "s1", "r2": "s2", "r3": "s2", "r4": "s3"}
    ds = build_tensors(df, labels, groups, TensorSettings())
    assert ds.X.shape == (3, 120, 14) and ds.X.dtype == np.float32
    assert list(ds.recording_ids) == ["r1", "r2", "r3"]
    assert ds.classes == ["bow", "wave"] and list(ds.y) == [0, 1, 0]
    assert list(ds.groups) == ["s1", "s2", "s2"] and ds.feature_names == PAPER14
    assert ds.n_long == 1 and ds.long_rule == "resample" and ds.pad_length == 120
    assert_allclose(ds.lengths, [50, 120, 120])
    r1 = df[df["recording_id"] == "r1"].sort_values("frame")[PAPER14].to_numpy()
    assert_allclose(ds.X[0, :50], r1)
    assert not ds.X[0, 50:].any()
    r2 = df[df["recording_id"] == "r2"].sort_values("frame")[PAPER14].to_numpy(np.float64)
    assert_allclose(ds.X[1], time_normalise(r2, 120), rtol=1e-6)
    assert_allclose(ds.X[1, [0, -1]], r2[[0, -1]], rtol=1e-6)


def test_build_tensors_extend_rule_and_classes() -> None:
    df = corpus({"a": 130, "b": 20})
    s = TensorSettings(long_rule="extend", pad_mode="pre")
    ds = build_tensors(df, {"a": "x", "b": "y"}, {"a": "1", "b": "2"}, s, classes=["y", "x", "z"])
    assert ds.X.shape == (2, 130, 14) and ds.pad_length == 130 and ds.n_long == 1
    assert list(ds.y) == [1, 0]
    assert not ds.X[1, :110].any() and ds.X[1, 110:].any()
    with pytest.raises(DataContractError, match="not in classes"):
        build_tensors(df, {"a": "x", "b": "w"}, {"a": "1", "b": "2"}, s, classes=["x"])
    with pytest.raises(DataContractError, match="without a group"):
        build_tensors(df, {"a": "x"}, {}, s)
    with pytest.raises(DataContractError, match="lack columns"):
        build_tensors(df.drop(columns="LKneePitch"), {"a": "x"}, {"a": "1"}, s)


def test_save_and_load(tmp_path: Path) -> None:
    df = corpus({"a": 30, "b": 140, "c": 60})
    ds = build_tensors(df, {"a": "x", "b": "y", "c": "x"}, {"a": "1", "b": "2", "c": "1"})
    path = save_tensors(ds, tmp_path / "tensors.npz")
    meta = json.loads((tmp_path / "tensors.json").read_text())
    assert meta["classes"] == ["x", "y"] and meta["long_rule"] == "resample" and meta["n_long"] == 1
    assert meta["class_counts"] == {"x": 2, "y": 1} and meta["feature_names"] == PAPER14
    back = load_tensors(path)
    assert_allclose(back.X, ds.X)
    assert list(back.recording_ids) == ["a", "b", "c"] and list(back.groups) == ["1", "2", "1"]
    assert back.classes == ds.classes and back.pad_mode == "post" and back.n_long == 1
    (tmp_path / "tensors.json").unlink()
    with pytest.raises(DataContractError, match="sidecar"):
        load_tensors(path)


def test_labels_and_groups_from_ledger() -> None:
    ledger = pd.DataFrame({"recording_id": ["a", "b", "c"], "status": ["processed", "quarantined", "processed"],
                           "label": ["x", "y", ""], "subject": ["s1", "s2", "s3"]})  # fmt: skip
    labels, groups = labels_and_groups_from_ledger(ledger)
    assert labels == {"a": "x"} and groups == {"a": "s1"}


def _skeleton_frames(lengths: dict[str, int], seed: int = 0) -> pd.DataFrame:
    from pipeline.preprocess.tensors import skeleton_columns

    rng = np.random.default_rng(seed)
    parts = []
    for r, n in lengths.items():
        df = pd.DataFrame(rng.normal(size=(n, 75)).astype(np.float32), columns=skeleton_columns())
        df.insert(0, "frame", np.arange(n, dtype=np.int32))
        df.insert(0, "recording_id", r)
        parts.append(df)
    return pd.concat(parts[::-1], ignore_index=True)


def test_tensors_keep_raw_material_for_any_feature_set(tmp_path: Path) -> None:
    from pipeline.preprocess.tensors import with_feature_set

    lengths = {"a": 5, "b": 9, "c": 12}
    frames = corpus(lengths)
    labels, groups = {r: "m" for r in lengths}, {r: "s" for r in lengths}
    s = TensorSettings(pad_length=10)
    ds = build_tensors(frames, labels, groups, s, skeleton_df=_skeleton_frames(lengths))
    assert ds.angles.shape == (3, 10, len(NAO_JOINTS)) and ds.positions.shape == (3, 10, 25, 3)
    assert ds.feature_set == "paper14" and ds.X.shape == (3, 10, 14)
    save_tensors(ds, tmp_path / "t.npz")
    back = load_tensors(tmp_path / "t.npz")
    assert_allclose(back.positions, ds.positions)
    pos = with_feature_set(back, "positions+vel")
    assert pos.X.shape == (3, 10, 120) and pos.feature_names[0] == "SpineBase_x"
    assert (pos.X[0, 5:] == 0).all() and np.isfinite(pos.X).all()
    assert_allclose(with_feature_set(pos, "paper14").X, ds.X)
    with pytest.raises(DataContractError, match="positions"):
        with_feature_set(build_tensors(frames, labels, groups, s), "positions")
