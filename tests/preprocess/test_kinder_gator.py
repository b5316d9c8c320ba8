"""Done-when checks on real data: Kinder-Gator KG-10 (Kinect v1) through the preprocessing.

Every stored angle lies inside the NAO V5 limits, and each class shows its defining
angles in most recordings (ankles and head are not checked: not class-defining).
Many trials start with the arms held out (a calibration pose), so the class checks
look at the recording after its first 0.5 s.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.config import PreprocessSettings
from pipeline.errors import InputFileError
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.preprocess.run import preprocess_recording

pytestmark = pytest.mark.datasets

SKIP_S = 0.5  # the initial arms-out pose
PER_CLASS_SUBSET = 6  # 60 files for the default run


def kg10_files(root: Path) -> dict[str, list[Path]]:
    """KG-10 class → its Kinder-Gator files (sorted)."""
    from pipeline.ingest.kinder_gator import kinder_gator_files, parse_kinder_gator_name
    from pipeline.ingest.label_sets import LABEL_SETS

    kg10 = LABEL_SETS["kg10"]
    out: dict[str, list[Path]] = defaultdict(list)
    for path in kinder_gator_files(root):
        try:
            motion = parse_kinder_gator_name(path)["motion"]
        except InputFileError:
            continue
        if motion in kg10:
            out[kg10[motion]].append(path)
    return dict(out)


def class_statistics(frames: pd.DataFrame) -> dict[str, float]:
    """The defining-angle statistics of one recording (after the first SKIP_S)."""
    a = frames[frames["time_s"] >= SKIP_S]
    roll_l, roll_r = a["LShoulderRoll"].to_numpy(), -a["RShoulderRoll"].to_numpy()  # abduction ≥ 0
    raised = roll_l if roll_l.max() >= roll_r.max() else roll_r
    other = roll_r if raised is roll_l else roll_l
    knee_l, knee_r = a["LKneePitch"].to_numpy(), a["RKneePitch"].to_numpy()
    return {
        "knee_max": float(max(knee_l.max(), knee_r.max())),
        "knee_asymmetry": float(np.abs(knee_l - knee_r).max()),
        "raised_arm_roll": float(raised.max()),
        "arm_roll_asymmetry": float((raised - other).max()),
        "both_arms_roll": float(np.minimum(roll_l, roll_r).max()),
        "arm_pitch_min": float(min(a["LShoulderPitch"].min(), a["RShoulderPitch"].min())),
        "both_arms_pitch_min": float(np.maximum(a["LShoulderPitch"], a["RShoulderPitch"]).min()),
        "both_hips_pitch_min": float(np.maximum(a["LHipPitch"], a["RHipPitch"]).min()),
        "hip_roll_out": float(max(a["LHipRoll"].max(), -a["RHipRoll"].min())),
    }


#: class → (statistic, ">" or "<", threshold rad): what "shows its defining angle" means.
CLASS_CHECKS: dict[str, list[tuple[str, str, float]]] = {
    "knee_raise": [("knee_max", ">", 1.0)],
    "arm_side_raise": [("raised_arm_roll", ">", 1.1), ("arm_roll_asymmetry", ">", 0.8)],
    "bow": [("both_hips_pitch_min", "<", -0.5)],
    "touch_toes": [("both_hips_pitch_min", "<", -0.5), ("knee_max", ">", 0.6)],
    "hand_raise": [("arm_pitch_min", "<", -0.8)],
    "letter_t": [("both_arms_roll", ">", 0.9)],
    "letter_y": [("both_arms_pitch_min", "<", -1.0)],
    "jumping_jacks": [("both_arms_pitch_min", "<", -1.0)],
    "forward_lunge": [("knee_asymmetry", ">", 0.5)],
    "leg_side_lift": [("hip_roll_out", ">", 0.3)],
}


def run_kg10(root: Path, per_class: int | None) -> tuple[pd.DataFrame, list[pd.DataFrame], int]:
    """Preprocess (a subset of) KG-10; statistics per recording, all frame tables, #rejected."""
    from pipeline.ingest.sources import read_recording_file

    files = kg10_files(root)
    settings = PreprocessSettings()
    rows, tables, rejected = [], [], 0
    for cls, paths in sorted(files.items()):
        if per_class is not None:
            paths = paths[:: max(len(paths) // per_class, 1)][:per_class]
        for path in paths:
            try:
                rec = read_recording_file(path, source="kinder-gator")
                frames, quality = preprocess_recording(rec, settings)
            except InputFileError:
                rejected += 1
                continue
            assert quality["pelvis_up"] == "SpineShoulder"  # Kinect v1 rule
            tables.append(frames)
            rows.append({"cls": cls, "recording_id": rec.recording_id, **class_statistics(frames)})
    return pd.DataFrame(rows), tables, rejected


def check_kg10(stats: pd.DataFrame, tables: list[pd.DataFrame], rejected: int, most: float) -> None:
    n = len(stats) + rejected
    assert rejected <= 0.05 * n, f"{rejected} of {n} KG-10 files rejected"
    angles = pd.concat(tables, ignore_index=True)
    for joint in NAO_JOINTS:
        lo, hi = NAO_V5_LIMITS[joint]
        v = angles[joint].to_numpy(dtype=np.float64)
        assert np.isfinite(v).all() and v.min() >= lo and v.max() <= hi, joint
    failures = []
    for cls, checks in CLASS_CHECKS.items():
        sub = stats[stats["cls"] == cls]
        assert len(sub) >= 3, cls
        for stat, op, threshold in checks:
            hit = sub[stat] > threshold if op == ">" else sub[stat] < threshold
            if hit.mean() < most:
                failures.append(
                    f"{cls}: {stat} {op} {threshold} in {hit.mean():.0%} (median {sub[stat].median():.2f})"
                )
    assert not failures, failures


def test_kg10_subset_angles_in_limits_and_classes_show_their_angles(kinder_gator_dir: Path) -> None:
    stats, tables, rejected = run_kg10(kinder_gator_dir, PER_CLASS_SUBSET)
    assert len(stats) + rejected == 10 * PER_CLASS_SUBSET
    check_kg10(stats, tables, rejected, most=0.6)


@pytest.mark.slow
def test_kg10_all_280(kinder_gator_dir: Path) -> None:
    stats, tables, rejected = run_kg10(kinder_gator_dir, None)
    assert len(stats) + rejected == 280
    check_kg10(stats, tables, rejected, most=0.8)
