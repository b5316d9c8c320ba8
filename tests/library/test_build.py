"""build_library end to end with hand-made inputs (no robot / preprocess modules needed)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS
from pipeline.library.build import build_library, stability_figures
from pipeline.library.parsers import (
    ENTRY_KEYS,
    ENTRY_SUBKEYS,
    LIBRARY_KEYS,
    read_library,
    read_naoqi_json,
    read_trajectory_parquet,
    read_webots_motion,
)

#: Per recording: (motion, confidence, correct, margin after ABTN in metres, infeasible frames).
CANDIDATES = {
    "wave_s1": ("wave", 0.97, True, 0.030, 0),
    "wave_s2": ("wave", 0.99, True, 0.030, 4),  # most confident but not balanceable
    "wave_s3": ("wave", 0.90, True, 0.025, 0),
    "wave_s4": ("wave", 0.99, False, 0.040, 0),  # misrecognised: does not compete
    "jumping jack_s1": ("jumping jack", 0.40, False, 0.010, 0),
    "jumping jack_s2": ("jumping jack", 0.35, False, 0.020, 0),
}


def angles_for(rid: str, n: int) -> pd.DataFrame:
    """Smooth, recording-specific arm motion; wave_s4 is an outlier."""
    t = np.arange(n) / 30.0
    k = sum(map(ord, rid)) % 7
    values = np.zeros((n, len(NAO_JOINTS)))
    values[:, NAO_JOINTS.index("LShoulderPitch")] = 1.4 - 0.8 * np.sin(2 * t + 0.05 * k)
    values[:, NAO_JOINTS.index("RShoulderRoll")] = -0.3 - 0.2 * np.sin(3 * t)
    values[:, NAO_JOINTS.index("LElbowRoll")] = -0.5
    values[:, NAO_JOINTS.index("RElbowRoll")] = 0.5
    if rid == "wave_s4":
        values[:, NAO_JOINTS.index("LShoulderPitch")] *= -1
    df = pd.DataFrame(values.astype(np.float32), columns=list(NAO_JOINTS))
    df.insert(0, "time_s", 10.0 + t)
    df.insert(0, "frame", np.arange(n))
    df.insert(0, "recording_id", rid)
    return df


@pytest.fixture
def inputs():
    angles = {rid: angles_for(rid, 45 + 3 * i) for i, rid in enumerate(CANDIDATES)}
    cands = pd.DataFrame(
        [
            {"recording_id": rid, "motion": m, "confidence": c, "correct": ok,
             "subject": rid.rsplit("_", 1)[1]}
            for rid, (m, c, ok, _, _) in CANDIDATES.items()
        ]
    )  # fmt: skip
    return angles, cands


def fake_balance(angles: pd.DataFrame):
    """ABTN stand-in: lean the ankles by 0.05 rad; margins from the CANDIDATES table."""
    rid = str(angles["recording_id"].iloc[0])
    _, _, _, margin, n_bad = CANDIDATES[rid]
    out = angles.copy()
    out["LAnklePitch"] += np.float32(0.05)
    out["RAnklePitch"] += np.float32(0.05)
    n = len(angles)
    feasible = np.ones(n, bool)
    feasible[:n_bad] = False
    report = pd.DataFrame(
        {
            "support": "double",
            "margin_before_m": np.linspace(-0.01, margin, n),
            "margin_after_m": np.full(n, margin),
            "feasible": feasible,
            "held": False,
        }
    )
    return out, report


@pytest.fixture(autouse=True)
def no_simulation(monkeypatch):
    """These tests are about selection and exports: every candidate passes the physics
    check and is exported at its own timing (the gate itself is tested below)."""
    import pipeline.library.build as build

    monkeypatch.setattr(
        build, "default_physics_fn",
        lambda settings: lambda traj: {"physics_passed": True, "physics_reason": "stub"},
    )  # fmt: skip
    monkeypatch.setattr(
        build,
        "default_trajectory_fn",
        lambda settings: lambda bal: (build.library_trajectory(bal), None),
    )


def test_build_writes_the_contract(tmp_path, inputs):
    angles, cands = inputs
    lib = build_library(
        angles, cands, tmp_path, dataset="synthetic", synthetic=True, balance_fn=fake_balance
    )
    on_disk = read_library(tmp_path / "library.json", check_files=True)
    assert on_disk == json.loads(json.dumps(lib))
    assert set(LIBRARY_KEYS) <= set(lib) and set(lib) - set(LIBRARY_KEYS) == {"unavailable"}
    assert lib["dataset"] == "synthetic" and lib["synthetic"] is True
    assert lib["selection"]["weights"] == {"confidence": 0.4, "typicality": 0.3, "stability": 0.3}
    assert "exp(-d/s)" in lib["selection"]["rule"]
    by_motion = {e["motion"]: e for e in lib["entries"]}
    assert sorted(by_motion) == ["jumping jack", "wave"]
    for entry in lib["entries"]:
        assert set(ENTRY_KEYS) <= set(entry) and set(entry) - set(ENTRY_KEYS) == {
            "physics",
            "timing",
            "flight_frames",
        }
        for key, subkeys in ENTRY_SUBKEYS.items():
            assert tuple(entry[key]) == subkeys

    wave = by_motion["wave"]
    # wave_s2 is infeasible and wave_s4 misrecognised: the choice is among s1 and s3.
    assert wave["recording_id"] in {"wave_s1", "wave_s3"}
    assert wave["subject"] in {"s1", "s3"}
    assert "among 3 correctly recognised candidates" in wave["reason"]
    assert wave["stability"]["n_infeasible"] == 0
    assert wave["stability"]["min_margin_after_m"] == pytest.approx(
        CANDIDATES[wave["recording_id"]][3]
    )
    assert wave["stability"]["min_margin_before_m"] == pytest.approx(-0.01)
    assert wave["stability"]["fraction_inside_after"] == 1.0
    assert 0 < wave["stability"]["fraction_inside_before"] < 1
    assert wave["fidelity"]["mean_abs_change_rad"] == pytest.approx(2 * 0.05 / 24, rel=1e-5)
    assert wave["fidelity"]["wbf_before"] is None  # no skeletons given
    jj = by_motion["jumping jack"]
    assert "none was recognised correctly" in jj["reason"]
    assert jj["files"]["webots"] == "jumping_jack/jumping_jack.motion"

    # The stored trajectory is the balanced one, all 24 joints, float32, original duration.
    rid = wave["recording_id"]
    traj = read_trajectory_parquet(tmp_path / wave["files"]["parquet"])
    assert list(traj.columns) == ["time_s", *NAO_JOINTS]
    assert wave["n_frames"] == len(traj) == len(angles[rid])
    assert wave["duration_s"] == pytest.approx((len(traj) - 1) / 30.0)
    assert_allclose(traj["LAnklePitch"], angles[rid]["LAnklePitch"] + 0.05, atol=1e-6)
    assert_allclose(traj["LShoulderPitch"], angles[rid]["LShoulderPitch"], atol=1e-7)
    naoqi = read_naoqi_json(tmp_path / wave["files"]["naoqi"])
    assert naoqi["time_s"].iloc[0] == pytest.approx(0.5)
    webots = read_webots_motion(tmp_path / wave["files"]["webots"])
    assert_allclose(webots["LAnklePitch"], traj["LAnklePitch"], atol=1e-6)

    table = pd.read_csv(tmp_path / "candidates.csv")
    assert len(table) == len(CANDIDATES)
    assert table["selected"].sum() == 2
    assert table.set_index("recording_id").loc["wave_s4", "rank"] == 0
    assert table.set_index("recording_id").loc["wave_s2", "score_stability"] == 0
    assert table.loc[table["eligible"], "typicality"].between(0, 1).all()
    assert table.groupby("motion")["is_medoid"].sum().to_dict() == {"jumping jack": 1, "wave": 1}
    assert not [p for p in tmp_path.rglob(".*")]  # atomic writes leave no temporaries


def test_build_is_deterministic_and_uses_precomputed_balance(tmp_path, inputs):
    angles, cands = inputs
    first = build_library(
        angles, cands, tmp_path / "a", dataset="d", synthetic=False, balance_fn=fake_balance
    )
    pre = {rid: fake_balance(df) for rid, df in angles.items()}

    def must_not_run(_):
        raise AssertionError("balance_fn called although results were given")

    second = build_library(
        angles, cands.sample(frac=1.0, random_state=3), tmp_path / "b", dataset="d",
        synthetic=False, balance_fn=must_not_run, balanced_by_recording=pre,
    )  # fmt: skip
    for lib in (first, second):
        lib.pop("created_utc")
    assert first == second
    assert (tmp_path / "a/wave/wave.motion").read_text() == (
        tmp_path / "b/wave/wave.motion"
    ).read_text()


def test_weights_from_settings_change_the_choice(tmp_path, inputs):
    angles, cands = inputs
    settings = Settings()
    settings.library.weight_confidence = 1.0
    settings.library.weight_typicality = 0.0
    settings.library.weight_stability = 0.0
    lib = build_library(
        angles, cands, tmp_path, dataset="d", synthetic=True, balance_fn=fake_balance,
        settings=settings,
    )  # fmt: skip
    wave = next(e for e in lib["entries"] if e["motion"] == "wave")
    assert wave["recording_id"] == "wave_s2"  # confidence only: the infeasible one wins
    assert lib["selection"]["weights"]["confidence"] == 1.0


def test_fidelity_with_skeletons_and_a_similarity_function(tmp_path, inputs):
    angles, cands = inputs
    positions = {rid: np.zeros((len(df), 25, 3)) for rid, df in angles.items()}

    def similarity(pos, ang):
        assert pos.shape == (len(ang), 25, 3)
        change = float(np.abs(ang["LAnklePitch"]).mean())
        return pd.DataFrame({"wbf": np.full(len(ang), 1 - change), "llf": np.ones(len(ang))})

    lib = build_library(
        angles, cands, tmp_path, dataset="d", synthetic=True, balance_fn=fake_balance,
        similarity_fn=similarity, positions_by_recording=positions,
    )  # fmt: skip
    fid = lib["entries"][0]["fidelity"]
    assert fid["wbf_before"] == pytest.approx(1.0)
    assert fid["wbf_after"] == pytest.approx(0.95, abs=1e-6)
    assert fid["llf_before"] == fid["llf_after"] == 1.0


def test_given_typicality_is_used(tmp_path, inputs):
    angles, cands = inputs
    cands = cands.assign(typicality=[0.1, 0.1, 1.0, 0.1, 0.5, 0.5])
    lib = build_library(
        angles, cands, tmp_path, dataset="d", synthetic=True, balance_fn=fake_balance
    )
    wave = next(e for e in lib["entries"] if e["motion"] == "wave")
    assert wave["recording_id"] == "wave_s3" and wave["score"]["typicality"] == 1.0


def test_missing_inputs_raise(tmp_path, inputs):
    angles, cands = inputs
    del angles["wave_s1"]
    with pytest.raises(DataContractError, match="wave_s1"):
        build_library(angles, cands, tmp_path, dataset="d", synthetic=True, balance_fn=fake_balance)
    with pytest.raises(DataContractError, match="confidence"):
        build_library(angles, cands.drop(columns=["confidence"]), tmp_path, dataset="d",
                      synthetic=True, balance_fn=fake_balance)  # fmt: skip
    assert not (tmp_path / "library.json").exists()


def test_stability_figures_column_variants():
    report = pd.DataFrame(
        {"margin_before": [-0.02, 0.01, np.nan, 0.03], "margin_after": [0.01, 0.02, 0.01, -0.005]}
    )
    fig = stability_figures(report)
    assert fig["min_margin_before_m"] == pytest.approx(-0.02)
    assert fig["min_margin_after_m"] == pytest.approx(-0.005)
    assert fig["fraction_inside_before"] == pytest.approx(0.5)
    assert fig["fraction_inside_after"] == pytest.approx(0.75)
    assert fig["n_infeasible"] == 1  # no feasible column: margin after < 0
    with pytest.raises(DataContractError, match="margin_before"):
        stability_figures(pd.DataFrame({"x": [1]}))


def test_nan_angles_name_the_recording(tmp_path, inputs):
    angles, cands = inputs
    angles["wave_s3"].loc[5, "LShoulderPitch"] = np.nan
    with pytest.raises(DataContractError, match="wave_s3"):
        build_library(angles, cands, tmp_path, dataset="d", synthetic=True, balance_fn=fake_balance)


def test_physics_gate_skips_a_failing_candidate_and_says_so(tmp_path, inputs):
    angles, cands = inputs
    checked: list[int] = []

    def physics(traj):  # wave_s1 (rank 1) and every jumping jack fail; wave_s3 passes
        rid_len = len(traj)
        checked.append(rid_len)
        fails = rid_len in (len(angles["wave_s1"]), len(angles["jumping jack_s1"]),
                            len(angles["jumping jack_s2"]))  # fmt: skip
        return {"physics_passed": not fails,
                "physics_reason": "fell at 50 N·m/rad after 1.00 s" if fails else "no fall",
                "physics_falls": int(fails)}  # fmt: skip

    lib = build_library(angles, cands, tmp_path, dataset="d", synthetic=True,
                        balance_fn=fake_balance, physics_fn=physics)  # fmt: skip
    assert [e["motion"] for e in lib["entries"]] == ["wave"]
    entry = lib["entries"][0]
    assert entry["recording_id"] == "wave_s3"
    assert entry["physics"]["physics_passed"] is True
    assert "1 better-ranked candidate failed it (rank 1 wave_s1: fell at 50" in entry["reason"]
    assert [u["motion"] for u in lib["unavailable"]] == ["jumping jack"]
    assert lib["unavailable"][0]["reason"].startswith(
        "no candidate passed the physics check (2 of 2"
    )
    assert not (tmp_path / "jumping_jack").exists()
    table = pd.read_csv(tmp_path / "candidates.csv")
    wave = table[table["motion"] == "wave"].set_index("recording_id")
    assert wave.loc["wave_s1", "physics_checked"] and not wave.loc["wave_s1", "selected"]
    assert wave.loc["wave_s3", "selected"] and not wave.loc["wave_s4", "physics_checked"]
    assert len(checked) == 4  # wave: s1, s3 (stops at the first pass); jumping jack: both
    on_disk = json.loads((tmp_path / "library.json").read_text())
    assert on_disk["unavailable"] == lib["unavailable"]


def test_gate_off_exports_the_top_ranked(tmp_path, inputs):
    angles, cands = inputs
    settings = Settings()
    settings.physics.gate_library = False
    lib = build_library(angles, cands, tmp_path, dataset="d", synthetic=True,
                        balance_fn=fake_balance, settings=settings)  # fmt: skip
    assert len(lib["entries"]) == 2 and lib["unavailable"] == []


def test_flight_note_says_nao_keeps_both_feet_down():
    from pipeline.library.build import _flight_note

    assert _flight_note(0) == ""
    note = _flight_note(12)
    assert "12 frames" in note and "NAO cannot jump" in note and "both feet" in note
