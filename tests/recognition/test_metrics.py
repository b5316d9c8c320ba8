"""Metrics against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.recognition.metrics import (
    classification_metrics,
    confusion_matrix,
    mean_ci95,
    per_class_metrics,
    summary_metrics,
)

# 3 classes, 10 items. Rows true, columns predicted.
CM = np.array([[3, 1, 0], [0, 2, 1], [1, 0, 2]])


def test_confusion_matrix_counts() -> None:
    y_true = [0, 0, 0, 0, 1, 1, 1, 2, 2, 2]
    y_pred = [0, 0, 0, 1, 1, 1, 2, 0, 2, 2]
    np.testing.assert_array_equal(confusion_matrix(y_true, y_pred, 3), CM)


def test_per_class_by_hand() -> None:
    m = per_class_metrics(CM)
    # class 0: TP 3, FP 1, FN 1, TN 5; class 1: TP 2, FP 1, FN 1, TN 6; class 2: TP 2, FP 1, FN 1, TN 6
    np.testing.assert_allclose(m["precision"], [3 / 4, 2 / 3, 2 / 3])
    np.testing.assert_allclose(m["sensitivity"], [3 / 4, 2 / 3, 2 / 3])
    np.testing.assert_allclose(m["specificity"], [5 / 6, 6 / 7, 6 / 7])
    np.testing.assert_allclose(m["f1"], [3 / 4, 2 / 3, 2 / 3])
    np.testing.assert_array_equal(m["support"], [4, 3, 3])


def test_asymmetric_matrix_by_hand() -> None:
    cm = np.array([[5, 0], [3, 2]])
    m = per_class_metrics(cm)
    np.testing.assert_allclose(m["precision"], [5 / 8, 1.0])
    np.testing.assert_allclose(m["sensitivity"], [1.0, 2 / 5])
    np.testing.assert_allclose(m["specificity"], [2 / 5, 1.0])
    np.testing.assert_allclose(m["f1"], [2 * (5 / 8) / (5 / 8 + 1), 2 * 0.4 / 1.4])
    s = summary_metrics(cm)
    assert s["accuracy"] == pytest.approx(0.7)
    assert s["sensitivity_macro"] == pytest.approx(0.7)
    assert s["precision_macro"] == pytest.approx((5 / 8 + 1) / 2)


def test_never_predicted_class_and_absent_class() -> None:
    # class 2 is absent from the truth: left out of the macro averages.
    m = classification_metrics([0, 0, 1, 1], [0, 0, 0, 1], 3)
    assert m["per_class"]["precision"][2] == 0.0
    assert m["sensitivity_macro"] == pytest.approx((1 + 0.5) / 2)
    assert m["confusion"].shape == (3, 3)


def test_mean_ci95_t_distribution() -> None:
    v = [0.90, 0.92, 0.94, 0.96, 0.98]
    mean, low, high = mean_ci95(v)
    half = 2.7764451051977987 * np.std(v, ddof=1) / np.sqrt(5)  # t(0.975, 4)
    assert mean == pytest.approx(0.94)
    assert (low, high) == pytest.approx((0.94 - half, 0.94 + half))
    assert mean_ci95([0.5]) == (0.5, 0.5, 0.5)


def test_sklearn_metrics_reproduce_the_hand_written_formulas() -> None:
    """The scikit-learn based figures equal the former hand-written TP/FP/FN/TN ones."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        k = int(rng.integers(2, 7))
        y_true, y_pred = rng.integers(0, k, 60), rng.integers(0, k, 60)
        cm = confusion_matrix(y_true, y_pred, k)
        ref = np.zeros((k, k), int)
        np.add.at(ref, (y_true, y_pred), 1)
        np.testing.assert_array_equal(cm, ref)
        tp = np.diag(ref).astype(float)
        fp, fn = ref.sum(0) - tp, ref.sum(1) - tp
        tn = ref.sum() - tp - fp - fn
        with np.errstate(all="ignore"):
            prec = np.nan_to_num(tp / (tp + fp))
            sens = np.nan_to_num(tp / (tp + fn))
            f1 = np.nan_to_num(2 * prec * sens / (prec + sens))
            spec = np.nan_to_num(tn / (tn + fp))
        m = per_class_metrics(cm)
        for name, want in (("precision", prec), ("sensitivity", sens), ("f1", f1), ("specificity", spec)):
            np.testing.assert_allclose(m[name], want, atol=1e-12)
