"""Foot contacts: building blocks, the synthetic ground truth, the stores and the flow wiring."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.config import ContactsSettings, IngestSettings
from pipeline.joints import JOINT_INDEX
from pipeline.preprocess.contacts import (
    Floor,
    fit_floor,
    foot_contacts,
    hysteresis,
    merge_short_phases,
    sdk_floor,
)
from pipeline.preprocess.run import preprocess_outputs
from pipeline.synth.generate import (
    ground_truth_contacts,
    read_contacts_csv,
    simulate_recording,
    write_corpus,
)


def test_hysteresis_holds_between_thresholds() -> None:
    enter = np.array([0, 0, 0, 0, 0, 1, 0, 0], bool)
    leave = np.array([0, 1, 0, 0, 0, 0, 0, 1], bool)
    assert hysteresis(enter, leave).tolist() == [1, 0, 0, 0, 0, 1, 1, 0]
    assert hysteresis(np.zeros(3, bool), np.zeros(3, bool), initial=False).tolist() == [0, 0, 0]


def test_merge_short_phases_removes_blips_but_keeps_long_phases() -> None:
    s = np.array([1] * 10 + [0] * 2 + [1] * 10 + [0] * 6 + [1] * 1 + [0] * 5, bool)
    out = merge_short_phases(s, 3)
    assert out[:22].all()  # the 2-frame swing blip is gone
    assert not out[22:].any()  # the 1-frame contact blip inside the swing is gone
    assert merge_short_phases(s, 1).tolist() == s.tolist()


def test_sdk_floor_and_fitted_floor_tilt() -> None:
    assert sdk_floor(None) is None and sdk_floor([0, 0, 0, 0]) is None
    f = sdk_floor([0.0, 2.0, 0.0, 1.6])
    assert isinstance(f, Floor) and f.source == "sdk" and f.offset_m == pytest.approx(0.8)
    assert f.height(np.array([0.3, -0.8, 2.0])) == pytest.approx(0.0)
    # feet walking over a floor tilted 8° about x (camera pitched): the fit recovers it
    rng = np.random.default_rng(0)
    n = 400
    tilt = np.deg2rad(8.0)
    up = np.array([0.0, np.cos(tilt), np.sin(tilt)])
    p = np.full((n, 25, 3), np.nan)
    depth = np.linspace(1.5, 4.0, n)
    for j, x in (("FootLeft", -0.1), ("FootRight", 0.1), ("AnkleLeft", -0.1), ("AnkleRight", 0.1)):
        ground = np.column_stack([x + rng.uniform(-0.5, 0.5, n), np.zeros(n), depth])
        ground[:, 1] = -(depth * up[2] + 0.9) / up[1]  # on the plane up · p + 0.9 = 0
        lift = 0.08 if j.startswith("Ankle") else 0.03
        p[:, JOINT_INDEX[j]] = ground + lift * up + rng.normal(0, 0.005, (n, 3))
    floor = fit_floor(p, up=np.array([0.0, 1.0, 0.0]))
    angle = np.degrees(np.arccos(floor.normal @ up))
    assert angle < 2.0, angle


def _agreement(sim, detected: pd.DataFrame) -> np.ndarray:
    gt = ground_truth_contacts(sim)
    t = sim.recording.time_s[0] + detected["time_s"].to_numpy(np.float64)
    idx = np.abs(sim.time_s[None, :] - t[:, None]).argmin(axis=1)
    got = detected[["contact_left", "contact_right"]].to_numpy(bool)
    return (got == gt[idx]).all(axis=1)


def test_ground_truth_of_the_generator() -> None:
    stand = simulate_recording(5, 1, "bow", 1)
    assert ground_truth_contacts(stand).all()
    lift = simulate_recording(5, 1, "left_knee_raise", 1)
    gt = ground_truth_contacts(lift)
    assert gt[:, 1].all() and gt[0, 0] and gt[-1, 0] and not gt[:, 0].all()
    # the lifted frames form one swing phase
    assert np.count_nonzero(np.diff(gt[:, 0].astype(int))) == 2


def test_detection_agrees_with_synthetic_ground_truth(tmp_path: Path) -> None:
    """Done-when: ≥ 97 % of frames of a small synthetic corpus (all ten motions)."""
    from pipeline.ingest.sources import discover, ingest_items
    from pipeline.synth.generate import simulate_recording as sim_of

    write_corpus(tmp_path, subjects=3, repetitions=2, seed=11)
    items, early = discover("canonical", tmp_path, IngestSettings())
    assert not early  # the <id>.contacts.csv sidecars are not strays
    recs, _ = ingest_items(items, IngestSettings())
    ok, per_motion = [], {}
    for rec in recs:
        sim = sim_of(11, int(rec.subject[1:]), rec.motion, rec.repetition, n_subjects=3)
        gt_file = read_contacts_csv(tmp_path / f"{rec.recording_id}.contacts.csv")
        assert np.allclose(gt_file["frame_time_s"], rec.time_s, atol=1e-4)
        assert (
            gt_file[["contact_left", "contact_right"]].to_numpy()
            == ground_truth_contacts(sim)[sim.keep]
        ).all()
        agree = _agreement(sim, preprocess_outputs(rec).angles)
        ok.append(agree)
        per_motion.setdefault(rec.motion, []).append(agree.mean())
    overall = float(np.concatenate(ok).mean())
    assert overall >= 0.97, (
        overall,
        {m: round(float(np.mean(v)), 3) for m, v in per_motion.items()},
    )
    for m in ("arms_side_raise", "squat", "bow"):  # both feet planted throughout
        assert np.mean(per_motion[m]) >= 0.97, m


def test_contacts_are_robust_to_missing_feet() -> None:
    rec = simulate_recording(2, 1, "left_leg_side", 1).recording
    for j in ("FootLeft", "AnkleLeft", "FootRight", "AnkleRight"):
        rec.positions[:, JOINT_INDEX[j]] = np.nan
        rec.states[:, JOINT_INDEX[j]] = 0
    fc = foot_contacts(rec.positions, rec.time_s, ContactsSettings())
    assert fc.left.all() and fc.right.all() and not fc.reliable.any()


def test_flow_outputs_have_contacts_skeleton_and_floor() -> None:
    sim = simulate_recording(4, 2, "right_leg_side", 1)
    out = preprocess_outputs(sim.recording)
    a, sk = out.angles, out.skeleton
    assert list(a.columns[-2:]) == ["contact_left", "contact_right"]
    assert a["contact_left"].dtype == bool and a["contact_left"].all()
    assert not a["contact_right"].all()  # the right leg is lifted
    assert len(sk) == len(a) and sk["frame"].tolist() == a["frame"].tolist()
    assert sk.columns[3] == "SpineBase_x" and len(sk.columns) == 3 + 75
    assert out.floor["recording_id"] == sim.recording.recording_id and out.floor["source"] == "fit"
    assert 0.0 <= out.quality["double_support_fraction"] < 1.0
    # an SDK floor plane on the recording is used as is
    sim.recording.extra["floor_clip_plane"] = [0.0, 1.0, 0.0, 1.0]
    assert preprocess_outputs(sim.recording).floor["source"] == "sdk"


def _jumping_skeleton(apex_m: float, rise_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A person standing 3 s whose body (not the Kinect feet) rises ``apex_m`` and back.

    The rise takes ``rise_s`` each way; Kinect v1 often reports the Ankle and Foot
    joints on the floor through a jump, which is what the foot joints here do.
    """
    from tests.preprocess.skeletons import skeleton_b, to_kinect

    t = np.arange(0.0, 3.0, 1.0 / 30.0)
    phase = np.clip((t - 1.2) / (2 * rise_s), 0.0, 1.0)
    height = apex_m * np.sin(np.pi * phase) ** (1.0 if rise_s < 0.3 else 2.0)
    p = skeleton_b(len(t)) + np.array([0.0, 0.0, 0.95])
    feet = [JOINT_INDEX[j] for j in ("AnkleLeft", "AnkleRight", "FootLeft", "FootRight")]
    body = np.setdiff1d(np.arange(25), feet)
    p[:, body, 2] += height[:, None]
    return to_kinect(p), t


def test_flight_from_the_hip_when_the_kinect_feet_stay_down() -> None:
    """A jump the foot joints miss is flight; a slow rise of the hip is not."""
    jump, t = _jumping_skeleton(0.15, 0.17)  # take-off ~1.4 m/s, 0.34 s in the air
    on = foot_contacts(jump, t, ContactsSettings())
    off = foot_contacts(jump, t, ContactsSettings(hip_flight=False))
    flight = ~on.left & ~on.right
    assert not (~off.left & ~off.right).any()  # the feet alone see no flight
    assert flight.sum() >= 5  # the middle of the 0.34 s jump, above 8 cm
    assert not flight[(t < 1.2) | (t > 1.55)].any()
    low, t = _jumping_skeleton(0.06, 0.17)  # a hop below flight_hip_rise_m (heel raise)
    assert not (~foot_contacts(low, t).left & ~foot_contacts(low, t).right).any()
    drift, t = _jumping_skeleton(0.15, 0.8)  # same height, reached at ~0.3 m/s
    slow = foot_contacts(drift, t, ContactsSettings())
    assert (slow.left & slow.right).all()
