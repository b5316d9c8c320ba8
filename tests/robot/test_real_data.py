"""ABTN on real, mapped Kinder-Gator KG-10 recordings (issue 5's real-data outcome).

Every frame after ABTN is inside its support polygon with the joint limits respected,
or flagged infeasible; the per-motion flagged counts come out of the same report.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.config import IngestSettings, PreprocessSettings
from pipeline.joints import NAO_V5_LIMITS


def test_abtn_on_kg10_subset(kinder_gator_dir):
    from pipeline.ingest.label_sets import LABEL_SETS
    from pipeline.ingest.sources import read_recording_file
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.robot import abtn_balance, stability_summary

    kg10 = LABEL_SETS["kg10"]
    files = sorted(
        f for f in (kinder_gator_dir / "Adults").glob("*.csv")
        if any(f"-{m}-" in f.name for m in kg10)
    )[::4][:30]  # fmt: skip
    assert len(files) >= 20
    flagged: dict[str, int] = {}
    for f in files:
        rec = read_recording_file(f, "kinder-gator", IngestSettings())
        frames, _ = preprocess_recording(rec, PreprocessSettings())
        balanced, report = abtn_balance(frames)
        assert len(balanced) == len(frames) and not balanced[list(NAO_V5_LIMITS)].isna().any().any()
        inside_or_flagged = (report["margin_after"] >= 0) | ~report["feasible"].astype(bool)
        assert inside_or_flagged.all(), f.name
        for joint, (lo, hi) in NAO_V5_LIMITS.items():
            v = balanced[joint].to_numpy()
            assert np.all(v >= lo - 1e-6) and np.all(v <= hi + 1e-6), (f.name, joint)
        s = stability_summary(report)
        flagged[kg10[rec.motion]] = flagged.get(kg10[rec.motion], 0) + int(s.n_infeasible)
    counts = pd.Series(flagged)
    assert counts.sum() <= 0.01 * 30 * 150  # rare: at most ~1 % of the frames
