"""Measure raw / ABTN / planned balance and the retiming on synthetic data and KG-10.

Not a test: run ``OMP_NUM_THREADS=1 .venv/bin/python -m tests.robot.measure_balance
[--synthetic N_SUBJECTS] [--kg10 EVERY]``. Prints, per dataset and version, the share of
frames whose static CoM and cart-table ZMP lie inside the true support polygon (the
detected contacts; flight = double support), the peak joint-speed ratio to NAO's limit
before and after retiming, and the stretch factors.
"""

from __future__ import annotations

import argparse
import time
import warnings

import pandas as pd

from pipeline.config import BalanceSettings, IngestSettings, PreprocessSettings, RetimeSettings
from pipeline.library.retime import retime_table
from pipeline.robot import balance_trajectory


def synthetic_frames(n_subjects: int, repetitions: int = 2) -> pd.DataFrame:
    """Preprocessed synthetic recordings (sensor artefacts on), pipeline-detected contacts."""
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.synth.generate import MOTION_NAMES, simulate_recording

    parts = []
    for s in range(1, n_subjects + 1):
        for m in MOTION_NAMES:
            for r in range(1, repetitions + 1):
                rec = simulate_recording(0, s, m, r).recording
                frames, _ = preprocess_recording(rec, PreprocessSettings())
                parts.append(frames.assign(motion=m))
    return pd.concat(parts, ignore_index=True)


def kg10_frames(every: int) -> pd.DataFrame:
    """Every ``every``-th KG-10 adult recording, preprocessed (contacts from the Kinect feet)."""
    from pipeline.ingest.label_sets import LABEL_SETS
    from pipeline.ingest.sources import read_recording_file
    from pipeline.preprocess.run import preprocess_recording
    from tests.conftest import DATASETS_DIR

    kg10 = LABEL_SETS["kg10"]
    files = sorted(
        f for f in (DATASETS_DIR / "kinder_gator" / "Adults").glob("*.csv")
        if any(f"-{m}-" in f.name for m in kg10)
    )[::every]  # fmt: skip
    parts = []
    for f in files:
        rec = read_recording_file(f, "kinder-gator", IngestSettings())
        frames, _ = preprocess_recording(rec, PreprocessSettings())
        parts.append(frames.assign(motion=kg10[rec.motion]))
    return pd.concat(parts, ignore_index=True)


def measure(frames: pd.DataFrame, label: str) -> pd.DataFrame:
    frames = frames.sort_values(["recording_id", "frame"]).reset_index(drop=True)
    rows = []
    for method in ("abtn", "planned"):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            balanced, report = balance_trajectory(frames, BalanceSettings(method=method))
        t_bal = time.perf_counter() - t0
        rt = retime_table(balanced.assign(recording_id=frames["recording_id"]), RetimeSettings())
        versions = [("raw", "before")] if method == "abtn" else []
        for version, when in versions + [(method, "after")]:
            raw_rt = retime_table(frames, RetimeSettings()) if version == "raw" else rt
            rows.append({
                "data": label, "version": version, "n_rec": frames["recording_id"].nunique(),
                "n_frames": len(frames),
                "static_inside": float((report[f"margin_{when}"] >= 0).mean()),
                "zmp_inside": float((report[f"zmp_margin_{when}"] >= 0).mean()),
                "single_support": float((report["support"] != "double").mean()),
                "v_ratio_before_max": float(raw_rt["retime_peak_velocity_ratio_before"].max()),
                "v_ratio_after_max": float(raw_rt["retime_peak_velocity_ratio"].max()),
                "stretch_median": float(raw_rt["retime_stretch_factor"].median()),
                "stretch_max": float(raw_rt["retime_stretch_factor"].max()),
                "balance_s": t_bal if version != "raw" else float("nan"),
            })  # fmt: skip
    return pd.DataFrame(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--synthetic", type=int, default=2, help="subjects (× 10 motions × 2 reps)")
    ap.add_argument("--kg10", type=int, default=0, help="every n-th KG-10 adult file (0: skip)")
    args = ap.parse_args()
    out = []
    if args.synthetic:
        out.append(measure(synthetic_frames(args.synthetic), "synthetic"))
    if args.kg10:
        out.append(measure(kg10_frames(args.kg10), "KG-10"))
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(pd.concat(out, ignore_index=True).round(3).to_string(index=False))


if __name__ == "__main__":
    main()
