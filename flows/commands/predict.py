"""``kinect-nao predict FILE``: recognise the motion of one raw recording with a saved model.

Runs the same preprocessing as the flows (ingest validation → cubic spline → NAO
mapping → Savitzky-Golay → the model's feature set → zero padding) on one file
(canonical CSV, Kinder-Gator CSV, IRDS txt or UTKinect joints file) and prints the
predicted motion and the class probabilities. The model is the dataset's best one
(``models/<dataset>/best.json``, written by the train flow from the evaluation), the one
named with ``--method``, or the folder given with ``--model``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from flows.commands._common import SOURCES, settings_from
from pipeline.config import Settings
from pipeline.errors import PipelineError
from pipeline.recording import Recording


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao predict``."""
    parser.add_argument("file", help="one raw recording")
    parser.add_argument("--model", default=None, help="saved model folder (default: the dataset's best)")
    parser.add_argument("--method", default=None, help="method whose saved model to use (default: the best one)")
    parser.add_argument("--dataset", default="synthetic", help="dataset whose models to use (default: synthetic)")
    parser.add_argument("--source", choices=SOURCES, default=None, help="file format (default: detected)")
    parser.add_argument("--top", type=int, default=5, help="how many classes to list (default 5)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")


def model_folder(models_dir: Path, dataset: str, method: str | None) -> Path:
    """``models/<dataset>/<method>``: the named method, else ``best.json``'s, else ``cnn``."""
    from pipeline.layout import BEST_MODEL_FILE

    root = models_dir / dataset
    if method is None and (root / BEST_MODEL_FILE).is_file():
        method = json.loads((root / BEST_MODEL_FILE).read_text())["method"]
    return root / (method or "cnn")


def recording_tensor(
    rec: Recording, frames: pd.DataFrame, settings: Settings, feature_set: str, pad_mode: str
) -> tuple[np.ndarray, np.ndarray, str]:
    """Build the (1, length, F) input of one preprocessed recording in ``feature_set``, and a note."""
    from pipeline.preprocess.features import needs_positions
    from pipeline.preprocess.interpolate import resample_recording
    from pipeline.preprocess.tensors import build_tensors, skeleton_columns

    skeleton = None
    if needs_positions(feature_set):
        p = settings.preprocess
        res, _ = resample_recording(rec, p.sample_rate_hz, p.inferred, p.max_gap_s)
        xyz = np.where(res.valid[..., None], res.positions, np.nan).reshape(res.n_frames, -1)
        skeleton = pd.DataFrame(xyz.astype(np.float32), columns=skeleton_columns())
        skeleton.insert(0, "frame", np.arange(res.n_frames, dtype=np.int32))
        skeleton.insert(0, "recording_id", rec.recording_id)
    t = settings.tensors.model_copy(update={"feature_set": feature_set, "pad_mode": pad_mode})
    rid = str(frames["recording_id"].iloc[0])
    ds = build_tensors(frames, {rid: "?"}, {rid: "?"}, t, skeleton_df=skeleton)
    note = f"{len(frames)} frames time-normalised to {ds.pad_length}" if ds.n_long else ""
    return ds.X, ds.lengths, note


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao predict``; returns the exit status."""
    from pipeline.ingest.sources import read_recording_file
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.recognition.base import load_classifier

    settings = settings_from(args)
    models_dir = Path(settings.paths.models_dir)
    model_dir = Path(args.model) if args.model else model_folder(models_dir, args.dataset, args.method)
    if not model_dir.exists():
        raise PipelineError(f"no saved model at {model_dir}: run `kinect-nao run` (or `kinect-nao train`) first")
    path = Path(args.file)
    if not path.is_file():
        raise PipelineError(f"{path}: file not found")
    rec = read_recording_file(path, args.source, settings.ingest)
    frames, quality = preprocess_recording(rec, settings.preprocess)
    model = load_classifier(model_dir)
    extra = getattr(model, "metadata_", {}).get("extra", {})
    feature_set = extra.get("feature_set", settings.tensors.feature_set)
    pad_mode = extra.get("pad_mode") or getattr(model, "pad_mode", None) or settings.tensors.pad_mode
    X, lengths, note = recording_tensor(rec, frames, settings, feature_set, pad_mode)
    proba = model.predict_proba(X, lengths)[0]
    classes = [str(c) for c in model.classes_]
    order = np.argsort(-proba)
    result = {
        "file": str(path),
        "predicted": classes[int(order[0])],
        "probabilities": {classes[i]: float(proba[i]) for i in order},
        "n_frames": int(len(frames)),
        "model": str(model_dir),
        "method": model.estimator_name,
        "feature_set": feature_set,
        "note": note,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{path.name}: {result['predicted']} (p = {proba[order[0]]:.3f}; {len(frames)} frames at {settings.preprocess.sample_rate_hz:g} Hz{'; ' + note if note else ''})")
    for i in order[: max(1, args.top)]:
        print(f"  {classes[i]:<28} {proba[i]:.3f}")
    return 0
