"""build_library with the real similarity metrics and (when present) the real ABTN stage.

Guarded: skipped while ``pipeline.preprocess.similarity`` / ``pipeline.preprocess.mapping``
or ``pipeline.robot.balance_trajectory`` are not available.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.config import Settings
from pipeline.errors import PipelineError
from pipeline.joints import JOINT_INDEX, NAO_JOINTS
from pipeline.library.build import build_library, default_balance_fn
from pipeline.library.parsers import read_library, read_webots_motion

similarity = pytest.importorskip("pipeline.preprocess.similarity")
mapping = pytest.importorskip("pipeline.preprocess.mapping")

TRUNK_B = {
    "SpineBase": (0.0, 0.0, 0.0), "SpineMid": (0.0, 0.0, 0.30),
    "SpineShoulder": (0.0, 0.0, 0.50), "Neck": (0.0, 0.0, 0.56), "Head": (0.0, 0.0, 0.70),
    "ShoulderLeft": (0.0, 0.18, 0.48), "ShoulderRight": (0.0, -0.18, 0.48),
    "HipLeft": (0.0, 0.09, -0.02), "HipRight": (0.0, -0.09, -0.02),
}  # fmt: skip


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def arm_raise_skeleton(n: int, peak_deg: float) -> np.ndarray:
    """Both arms raised sideways to ``peak_deg`` and back (mapping.md §7 body), Kinect m."""
    p = np.zeros((n, 25, 3))
    for name, xyz in TRUNK_B.items():
        p[:, JOINT_INDEX[name]] = xyz
    theta = np.deg2rad(peak_deg) * np.sin(np.linspace(0, np.pi, n)) ** 2
    for side, sgn in (("Left", 1.0), ("Right", -1.0)):
        up = np.stack([np.zeros(n), sgn * np.sin(theta), -np.cos(theta)], axis=1)
        fore = _unit(up + np.array([0.4, 0.0, 0.0]))  # elbow slightly bent forward
        sh = p[:, JOINT_INDEX[f"Shoulder{side}"]]
        el = sh + 0.28 * up
        wr = el + 0.25 * fore
        p[:, JOINT_INDEX[f"Elbow{side}"]] = el
        p[:, JOINT_INDEX[f"Wrist{side}"]] = wr
        p[:, JOINT_INDEX[f"Hand{side}"]] = wr + 0.08 * fore
        p[:, JOINT_INDEX[f"HandTip{side}"]] = wr + 0.14 * fore
        p[:, JOINT_INDEX[f"Thumb{side}"]] = wr + 0.04 * _unit(np.cross(fore, up))
        hip = p[:, JOINT_INDEX[f"Hip{side}"]]
        knee = hip + np.array([0.0, 0.0, -0.42])
        ankle = knee + np.array([0.0, 0.0, -0.40])
        p[:, JOINT_INDEX[f"Knee{side}"]] = knee
        p[:, JOINT_INDEX[f"Ankle{side}"]] = ankle
        p[:, JOINT_INDEX[f"Foot{side}"]] = ankle + 0.13 * _unit(np.array([0.92, 0.0, -0.38]))
    # Body frame B → Kinect camera space, user facing the sensor at 2.5 m.
    return np.stack([-p[..., 1], p[..., 2], 2.5 - p[..., 0]], axis=-1)


@pytest.fixture(scope="module")
def corpus():
    positions, angles, rows = {}, {}, []
    for k, peak in enumerate((60.0, 70.0, 80.0)):
        rid = f"raise_s{k + 1}"
        pos = arm_raise_skeleton(40 + 5 * k, peak)
        df = mapping.nao_angles_from_positions(pos)
        df.insert(0, "time_s", np.arange(len(df)) / 30.0)
        df.insert(0, "frame", np.arange(len(df)))
        df.insert(0, "recording_id", rid)
        positions[rid], angles[rid] = pos, df
        rows.append({"recording_id": rid, "motion": "arms_up", "confidence": 0.9, "correct": True})
    return positions, angles, pd.DataFrame(rows)


def identity_balance(df: pd.DataFrame):
    n = len(df)
    report = pd.DataFrame({"margin_before_m": np.full(n, 0.02), "margin_after_m": np.full(n, 0.02)})
    return df.copy(), report


def test_real_similarity_scores_the_mapped_motion(tmp_path, corpus):
    positions, angles, cands = corpus
    assert not any(df[list(NAO_JOINTS)].isna().any().any() for df in angles.values())
    lib = build_library(
        angles, cands, tmp_path, dataset="synthetic", synthetic=True,
        balance_fn=identity_balance, positions_by_recording=positions,
    )  # fmt: skip
    fid = lib["entries"][0]["fidelity"]
    assert 0.9 < fid["wbf_before"] <= 1.0 and 0.9 < fid["llf_before"] <= 1.0
    assert fid["wbf_after"] == pytest.approx(fid["wbf_before"])  # identity "balance"
    assert fid["mean_abs_change_rad"] == pytest.approx(0.0)
    # The middle recording (70°) is the class medoid.
    assert lib["entries"][0]["score"]["typicality"] == 1.0
    assert lib["entries"][0]["recording_id"] == "raise_s2"


def test_real_abtn_library(tmp_path, corpus):
    try:
        balance = default_balance_fn(Settings())
    except PipelineError as exc:  # the robot stage is being written in parallel
        pytest.skip(f"pipeline.robot.balance_trajectory not available: {exc}")
    positions, angles, cands = corpus
    lib = build_library(
        angles, cands, tmp_path, dataset="synthetic", synthetic=True, balance_fn=balance,
        positions_by_recording=positions,
    )  # fmt: skip
    read_library(tmp_path / "library.json", check_files=True)
    entry = lib["entries"][0]
    st = entry["stability"]
    assert st["min_margin_after_m"] is not None and abs(st["min_margin_after_m"]) < 0.2  # metres
    assert 0.0 <= st["fraction_inside_after"] <= 1.0
    assert 0.0 <= entry["fidelity"]["wbf_after"] <= 1.0
    motion = read_webots_motion(tmp_path / entry["files"]["webots"])
    assert len(motion) == entry["n_frames"]


def test_real_physics_gate_skips_a_falling_candidate(tmp_path, corpus):
    """The top-ranked candidate (the medoid) leans forward on straight knees and falls in
    the simulation, so the library exports the next one and says why."""
    pytest.importorskip("mujoco")
    positions, angles, cands = corpus

    def lean_medoid(df: pd.DataFrame):
        out, report = identity_balance(df)
        if df["recording_id"].iloc[0] == "raise_s2":
            lean = np.minimum(np.arange(len(df)) / 20.0, 1.0) * 0.75
            for s in "LR":
                out[f"{s}HipPitch"] = out[f"{s}KneePitch"] = 0.0
                out[f"{s}AnklePitch"] = lean
        return out, report

    settings = Settings()
    settings.physics.stiffnesses = [50.0, 100.0]
    lib = build_library(
        angles, cands, tmp_path, dataset="synthetic", synthetic=True, balance_fn=lean_medoid,
        settings=settings,
    )  # fmt: skip
    entry = lib["entries"][0]
    assert entry["recording_id"] != "raise_s2"
    assert entry["physics"]["physics_passed"] is True and entry["physics"]["physics_falls"] == 0
    assert "rank 1 raise_s2: fell at 50 N·m/rad" in entry["reason"]
    table = pd.read_csv(tmp_path / "candidates.csv").set_index("recording_id")
    assert table.loc["raise_s2", "physics_checked"] and not table.loc["raise_s2", "selected"]
    assert table.loc["raise_s2", "physics_falls"] >= 1
