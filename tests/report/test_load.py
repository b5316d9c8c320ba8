"""Reading the inputs: confusion.json layouts, scales, method names."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.errors import DataContractError
from pipeline.report.confusion import ConfusionMatrix, parse_confusion
from pipeline.report.load import percent_scale
from pipeline.report.paper import method_key, optimiser_key

SUMMARY = pd.DataFrame(
    {
        "dataset": ["kg10", "kg10", "utk"],
        "method": ["cnn", "hmm", "cnn"],
        "split": ["subject", "random", "subject"],
    }
)
P = Path("confusion.json")


def test_record_list_layout_sums_seeds():
    rng = np.random.default_rng(0)
    m0, m1 = rng.integers(0, 5, (2, 3, 3))
    recs = [
        {
            "dataset": "kg10",
            "method": "cnn",
            "split": "subject",
            "seed": s,
            "classes": ["a", "b", "c"],
            "matrix": m.tolist(),
        }
        for s, m in enumerate((m0, m1))
    ]
    (cm,) = parse_confusion(recs, SUMMARY, P)
    assert (cm.dataset, cm.method, cm.split, cm.classes, cm.n_matrices) == (
        "kg10",
        "cnn",
        "subject",
        ["a", "b", "c"],
        2,
    )
    assert_allclose(cm.matrix, m0 + m1)


def test_recognition_stage_layout_uses_totals_and_dataset_classes():
    """pipeline.recognition.evaluation's layout: classes per dataset, per-seed runs plus totals."""
    runs = [
        {"method": "cnn", "split": "subject", "seed": s, "matrix": [[s + 1, 0], [1, 2]]}
        for s in range(3)
    ]
    obj = {
        "kg10": {
            "dataset": "kg10",
            "classes": ["wave", "kick"],
            "rows": "true class",
            "columns": "predicted class",
            "runs": runs,
            "totals": [{"method": "cnn", "split": "subject", "matrix": [[6, 0], [3, 6]]}],
        }
    }
    (cm,) = parse_confusion(obj, SUMMARY, P)
    assert (cm.dataset, cm.method, cm.split, cm.classes, cm.n_matrices) == (
        "kg10",
        "cnn",
        "subject",
        ["wave", "kick"],
        1,
    )
    assert_allclose(cm.matrix, [[6, 0], [3, 6]])  # the totals, not totals + runs
    del obj["kg10"]["totals"]
    (cm,) = parse_confusion(obj, SUMMARY, P)
    assert cm.n_matrices == 3
    assert_allclose(cm.matrix, [[6, 0], [3, 6]])


def test_nested_and_joined_key_layouts_match_summary_values():
    mat = [[3, 1], [0, 4]]
    nested = {"kg10": {"hmm": {"random": {"labels": ["x", "y"], "confusion": mat}}}}
    joined = {"matrices": {"kg10/hmm/random": {"classes": ["x", "y"], "matrix": mat}}}
    for obj in (nested, joined):
        (cm,) = parse_confusion(obj, SUMMARY, P)
        assert (cm.dataset, cm.method, cm.split, cm.classes) == (
            "kg10",
            "hmm",
            "random",
            ["x", "y"],
        )


def test_unnamed_fields_become_question_marks_and_classes_indices():
    (cm,) = parse_confusion([{"matrix": [[1, 0], [0, 1]]}], SUMMARY, P)
    assert (cm.dataset, cm.method, cm.split, cm.classes) == ("?", "?", "?", ["0", "1"])


@pytest.mark.parametrize(
    ("rec", "msg"),
    [
        ({"matrix": [[1, 2, 3], [4, 5, 6]]}, "expected square"),
        ({"classes": ["a"], "matrix": [[1, 2], [3, 4]]}, "lists 1 classes"),
        ({"matrix": [["a", "b"], ["c", "d"]]}, "not numeric"),
    ],
)
def test_bad_matrices_raise(rec, msg):
    with pytest.raises(DataContractError, match=msg):
        parse_confusion([rec], SUMMARY, P)


def test_row_normalised_keeps_empty_rows_zero():
    cm = ConfusionMatrix("d", "m", "s", ["a", "b"], np.array([[2.0, 6.0], [0.0, 0.0]]))
    assert_allclose(cm.row_normalised(), [[0.25, 0.75], [0.0, 0.0]])


def test_percent_scale():
    assert percent_scale(np.array([0.2, 0.99, np.nan])) == 100.0
    assert percent_scale(np.array([20.0, 99.0])) == 1.0
    assert percent_scale(np.array([])) == 100.0


@pytest.mark.parametrize(
    ("name", "key"),
    [
        ("cnn", "cnn"),
        ("1D-CNN", "cnn"),
        ("MLP", "mlp"),
        ("nn", "mlp"),
        ("hmm", "hmm"),
        ("svm", "svm"),
    ],
)
def test_method_key(name, key):
    assert method_key(name) == key


def test_optimiser_key():
    assert [optimiser_key(n) for n in ("SGD + momentum", "AdaMax", "adam")] == [
        "sgd",
        "adamax",
        "adam",
    ]
