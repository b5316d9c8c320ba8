"""ABTN on real, mapped Kinder-Gator KG-10 recordings (issue 5's real-data outcome).

Every frame after ABTN is inside its support polygon with the joint limits respected,
or flagged infeasible; the per-motion flagged counts come out of the same report.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.config import IngestSettings, PreprocessSettings
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS, NAO_V5_VELOCITY_LIMITS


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


def test_planned_balance_on_kg10_subset(kinder_gator_dir):
    """Planned balance on real KG-10 recordings (detected contacts): the static CoM inside the
    true polygon on every frame, the ZMP on ≥ 99 %, and the retimed export within NAO's
    velocity limits from StandInit."""
    from pipeline.config import RetimeSettings
    from pipeline.ingest.label_sets import LABEL_SETS
    from pipeline.ingest.sources import read_recording_file
    from pipeline.library.retime import playable_trajectory
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.robot import balance_trajectory

    kg10 = LABEL_SETS["kg10"]
    files = sorted(
        f for f in (kinder_gator_dir / "Adults").glob("*.csv")
        if any(f"-{m}-" in f.name for m in kg10)
    )[5::29][:10]  # fmt: skip
    frames = pd.concat(
        [preprocess_recording(read_recording_file(f, "kinder-gator", IngestSettings()),
                              PreprocessSettings())[0] for f in files],
        ignore_index=True,
    )  # fmt: skip
    balanced, report = balance_trajectory(frames)
    assert (report["margin_after"] >= 0).all()
    assert (report["zmp_margin_after"] >= 0).mean() >= 0.99
    assert report["feasible"].mean() >= 0.99
    vmax = np.array([NAO_V5_VELOCITY_LIMITS[j] for j in NAO_JOINTS])
    for _, g in balanced.groupby(frames["recording_id"].to_numpy()):
        traj, info = playable_trajectory(g, RetimeSettings())
        q, t = traj[list(NAO_JOINTS)].to_numpy(), traj["time_s"].to_numpy()
        assert np.all(np.abs(np.diff(q, axis=0)) <= 0.8 * vmax * np.diff(t)[:, None] + 1e-9)
        assert info.peak_velocity_ratio <= 0.8 + 1e-9
