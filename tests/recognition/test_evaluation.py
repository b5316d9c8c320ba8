"""evaluate_methods, train_final_models, predict_dataset and run_experiments on tiny data."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.recognition.base import load_classifier
from pipeline.recognition.evaluation import (
    HISTORY_COLUMNS,
    PER_CLASS_COLUMNS,
    RUNS_COLUMNS,
    SUMMARY_COLUMNS,
    evaluate_methods,
    predict_dataset,
    train_final_models,
)
from pipeline.recognition.experiments import EXPERIMENT_COLUMNS, run_experiments
from pipeline.recognition.metrics import METRIC_NAMES
from tests.recognition.synthetic import make_motion_tensors


def _settings(epochs: int = 4) -> Settings:
    s = Settings()
    s.training.epochs = epochs
    s.training.batch_size = 8
    s.training.learning_rate = 2e-3
    s.training.patience = 0
    s.training.seeds = [0, 1]
    s.training.splits = ["subject", "random"]
    s.training.methods = ["cnn", "hmm", "mlp"]
    s.training.experiment_epochs = 2
    s.hmm.n_states, s.hmm.n_iter = 3, 5
    s.mlp.hidden_layers, s.mlp.max_iter = [16], 200
    return s


@pytest.fixture(scope="module")
def evaluated(tiny, tmp_path_factory):
    out = tmp_path_factory.mktemp("metrics")
    lines: list[str] = []
    result = evaluate_methods(tiny, _settings(), out, "tiny", progress=lines.append)
    return out, result, lines


def test_metric_files_follow_the_contract(evaluated) -> None:
    out, result, _ = evaluated
    runs = pd.read_csv(out / "runs.csv")
    assert tuple(runs.columns) == RUNS_COLUMNS
    assert len(runs) == 2 * 2 * 3
    assert set(runs["dataset"]) == {"tiny"}
    assert set(runs["method"]) == {"cnn", "hmm", "mlp"} and set(runs["seed"]) == {0, 1}
    summary = pd.read_csv(out / "summary.csv")
    assert tuple(summary.columns) == SUMMARY_COLUMNS
    assert len(summary) == 3 * 2 * len(METRIC_NAMES)
    assert (summary["n_seeds"] == 2).all()
    assert (summary["ci95_low"] <= summary["mean"]).all() and (
        summary["mean"] <= summary["ci95_high"]
    ).all()
    per_class = pd.read_csv(out / "per_class.csv")
    assert tuple(per_class.columns) == PER_CLASS_COLUMNS and len(per_class) == 12 * 3
    history = pd.read_csv(out / "history.csv")
    assert tuple(history.columns) == HISTORY_COLUMNS
    assert len(history) == 2 * 2 * 4 and set(history["dataset"]) == {"tiny"}
    conf = json.loads((out / "confusion.json").read_text())["tiny"]
    assert conf["dataset"] == "tiny" and conf["classes"] == ["motion_a", "motion_b", "motion_c"]
    assert len(conf["runs"]) == 12 and len(conf["totals"]) == 6
    for run in conf["runs"]:
        row = runs[
            (runs.method == run["method"])
            & (runs.split == run["split"])
            & (runs.seed == run["seed"])
        ]
        assert np.sum(run["matrix"]) == int(row["n_test"].iloc[0])
        assert np.trace(run["matrix"]) / np.sum(run["matrix"]) == pytest.approx(
            row["accuracy"].iloc[0]
        )
    assert result["splits"] == ["subject", "random"] and result["skipped"] == []


def test_every_method_gets_the_same_split(evaluated) -> None:
    out, _, _ = evaluated
    runs = pd.read_csv(out / "runs.csv")
    sizes = runs.groupby(["split", "seed"])[["n_train", "n_val", "n_test"]].nunique()
    assert (sizes == 1).all().all()


def test_baselines_beat_chance_on_separable_data(evaluated) -> None:
    out, _, lines = evaluated
    runs = pd.read_csv(out / "runs.csv")
    assert runs[runs.method != "cnn"]["accuracy"].min() >= 0.8
    assert any(line.startswith("[tiny subject seed 0 fold 0 cnn paper14] epoch 1/4") for line in lines)


def test_subject_split_skipped_with_a_reason(tmp_path) -> None:
    d = make_motion_tensors(n_per_class=6, n_subjects=2)
    s = _settings(epochs=1)
    s.training.seeds = [0]
    result = evaluate_methods(d, s, tmp_path, "two-subjects", methods=("mlp",), progress=None)
    assert result["splits"] == ["random"]
    assert "3 subjects" in result["skipped"][0]["reason"]
    assert set(pd.read_csv(tmp_path / "runs.csv")["split"]) == {"random"}


def test_final_models_saved_and_predict_dataset(tiny, tmp_path) -> None:
    s = _settings(epochs=6)
    result = train_final_models(tiny, s, tmp_path, "tiny", progress=None)
    pred = result["predictions"]
    assert set(pred["method"]) == {"cnn", "hmm", "mlp"}
    assert len(pred) == 3 * len(tiny.y)
    assert set(pred["part"]) == {"train", "val", "test"}
    assert (tmp_path / "predictions.csv").is_file()
    for method in ("cnn", "hmm", "mlp"):
        meta = json.loads((tmp_path / method / "model.json").read_text())
        assert meta["extra"]["dataset"] == "tiny" and meta["seed"] == s.seed
        assert meta["metrics"]["test"]["n_test"] == result["split"]["n_test"]
        labels, proba = predict_dataset(tmp_path / method, tiny)
        mine = pred[pred.method == method]
        np.testing.assert_array_equal(labels, mine["pred"].to_numpy())
        np.testing.assert_allclose(proba.max(axis=1), mine["confidence"].to_numpy(), rtol=1e-6)
        model = load_classifier(tmp_path / method)
        assert meta["classes"] == model.classes_.tolist()


def test_predict_dataset_checks_features(tiny, tmp_path) -> None:
    train_final_models(tiny, _settings(), tmp_path, "tiny", methods=("mlp",), progress=None)
    other = make_motion_tensors(n_per_class=2)
    other.feature_names = list(reversed(other.feature_names))
    with pytest.raises(DataContractError, match="features"):
        predict_dataset(tmp_path / "mlp", other)
    other = make_motion_tensors(n_per_class=2, pad_mode="pre")
    with pytest.raises(DataContractError, match="padd"):
        predict_dataset(tmp_path / "mlp", other)


def test_experiments_csv(tiny, tmp_path) -> None:
    grid = {"kernel_size": [3, 12], "optimizer": ["sgd"], "hmm_grid": [(3, 8)]}
    result = run_experiments(
        tiny, _settings(), tmp_path, "tiny", grid=grid, seeds=[0, 1], progress=None
    )
    df = pd.read_csv(tmp_path / "experiments.csv")
    assert tuple(df.columns) == EXPERIMENT_COLUMNS
    assert len(df) == 2 * 4 and set(df["dataset"]) == {"tiny"}
    assert set(df["value"].astype(str)) == {"3", "12", "sgd", "3x8"}
    # kernel 12 does not fit 60 frames: recorded, not dropped.
    bad = df[(df.experiment == "kernel_size") & (df.value.astype(str) == "12")]
    assert bad["test_accuracy"].isna().all() and len(result["failed"]) == 2
    good = df[df.experiment == "optimizer"]
    assert (good["epochs_run"] == 2).all() and good["train_accuracy"].between(0, 1).all()
    assert df[df.experiment == "hmm_grid"]["test_accuracy"].min() >= 0.8
