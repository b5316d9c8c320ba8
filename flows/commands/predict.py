"""``kinect-nao predict FILE``: recognise the motion of one raw recording with the saved CNN.

Runs the same preprocessing as the flows (ingest validation → cubic spline → NAO
mapping → Savitzky-Golay → the feature set → zero padding) on one file (canonical
CSV, Kinder-Gator CSV, IRDS txt or UTKinect joints file) and prints the predicted
motion and the class probabilities.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from flows.commands._common import SOURCES, settings_from
from pipeline.errors import PipelineError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="one raw recording")
    parser.add_argument("--model", default=None, help="saved model folder (default: models/<dataset>/cnn)")
    parser.add_argument("--dataset", default="synthetic", help="dataset whose CNN to use (default: synthetic)")
    parser.add_argument("--source", choices=SOURCES, default=None, help="file format (default: detected)")
    parser.add_argument("--top", type=int, default=5, help="how many classes to list (default 5)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")


def sequence_tensor(frames, feature_names: list[str], length: int, pad_mode: str, long_rule: str):
    """The (1, length, F) padded input of one recording, with the long-sequence rule applied."""
    from pipeline.preprocess.tensors import pad_sequences, time_normalise

    seq = frames[feature_names].to_numpy(dtype=np.float64)
    note = ""
    if seq.shape[0] > length:
        if long_rule == "resample":
            note = f"{seq.shape[0]} frames time-normalised to {length}"
            seq = time_normalise(seq, length)
        else:
            length = seq.shape[0]
            note = f"pad length extended to {length}"
    X, lengths = pad_sequences([seq], length=length, mode=pad_mode)
    return X, lengths, note


def run(args: argparse.Namespace) -> int:
    from pipeline.ingest.sources import read_recording_file
    from pipeline.joints import FEATURE_SETS
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.recognition.base import load_classifier

    settings = settings_from(args)
    model_dir = Path(args.model or Path(settings.paths.models_dir) / args.dataset / "cnn")
    if not model_dir.exists():
        raise PipelineError(f"no saved model at {model_dir}: run `kinect-nao run` (or `kinect-nao train`) first")
    path = Path(args.file)
    if not path.is_file():
        raise PipelineError(f"{path}: file not found")
    rec = read_recording_file(path, args.source, settings.ingest)
    frames, quality = preprocess_recording(rec, settings.preprocess)
    model = load_classifier(model_dir)
    features = list(getattr(model, "feature_names_", None) or FEATURE_SETS[settings.tensors.feature_set])
    pad_mode = getattr(model, "pad_mode", None) or settings.tensors.pad_mode
    X, lengths, note = sequence_tensor(frames, features, settings.tensors.pad_length, pad_mode, settings.tensors.long_rule)
    proba = model.predict_proba(X, lengths)[0]
    classes = [str(c) for c in model.classes_]
    order = np.argsort(-proba)
    result = {
        "file": str(path),
        "predicted": classes[int(order[0])],
        "probabilities": {classes[i]: float(proba[i]) for i in order},
        "n_frames": int(len(frames)),
        "model": str(model_dir),
        "note": note,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{path.name}: {result['predicted']} (p = {proba[order[0]]:.3f}; {len(frames)} frames at {settings.preprocess.sample_rate_hz:g} Hz{'; ' + note if note else ''})")
    for i in order[: max(1, args.top)]:
        print(f"  {classes[i]:<28} {proba[i]:.3f}")
    return 0
