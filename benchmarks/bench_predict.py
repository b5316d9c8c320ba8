"""Cold-start ``kinect-nao predict FILE`` beside a bare ``import torch, pandas, pyarrow``.

Same run, alternating, best of ``--repeats`` fresh processes each: the anchor is
``python -c "import torch, pandas, pyarrow"``; the figure is ``kinect-nao predict``
on one synthetic recording with a saved CNN (a small one is fitted for the
benchmark when ``models/synthetic/cnn`` is absent; model size barely matters next
to the imports). Ratio = predict time / bare-import time (target ≤ 1.5). The
import profile of one predict run (``python -X importtime``) is summarised by
top-level package so the extra seconds can be attributed.

Run: ``python -m benchmarks.bench_predict [--repeats R]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from benchmarks.common import ROOT, Figure, synthetic_corpus
from pipeline import layout

TARGET = 1.5


def _model(tmp: Path) -> Path:
    default = ROOT / "models" / "synthetic" / "cnn"
    if (default / layout.MODEL_SIDECAR_FILE).is_file():
        return default
    import numpy as np

    from pipeline.joints import FEATURE_SETS
    from pipeline.recognition.cnn import CNNClassifier

    rng = np.random.default_rng(0)
    X = rng.standard_normal((30, 120, 14)).astype(np.float32)
    clf = CNNClassifier(epochs=1, batch_size=30, seed=0).fit(X, np.repeat(np.array(["a", "b", "c"]), 10))
    clf.feature_names_ = list(FEATURE_SETS["paper14"])
    clf.save(tmp / "cnn")
    return tmp / "cnn"


def _seconds(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
    return time.perf_counter() - t0


def import_profile(cmd: list[str]) -> dict[str, float]:
    """Cumulative import seconds by top-level package of one run (``-X importtime``)."""
    proc = subprocess.run([cmd[0], "-X", "importtime", *cmd[1:]], cwd=ROOT, capture_output=True, text=True)
    by_top: dict[str, float] = defaultdict(float)
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:"):
            continue
        parts = line[len("import time:") :].split("|")
        if len(parts) != 3 or not parts[0].strip().isdigit():
            continue  # the header line
        by_top[parts[2].strip().split(".")[0]] += int(parts[0]) / 1e6
    return dict(sorted(by_top.items(), key=lambda kv: -kv[1])[:10])


def run(repeats: int = 3) -> dict[str, Any]:
    py = sys.executable
    with tempfile.TemporaryDirectory(prefix="bench-predict-") as tmp:
        model = _model(Path(tmp))
        rec = next(p for p in sorted(synthetic_corpus(1000).glob("syn_*.csv")) if ".contacts" not in p.name)
        bare_cmd = [py, "-c", "import torch, pandas, pyarrow"]
        predict_cmd = [py, "-m", "flows.cli", "predict", str(rec), "--model", str(model)]
        bare, pred = float("inf"), float("inf")
        for _ in range(repeats):
            bare = min(bare, _seconds(bare_cmd))
            pred = min(pred, _seconds(predict_cmd))
        profile = import_profile(predict_cmd)
        prefect_imported = "prefect" in profile
    return {"benchmark": "predict", "bare_import_s": bare, "predict_s": pred, "ratio": pred / bare,
            "import_self_seconds_by_package": profile, "prefect_imported": prefect_imported}  # fmt: skip


def figures(result: dict[str, Any]) -> list[Figure]:
    top = ", ".join(f"{k} {v:.2f}" for k, v in list(result["import_self_seconds_by_package"].items())[:6])
    met = result["ratio"] <= TARGET
    return [Figure(
        name="predict_cold_vs_bare_imports",
        what="kinect-nao predict FILE, cold process, best of 3", value=result["predict_s"], unit="s",
        anchor='python -c "import torch, pandas, pyarrow", same run', anchor_value=result["bare_import_s"],
        ratio=result["ratio"], ratio_meaning="predict time / bare-import time", target=f"<= {TARGET}", met=met,
        note=f"import self-time by package (s): {top}; prefect imported: {result['prefect_imported']}",
    )]  # fmt: skip


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    result = run(args.repeats)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
