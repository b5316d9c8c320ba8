"""Confusion matrices of ``confusion.json``: the layouts it may have, summed over seeds."""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import DataContractError


@dataclass
class ConfusionMatrix:
    """One confusion matrix (counts, summed over seeds) of ``confusion.json``.

    Attributes
    ----------
    dataset, method, split : str
        Which evaluation it belongs to ("?" where the file does not say).
    classes : list of str
        Class names, the order of rows (true) and columns (predicted).
    matrix : ndarray, shape (n_classes, n_classes)
        Counts (or whatever the file holds), true class × predicted class.
    n_matrices : int
        How many matrices of the file (e.g. one per seed) were summed.
    """

    dataset: str
    method: str
    split: str
    classes: list[str]
    matrix: np.ndarray
    n_matrices: int = 1
    #: Feature set of the evaluation (files before feature sets: "paper14").
    feature_set: str = "paper14"

    def row_normalised(self) -> np.ndarray:
        """Rows divided by their sums (a row that sums to 0 stays 0)."""
        m = np.asarray(self.matrix, dtype=float)
        sums = m.sum(axis=1, keepdims=True)
        return np.divide(m, sums, out=np.zeros_like(m), where=sums > 0)


_MATRIX_KEYS = ("matrix", "confusion", "counts", "confusion_matrix")
_CLASS_KEYS = ("classes", "labels", "class_names")
_IDENT = ("dataset", "method", "split")


def _is_matrix(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(r, list) for r in value)


def _iter_matrix_objects(
    obj: Any, keys: tuple[str, ...] = (), context: dict[str, Any] | None = None
) -> Iterator[tuple[tuple[str, ...], dict, dict[str, Any]]]:
    """Yield (enclosing keys, object, inherited context) for every JSON object holding a matrix.

    The context carries ``dataset`` / ``method`` / ``split`` / ``classes`` from enclosing
    objects. An object with a ``totals`` list is read from its totals only (its per-seed
    ``runs`` would count every prediction twice).
    """
    ctx = dict(context or {})
    if isinstance(obj, dict):
        for f in _IDENT:
            if isinstance(obj.get(f), str | int) and not isinstance(obj.get(f), bool):
                ctx[f] = str(obj[f])
        classes = next((obj[k] for k in _CLASS_KEYS if isinstance(obj.get(k), list)), None)
        if classes is not None:
            ctx["classes"] = classes
        if any(_is_matrix(obj.get(k)) for k in _MATRIX_KEYS):
            yield keys, obj, ctx
            return
        items = [("totals", obj["totals"])] if isinstance(obj.get("totals"), list) else obj.items()
        for k, v in items:
            yield from _iter_matrix_objects(v, (*keys, str(k)), ctx)
    elif isinstance(obj, list):
        for v in obj:
            yield from _iter_matrix_objects(v, keys, ctx)


def parse_confusion(obj: Any, summary: pd.DataFrame, path: Path) -> list[ConfusionMatrix]:
    """Turn ``confusion.json`` into one matrix per (dataset, method, split), summed over seeds.

    The recognition stage writes ``{<dataset>: {dataset, classes, rows, columns,
    runs: [{method, split, seed, matrix}], totals: [{method, split, matrix}]}}``
    (``totals`` already summed over seeds; they are used and ``runs`` ignored). Other
    usual layouts are accepted too: a list of records ``{dataset, method, split,
    [seed], classes, matrix}``, or objects nested by dataset / method / split (/ seed);
    ``labels`` / ``confusion`` / ``counts`` are accepted spellings. Fields are taken
    from the record, else from an enclosing object, else by matching the enclosing
    keys against the values of ``summary.csv`` ("?" when nothing says).

    Raises
    ------
    DataContractError
        A matrix that is not numeric, not square, or does not match its class list.
    """
    known = {f: set(summary[f].astype(str)) for f in _IDENT}
    groups: dict[tuple[str, str, str, tuple[str, ...]], ConfusionMatrix] = {}
    for keys, rec, ctx in _iter_matrix_objects(obj):
        mat_raw = next(rec[k] for k in _MATRIX_KEYS if _is_matrix(rec.get(k)))
        try:
            mat = np.asarray(mat_raw, dtype=float)
        except (TypeError, ValueError):
            raise DataContractError(f"{path}: a confusion matrix is not numeric") from None
        if mat.ndim != 2 or mat.shape[0] != mat.shape[1]:
            raise DataContractError(
                f"{path}: a confusion matrix has shape {mat.shape}, expected square"
            )
        classes_raw = ctx.get("classes")
        classes = (
            [str(c) for c in classes_raw]
            if classes_raw is not None
            else [str(i) for i in range(len(mat))]
        )
        if len(classes) != len(mat):
            raise DataContractError(
                f"{path}: a confusion matrix is {mat.shape[0]}×{mat.shape[0]} but lists {len(classes)} classes"
            )
        tokens = [t for k in keys for t in re.split(r"[/|:]", k) if t]
        ident: dict[str, str] = {}
        for f in _IDENT:
            match = ctx.get(f) or next((t for t in tokens if t in known[f]), None)
            if match is None and len(known[f]) == 1:
                match = next(iter(known[f]))
            ident[f] = match if match is not None else "?"
        fs = str(rec.get("feature_set") or ctx.get("feature_set") or "paper14")
        gkey = (ident["dataset"], ident["method"], ident["split"], fs, tuple(classes))
        if gkey in groups:
            g = groups[gkey]
            g.matrix = g.matrix + mat
            g.n_matrices += 1
        else:
            groups[gkey] = ConfusionMatrix(*gkey[:3], classes=classes, matrix=mat, feature_set=fs)
    return [groups[k] for k in sorted(groups)]


def best_model_matrices(matrices: list[ConfusionMatrix], summary: pd.DataFrame) -> list[ConfusionMatrix]:
    """Per (dataset, split): the matrix of the method × feature set with the best mean accuracy.

    Matrices that ``summary.csv`` has no accuracy for are kept only where nothing better is known.
    """
    acc = summary[summary["metric"].astype(str) == "accuracy"].copy()
    if "feature_set" not in acc:
        acc["feature_set"] = "paper14"
    score = {
        (str(d), str(m), str(sp), str(f)): float(v)
        for d, m, sp, f, v in zip(acc["dataset"], acc["method"], acc["split"], acc["feature_set"],
                                  acc["mean"], strict=True)
    }  # fmt: skip
    best: dict[tuple[str, str], ConfusionMatrix] = {}
    for cm in matrices:
        key = (cm.dataset, cm.split)
        s = score.get((cm.dataset, cm.method, cm.split, cm.feature_set), -np.inf)
        old = best.get(key)
        if old is None or s > score.get((old.dataset, old.method, old.split, old.feature_set), -np.inf):
            best[key] = cm
    return [best[k] for k in sorted(best)]
