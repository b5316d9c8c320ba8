"""Evaluation protocols by name: the splits of one protocol for one seed.

=====================  ==================================================================
``random``             the paper's stratified 60 / 20 / 20 split of the recordings
``subject``            about 60 / 20 / 20 % of the subjects
``kfold``              subject-grouped k-fold (``training.n_folds``, default 5)
``loso``               leave one subject out
``fixed``              train on ``training.train_subjects``, test on all other subjects
``odd_even``           odd-numbered subjects train, even test (UTKinect's cross-subject)
``adults_to_children`` train on adults, test on children (Kinder-Gator's age groups)
=====================  ==================================================================

The subject protocols draw their validation part from the training subjects.
"""

from __future__ import annotations

from pathlib import PurePath
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import DataContractError
from pipeline.recognition.splits import (
    SPLIT_KINDS,
    Split,
    fixed_split,
    group_transfer_split,
    grouped_kfold,
    leave_one_subject_out,
    make_split,
    odd_even_split,
)

#: Folder names of the Kinder-Gator age groups → population label.
AGE_FOLDERS = {"adults": "adult", "children": "child"}


def age_groups_from_ledger(ledger: pd.DataFrame) -> dict[str, str]:
    """recording_id → ``"adult"`` / ``"child"`` where the ledger tells.

    Uses an ``age_group`` column when the ledger has one, else the Kinder-Gator
    ``Adults/`` / ``Children/`` folder in ``source_path``. Recordings with neither are left out.
    """
    out: dict[str, str] = {}
    has_col = "age_group" in ledger.columns
    for rid, path, age in zip(
        ledger["recording_id"].astype(str),
        ledger.get("source_path", pd.Series([""] * len(ledger))).astype(str),
        ledger["age_group"].astype(str) if has_col else [""] * len(ledger),
        strict=True,
    ):
        folders = [AGE_FOLDERS.get(p.lower()) for p in PurePath(path).parts]
        label = age if age and age not in ("nan", "None") else next((f for f in folders if f), "")
        if label:
            out[rid] = label
    return out


def protocols_for(settings: Any) -> list[str]:
    """List the protocols a run evaluates: ``training.splits`` (+ ``fixed`` with train_subjects)."""
    kinds = list(settings.training.splits)
    if getattr(settings.training, "train_subjects", None) and "fixed" not in kinds:
        kinds.append("fixed")
    bad = [k for k in kinds if k not in SPLIT_KINDS]
    if bad:
        raise DataContractError(f"unknown protocol(s) {bad} (expected some of {SPLIT_KINDS})")
    return kinds


def protocol_splits(
    kind: str,
    y: np.ndarray,
    groups: np.ndarray,
    seed: int,
    settings: Any,
    populations: np.ndarray | None = None,
) -> list[Split]:
    """Every split of protocol ``kind`` for ``seed``.

    Raises
    ------
    DataContractError
        The protocol cannot be drawn on this data (too few subjects, no age groups,
        no ``training.train_subjects`` for ``fixed``, ...).
    """
    t = settings.training
    val = float(getattr(t, "val_fraction", 0.15))
    if kind in ("random", "subject"):
        return [make_split(kind, y, groups, seed)]
    if kind == "kfold":
        return grouped_kfold(groups, int(getattr(t, "n_folds", 5)), seed, val)
    if kind == "loso":
        return leave_one_subject_out(groups, seed, val)
    if kind == "fixed":
        subjects = list(getattr(t, "train_subjects", []) or [])
        if not subjects:
            raise DataContractError("the fixed protocol needs training.train_subjects")
        return [fixed_split(groups, subjects, seed, val)]
    if kind == "odd_even":
        return [odd_even_split(groups, seed, val)]
    if kind == "adults_to_children":
        if populations is None or not len(populations):
            raise DataContractError("adults → children needs age groups (Kinder-Gator metadata)")
        return [group_transfer_split(groups, populations, "adult", "child", seed, val)]
    raise DataContractError(f"unknown protocol {kind!r} (expected one of {SPLIT_KINDS})")
