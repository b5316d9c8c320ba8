"""The library stage's inputs, assembled from a dataset's processed data and models.

:func:`library_inputs` reads the CNN's predictions (the candidates), the candidates'
mapped angles, the balance stage's results (re-used, not recomputed) and, lazily, the
human skeletons the fidelity figures need; :func:`pipeline.library.build.build_library`
takes them as they are.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.ingest.sources import read_items
from pipeline.layout import ITEMS_FILE, PREDICTIONS_FILE


class LazyPositions(Mapping[str, np.ndarray]):
    """recording_id → resampled human skeleton (n, 25, 3), loaded on first access.

    The library needs the human skeleton only for the WBF/LLF fidelity of the chosen
    entries, so the raw files are re-read and resampled just for those.
    """

    def __init__(self, items: Mapping[str, Any], settings: Settings) -> None:
        self._items = dict(items)
        self._settings = settings
        self._cache: dict[str, np.ndarray] = {}

    def __getitem__(self, rid: str) -> np.ndarray:
        if rid not in self._cache:
            from pipeline.ingest.sources import load_item
            from pipeline.preprocess.interpolate import resample_recording

            rec = load_item(self._items[rid], self._settings.ingest)
            p = self._settings.preprocess
            resampled, _ = resample_recording(rec, p.sample_rate_hz, p.inferred, p.max_gap_s)
            self._cache[rid] = resampled.positions
        return self._cache[rid]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)


def library_candidates(predictions: pd.DataFrame, ledger: pd.DataFrame) -> pd.DataFrame:
    """Candidate table from the CNN's per-recording predictions.

    Returns columns ``recording_id, motion, subject, confidence`` (CNN probability of
    the true class), ``correct`` (predicted == true), ``part`` (train/val/test of the
    final model's split).
    """
    cnn = predictions[predictions["method"] == "cnn"].copy()
    if cnn.empty:
        raise DataContractError("no CNN predictions found: run the train flow first")
    classes = [c.removeprefix("proba_") for c in cnn.columns if c.startswith("proba_")]
    proba = cnn[[f"proba_{c}" for c in classes]].to_numpy(dtype=np.float64)
    column = pd.Index(classes).get_indexer(cnn["true"].astype(str))
    if (column < 0).any():
        raise DataContractError(f"{PREDICTIONS_FILE} has a true class without a proba_<class> column")
    true_proba = proba[np.arange(len(cnn)), column]
    subjects = ledger.set_index("recording_id")["subject"].astype(str)
    return pd.DataFrame({
        "recording_id": cnn["recording_id"].astype(str).to_numpy(),
        "motion": cnn["true"].astype(str).to_numpy(),
        "subject": cnn["recording_id"].map(subjects).to_numpy(),
        "confidence": true_proba,
        "correct": (cnn["pred"] == cnn["true"]).to_numpy(),
        "part": cnn["part"].to_numpy(),
    })  # fmt: skip


class LibraryInputs(NamedTuple):
    """What :func:`~pipeline.library.build.build_library` takes besides the settings.

    Attributes
    ----------
    angles : dict recording_id → DataFrame
        The candidates' mapped angles, in frame order.
    candidates : DataFrame
        :func:`library_candidates`.
    synthetic : bool
        The dataset is synthetic.
    positions_by_recording : LazyPositions or None
        The human skeletons (None when the ingest items are not there).
    balanced_by_recording : dict recording_id → (balanced frames, balance report)
        The balance stage's results for the candidates that have them.
    """

    angles: dict[str, pd.DataFrame]
    candidates: pd.DataFrame
    synthetic: bool
    positions_by_recording: LazyPositions | None
    balanced_by_recording: dict[str, tuple[pd.DataFrame, pd.DataFrame]]


def library_inputs(settings: Settings, processed_dir: str | Path, models_dir: str | Path) -> LibraryInputs:
    """Read the library stage's inputs of one dataset (module docstring)."""
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles

    processed = Path(processed_dir)
    pred_path = layout.predictions(models_dir)
    if not pred_path.is_file():
        raise DataContractError(f"{pred_path} not found: run the train flow first")
    ledger = read_ledger(layout.ProcessedLayout(processed).ledger)
    candidates = library_candidates(pd.read_csv(pred_path), ledger)
    frames = read_angles(layout.ProcessedLayout(processed).angles, recording_ids=list(candidates["recording_id"]))
    angles = {rid: g.sort_values("frame").reset_index(drop=True) for rid, g in frames.groupby("recording_id")}
    balanced_by_recording: dict[str, tuple[pd.DataFrame, pd.DataFrame]] = {}
    bal_path, rep_path = layout.ProcessedLayout(processed).balanced, layout.ProcessedLayout(processed).balance_frames
    if bal_path.is_file() and rep_path.is_file():
        bal, rep = pd.read_parquet(bal_path), pd.read_parquet(rep_path)
        rep_groups = dict(list(rep.groupby("recording_id")))
        for rid, g in bal.groupby("recording_id"):
            if rid in angles and rid in rep_groups:
                balanced_by_recording[rid] = (
                    g.sort_values("frame").reset_index(drop=True),
                    rep_groups[rid].reset_index(drop=True),
                )
    synthetic = bool((ledger["source"].astype(str) == "synthetic").any())
    items_path = processed / ITEMS_FILE
    positions = (
        LazyPositions({k: v for k, v in read_items(items_path).items() if k in angles}, settings)
        if items_path.is_file()
        else None
    )
    return LibraryInputs(angles, candidates, synthetic, positions, balanced_by_recording)
