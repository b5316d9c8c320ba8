"""Done-when checks of the foot contacts on real data (KG-10, UTKinect walk, IRDS).

KG-10 (Kinder-Gator, Kinect v1): the arm-only classes, bow and touch_toes are ≥ 95 %
double-support frames; every knee_raise / leg_side_lift trial in which the leg visibly
moves (a knee or ankle rises >= 10 cm) shows single support; every jumping_jacks trial
shows flight (with the hip cue: Kinect v1 keeps the feet down in some jumps).
Eight of the 80 lift trials do not move the leg that much (four, participants 565 and
577 knee_raise, not at all): they are reported, not counted.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from pipeline.config import ContactsSettings, PreprocessSettings, Settings
from pipeline.errors import InputFileError
from pipeline.joints import JOINT_INDEX
from pipeline.preprocess.run import preprocess_outputs
from tests.preprocess.test_kinder_gator import kg10_files

pytestmark = pytest.mark.datasets

DOUBLE_SUPPORT_CLASSES = (
    "arm_side_raise",
    "hand_raise",
    "letter_t",
    "letter_y",
    "bow",
    "touch_toes",
)
LIFT_CLASSES = ("knee_raise", "leg_side_lift")
#: A lift trial "visibly moves the leg" when a knee or ankle rises this much (m).
LEG_MOVES_M = 0.10


def _leg_rise(out) -> float:
    sk = out.skeleton
    floor = out.contacts.floor
    rises = []
    for j in ("KneeLeft", "KneeRight", "AnkleLeft", "AnkleRight"):
        xyz = sk[[f"{j}_x", f"{j}_y", f"{j}_z"]].to_numpy(np.float64)
        h = floor.height(xyz)
        rises.append(np.nanpercentile(h, 95) - np.nanpercentile(h, 5))
    return float(max(rises))


def run_contacts(root: Path, per_class: int | None) -> dict:
    from pipeline.ingest.sources import read_recording_file

    files = kg10_files(root)
    ds, single, flight, unmoved = defaultdict(list), {}, {}, []
    for cls, paths in sorted(files.items()):
        if per_class is not None:
            paths = paths[:: max(len(paths) // per_class, 1)][:per_class]
        for path in paths:
            try:
                rec = read_recording_file(path, source="kinder-gator")
                out = preprocess_outputs(rec, PreprocessSettings(), ContactsSettings())
            except InputFileError:
                continue
            left, right = out.contacts.left, out.contacts.right
            if cls in DOUBLE_SUPPORT_CLASSES:
                ds[cls].append(left & right)
            elif cls in LIFT_CLASSES:
                if _leg_rise(out) < LEG_MOVES_M:
                    unmoved.append(rec.recording_id)
                else:
                    single[rec.recording_id] = bool((left ^ right).any())
            elif cls == "jumping_jacks":
                flight[rec.recording_id] = bool((~left & ~right).any())
    return {
        "double_support": {c: float(np.concatenate(v).mean()) for c, v in ds.items()},
        "single": single,
        "flight": flight,
        "unmoved": unmoved,
    }


def check_contacts(r: dict, min_flight_share: float) -> None:
    low = {c: round(v, 3) for c, v in r["double_support"].items() if v < 0.95}
    assert not low, f"double support below 95 %: {low}"
    assert len(r["double_support"]) == len(DOUBLE_SUPPORT_CLASSES)
    missing = [k for k, v in r["single"].items() if not v]
    assert r["single"] and not missing, f"no single support in {missing}"
    share = np.mean(list(r["flight"].values()))
    assert share >= min_flight_share, f"flight in {share:.0%} of jumping_jacks trials"
    assert len(r["unmoved"]) <= 10, r["unmoved"]


def test_kg10_subset_contacts(kinder_gator_dir: Path) -> None:
    r = run_contacts(kinder_gator_dir, 6)
    check_contacts(r, min_flight_share=1.0)


@pytest.mark.slow
def test_kg10_all_280_contacts(kinder_gator_dir: Path) -> None:
    r = run_contacts(kinder_gator_dir, None)
    check_contacts(r, min_flight_share=1.0)


def test_utkinect_walk_alternates_single_support(utkinect_dir: Path) -> None:
    from pipeline.ingest.sources import discover, ingest_items

    s = Settings()
    items, _ = discover("utkinect", utkinect_dir, s.ingest)
    walk = [it for it in items if it.item_id.endswith("_walk")]
    recs, _ = ingest_items(walk, s.ingest)
    both_sides = []
    for rec in recs:
        c = preprocess_outputs(rec, s.preprocess, s.contacts).contacts
        both_sides.append(bool((c.left & ~c.right).any() and (c.right & ~c.left).any()))
    assert len(recs) >= 15
    assert np.mean(both_sides) >= 0.8, both_sides


def test_irds_seated_and_wheelchair_do_not_crash(irds_dir: Path) -> None:
    from pipeline.ingest.irds import irds_files
    from pipeline.ingest.sources import read_recording_file

    files = irds_files(irds_dir)
    chosen = [f for f in files if f.name.startswith("217_")][:8] + [
        f for f in files if not f.name.startswith("217_")
    ][:: max(len(files) // 8, 1)][:8]
    assert chosen
    for path in chosen:
        try:
            rec = read_recording_file(path, source="irds")
        except InputFileError:
            continue
        out = preprocess_outputs(rec)
        assert out.angles["contact_left"].dtype == bool
        assert len(out.skeleton) == len(out.angles)
        assert np.isfinite([out.floor["normal_x"], out.floor["offset_m"]]).all()
        assert JOINT_INDEX["FootLeft"] >= 0
