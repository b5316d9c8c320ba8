"""Classification figures of the paper's Fig. 9, and their confidence intervals.

From the confusion matrix ``cm`` (rows: true class, columns: predicted class),
per class ``c`` (scikit-learn's metrics; specificity from the matrix): TP = cm[c, c], FP = column sum − TP, FN = row sum − TP,
TN = total − TP − FP − FN, and

* precision   = TP / (TP + FP)
* sensitivity = TP / (TP + FN)   (recall)
* specificity = TN / (TN + FP)
* F1          = 2 · precision · sensitivity / (precision + sensitivity)

A ratio with a zero denominator is 0 (scikit-learn's ``zero_division=0``). Macro
figures average over the classes present in the true labels (support > 0).
Headline figures are the mean ± a 95 % confidence interval of the mean over
seeds, from Student's t-distribution with n − 1 degrees of freedom.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats
from sklearn import metrics as skm

from pipeline.layout import METRIC_COLUMNS

#: The headline metrics (the catalogue's ``runs.csv`` metric columns).
METRIC_NAMES: tuple[str, ...] = METRIC_COLUMNS


def confusion_matrix(y_true: Any, y_pred: Any, n_classes: int) -> np.ndarray:
    """Count (true, predicted) class pairs (``sklearn.metrics.confusion_matrix``).

    Parameters
    ----------
    y_true, y_pred : array-like of int, shape (n,)
        Class indices in ``[0, n_classes)``.
    n_classes : int

    Returns
    -------
    ndarray of int64, shape (n_classes, n_classes)
        ``cm[i, j]`` = number of items of true class i predicted as j.
    """
    y_true = np.asarray(y_true, dtype=np.int64)
    y_pred = np.asarray(y_pred, dtype=np.int64)
    if y_true.shape != y_pred.shape:
        raise ValueError(f"y_true {y_true.shape} and y_pred {y_pred.shape} differ in shape")
    if y_true.size == 0:
        return np.zeros((n_classes, n_classes), dtype=np.int64)
    return skm.confusion_matrix(y_true, y_pred, labels=np.arange(n_classes)).astype(np.int64)


def per_class_metrics(cm: np.ndarray) -> dict[str, np.ndarray]:
    """Precision, sensitivity, specificity, F1 and support of each class.

    Precision, recall (sensitivity), F1 and support are scikit-learn's
    ``precision_recall_fscore_support`` (``zero_division=0``) of the matrix's items;
    specificity (which scikit-learn lacks) is TN / (TN + FP) from the matrix.

    Parameters
    ----------
    cm : ndarray, shape (n_classes, n_classes)

    Returns
    -------
    dict of str → ndarray, shape (n_classes,)
        ``precision``, ``sensitivity``, ``specificity``, ``f1`` (float) and ``support`` (int).
    """
    cm = np.asarray(cm, dtype=np.int64)
    k = cm.shape[0]
    true, pred = np.divmod(np.repeat(np.arange(k * k), cm.ravel()), k)
    precision, recall, f1, support = skm.precision_recall_fscore_support(
        true, pred, labels=np.arange(k), zero_division=0
    ) if true.size else (np.zeros(k),) * 3 + (np.zeros(k, dtype=np.int64),)
    tp = np.diag(cm).astype(np.float64)
    fp = cm.sum(axis=0) - tp
    tn = cm.sum() - cm.sum(axis=1) - fp
    den = tn + fp
    specificity = np.divide(tn, den, out=np.zeros(k), where=den > 0)
    return {
        "precision": np.asarray(precision, dtype=np.float64),
        "sensitivity": np.asarray(recall, dtype=np.float64),
        "specificity": specificity,
        "f1": np.asarray(f1, dtype=np.float64),
        "support": np.asarray(support, dtype=np.int64),
    }


def summary_metrics(cm: np.ndarray) -> dict[str, float]:
    """Accuracy and the macro averages of :func:`per_class_metrics`.

    Returns
    -------
    dict with the keys of :data:`METRIC_NAMES`
    """
    cm = np.asarray(cm)
    per = per_class_metrics(cm)
    present = per["support"] > 0
    total = cm.sum()
    out = {"accuracy": float(np.trace(cm) / total) if total else 0.0}
    for name in ("precision", "sensitivity", "specificity", "f1"):
        out[f"{name}_macro"] = float(per[name][present].mean()) if present.any() else 0.0
    return out


def classification_metrics(y_true: Any, y_pred: Any, n_classes: int) -> dict[str, Any]:
    """Summary figures, per-class figures and the confusion matrix of one prediction.

    Returns
    -------
    dict
        The :data:`METRIC_NAMES` floats, ``per_class`` (dict of arrays) and
        ``confusion`` (ndarray, shape (n_classes, n_classes)).
    """
    cm = confusion_matrix(y_true, y_pred, n_classes)
    return {**summary_metrics(cm), "per_class": per_class_metrics(cm), "confusion": cm}


def mean_ci95(values: Any) -> tuple[float, float, float]:
    """Mean and 95 % confidence interval of the mean (t-distribution).

    Parameters
    ----------
    values : array-like, shape (n,)
        One figure per seed.

    Returns
    -------
    (mean, low, high) : tuple of float
        With a single value, or values that are all equal, ``low == high == mean``.
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    mean = float(v.mean())
    if len(v) < 2:
        return mean, mean, mean
    half = float(stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v)))
    return mean, mean - half, mean + half
