"""Feature sets from the raw material, the protocols, and the grid as jobs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.config import Settings
from pipeline.errors import ConfigError, DataContractError
from pipeline.joints import JOINT_INDEX, KINECT_V2_JOINTS, NAO_JOINTS
from pipeline.preprocess.features import (
    POSITION_JOINTS,
    RawMaterial,
    channel_names,
    feature_tensor,
    normalise_positions,
    parse_feature_set,
)
from pipeline.recognition.protocols import age_groups_from_ledger, protocol_splits
from pipeline.recognition.splits import fixed_split, grouped_kfold, odd_even_split


def _skeleton(n: int = 2, frames: int = 8, seed: int = 0) -> np.ndarray:
    """Standing bodies with small random motion, y up, facing the camera."""
    rng = np.random.default_rng(seed)
    base = rng.normal(scale=0.3, size=(25, 3))
    base[JOINT_INDEX["SpineBase"]] = [0, 1, 2]
    base[JOINT_INDEX["HipLeft"]] = [0.1, 0.95, 2]
    base[JOINT_INDEX["HipRight"]] = [-0.1, 0.95, 2]
    p = np.repeat(base[None, None], n, 0).repeat(frames, 1)
    return p + rng.normal(scale=0.01, size=p.shape)


def test_feature_set_names() -> None:
    assert parse_feature_set("paper14+positions+vel") == (("paper14", "positions"), True)
    assert len(channel_names("paper14+vel")) == 28 and len(channel_names("positions")) == 60
    for bad in ("vel", "paper14+paper14", "angles", "vel+paper14"):
        with pytest.raises(ConfigError):
            parse_feature_set(bad)


def test_positions_are_invariant_to_place_heading_and_size() -> None:
    p = _skeleton()
    valid = np.ones(p.shape[:2], bool)
    ref = normalise_positions(p, valid)
    th = 0.7
    rot = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    moved = 1.3 * p @ rot.T + np.array([2.0, -0.5, 1.0])
    assert_allclose(normalise_positions(moved, valid), ref, atol=1e-5)
    hips = ref[:, :, POSITION_JOINTS.index("HipLeft")] - ref[:, :, POSITION_JOINTS.index("HipRight")]
    assert (hips[..., 0] > 0).all()  # hips face +x
    assert_allclose(ref[:, 0, 0], 0.0, atol=1e-6)  # pelvis displacement starts at 0


def test_feature_tensor_handles_padding_and_missing_joints() -> None:
    p = _skeleton(frames=10)
    p[:, :, JOINT_INDEX["ThumbLeft"]] = np.nan  # v1 data: joints never tracked
    p[0, 3, JOINT_INDEX["HandLeft"]] = np.nan  # one lost sample
    valid = np.ones((2, 10), bool)
    valid[1, 6:] = False
    angles = np.random.default_rng(0).normal(size=(2, 10, len(NAO_JOINTS))).astype(np.float32)
    x, names = feature_tensor(RawMaterial(angles, p, valid), "paper14+positions+vel")
    assert x.shape == (2, 10, len(names)) == (2, 10, 2 * (14 + 60))
    assert np.isfinite(x).all() and (x[1, 6:] == 0).all()
    assert_allclose(x[:, :, 0], angles[:, :, NAO_JOINTS.index("LShoulderPitch")] * valid)
    with pytest.raises(DataContractError, match="positions"):
        feature_tensor(RawMaterial(angles, None, valid), "positions")


def test_kfold_fixed_and_odd_even_protocols() -> None:
    groups = np.repeat([f"s{i:02d}" for i in range(1, 11)], 4)
    folds = grouped_kfold(groups, 5, seed=0)
    assert sorted(np.concatenate([f.test for f in folds]).tolist()) == list(range(40))
    for f in folds:
        assert not set(groups[f.test]) & set(groups[np.r_[f.train, f.val]])
        assert len(f.val) and not set(groups[f.val]) & set(groups[f.train])
    fx = fixed_split(groups, ["s01", "s03"], seed=0)
    assert set(groups[np.r_[fx.train, fx.val]]) == {"s01", "s03"} and fx.kind == "fixed"
    assert set(groups[fx.test]) == set(groups) - {"s01", "s03"}
    oe = odd_even_split(groups)
    assert set(groups[oe.test]) == {"s02", "s04", "s06", "s08", "s10"}
    with pytest.raises(DataContractError, match="not subjects"):
        fixed_split(groups, ["s99"])


def test_adults_to_children_from_the_ledger_folders() -> None:
    ledger = pd.DataFrame({
        "recording_id": ["a", "b", "c", "d"],
        "source_path": ["/d/Adults/x.csv", "/d/Adults/y.csv", "/d/Children/z.csv", "/d/other/w.csv"],
    })
    pops = age_groups_from_ledger(ledger)
    assert pops == {"a": "adult", "b": "adult", "c": "child"}
    groups = np.array(["p1", "p2", "p3", "p4"])
    s = Settings()
    split = protocol_splits("adults_to_children", np.zeros(4, int), groups, 0, s,
                            np.array([pops.get(r, "") for r in ledger["recording_id"]]))[0]
    assert split.test.tolist() == [2] and sorted(np.r_[split.train, split.val].tolist()) == [0, 1]


def test_grid_jobs_are_independent_and_complete(tiny) -> None:
    from pipeline.recognition.evaluation import collect_results, evaluation_jobs, run_fit_job

    s = Settings()
    s.training.splits, s.training.seeds, s.training.methods = ["kfold"], [0], ["mlp", "minirocket"]
    s.training.n_folds, s.mlp.hidden_layers, s.minirocket.n_kernels = 2, [8], 840
    s.training.train_subjects = [str(tiny.groups[0])]
    jobs = evaluation_jobs(tiny, s, "tiny")
    assert len(jobs) == (2 + 1) * 2 and {j.split.kind for j in jobs} == {"kfold", "fixed"}
    rows = [r for job in reversed(jobs) for r in run_fit_job(job)]
    runs = collect_results(rows)
    assert len(runs) == 6 and set(runs["split"]) == {"kfold", "fixed"}
    assert (runs["latency_ms"] > 0).all() and (runs["fit_seconds"] > 0).all()
    assert runs.groupby(["split", "fold"])["n_test"].nunique().eq(1).all()
    assert KINECT_V2_JOINTS  # the skeleton vocabulary the features read


def test_method_timings_table() -> None:
    from pipeline.recognition.evaluation import method_timings

    runs = pd.DataFrame({"dataset": "d", "method": ["a", "a", "b"], "feature_set": "paper14",
                         "fit_seconds": [1.0, 3.0, 2.0], "latency_ms": [4.0, 6.0, 1.0]})
    t = method_timings(runs).set_index("method")
    assert t.loc["a", "fit_seconds_median"] == 2.0 and t.loc["a", "latency_ms_median"] == 5.0
    assert t.loc["b", "n_runs"] == 1
