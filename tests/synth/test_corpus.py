"""The written corpus: ids and metadata, determinism, lengths, generator.json, ingest validation, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from flows.cli import main
from pipeline.config import ConfigError, SynthSettings, load_settings
from pipeline.ingest.canonical import MANIFEST_COLUMNS
from pipeline.joints import TRACKED
from pipeline.synth import (
    GENERATOR_VERSION,
    MOTION_NAMES,
    generate_corpus,
    models_from_settings,
    write_corpus,
)
from pipeline.synth.generate import RECORDING_ID_RE, make_subject, plan_for
from pipeline.synth.keyframes import MAX_FRAMES, MIN_FRAMES
from pipeline.synth.sensor import SensorModel


@pytest.fixture(scope="module")
def corpus_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("synthetic")
    write_corpus(out, subjects=2, repetitions=2, seed=0)
    return out


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def test_manifest_lists_every_subject_motion_and_repetition(corpus_dir: Path) -> None:
    manifest = pd.read_csv(corpus_dir / "manifest.csv", dtype={"repetition": int})
    assert list(manifest.columns) == list(MANIFEST_COLUMNS)
    assert len(manifest) == 2 * len(MOTION_NAMES) * 2
    assert set(manifest.subject) == {"s01", "s02"}
    assert set(manifest.motion) == set(MOTION_NAMES)
    assert set(manifest.repetition) == {1, 2}
    assert set(manifest.dataset) == {"synthetic"} and set(manifest.source) == {"synthetic"}
    assert manifest.recording_id.is_unique
    assert "syn_s02_squat_r2" in set(manifest.recording_id)
    assert all(RECORDING_ID_RE.match(r) for r in manifest.recording_id)
    for _, row in manifest.iterrows():
        assert (corpus_dir / row.path).is_file()
        assert row.recording_id == f"syn_{row.subject}_{row.motion}_r{row.repetition}"


def test_generator_json_records_version_and_every_parameter(corpus_dir: Path) -> None:
    info = json.loads((corpus_dir / "generator.json").read_text())
    assert info["version"] == GENERATOR_VERSION
    assert info["dataset"] == "synthetic" and "not recordings of real people" in info["note"]
    assert (info["seed"], info["subjects"], info["repetitions"]) == (0, 2, 2)
    assert info["motions"] == list(MOTION_NAMES)
    assert set(info["sensor"]) == set(SensorModel().to_dict())
    assert {"stature_min_m", "stature_max_m", "proportion_sd"} <= set(info["population"])
    assert {"distance_min_m", "height_max_m", "user_yaw_max_deg"} <= set(info["camera"])
    assert len(info["subjects_sampled"]) == 2 and info["n_recordings"] == 40
    assert "drillis_contini_fractions" in info["body_model"]


def test_same_seed_gives_byte_identical_files(corpus_dir: Path, tmp_path: Path) -> None:
    write_corpus(tmp_path, subjects=2, repetitions=2, seed=0)
    assert _files(tmp_path) == _files(corpus_dir)


def test_recordings_do_not_depend_on_corpus_size_but_on_the_seed(
    corpus_dir: Path, tmp_path: Path
) -> None:
    write_corpus(tmp_path / "big", subjects=3, repetitions=3, seed=0, motions=["squat", "bow"])
    big, small = _files(tmp_path / "big"), _files(corpus_dir)
    for name in ("syn_s01_squat_r1.csv", "syn_s02_bow_r2.csv"):
        assert big[name] == small[name]
    write_corpus(tmp_path / "other", subjects=1, repetitions=1, seed=1, motions=["squat"])
    assert (tmp_path / "other" / "syn_s01_squat_r1.csv").read_bytes() != small[
        "syn_s01_squat_r1.csv"
    ]


def test_rewrite_removes_stale_recordings(tmp_path: Path) -> None:
    write_corpus(tmp_path, subjects=2, repetitions=1, seed=0, motions=["bow"])
    (tmp_path / "notes.csv").write_text("mine\n")
    write_corpus(tmp_path, subjects=1, repetitions=1, seed=0, motions=["bow"])
    assert sorted(p.name for p in tmp_path.glob("*.csv")) == [
        "manifest.csv",
        "notes.csv",
        "syn_s01_bow_r1.contacts.csv",
        "syn_s01_bow_r1.csv",
    ]


def test_sequence_lengths_spread_over_45_to_120_frames_with_a_few_longer() -> None:
    n = []
    for s in range(1, 21):
        subject, _ = make_subject(0, s, 20)
        n += [plan_for(0, subject, m, r).n_frames for m in MOTION_NAMES for r in (1, 2, 3)]
    n = np.array(n)
    assert n.min() >= MIN_FRAMES and n.max() <= MAX_FRAMES
    assert np.percentile(n, 5) < 66 and np.percentile(n, 95) > 100
    assert 0.005 < np.mean(n > 120) < 0.08
    assert np.unique(n).size > 40


def test_half_hearted_repetitions_are_rare() -> None:
    flags = []
    for s in range(1, 11):
        subject, _ = make_subject(0, s, 10)
        flags += [
            plan_for(0, subject, m, r).half_hearted for m in MOTION_NAMES for r in range(1, 7)
        ]
    assert 0.01 < np.mean(flags) < 0.1


def test_clean_corpus_is_noise_free_and_regular() -> None:
    recs = generate_corpus(1, 1, 0, motions=["arms_overhead", "right_leg_side"], clean=True)
    assert [r.recording_id for r in recs] == [
        "syn_s01_arms_overhead_r1",
        "syn_s01_right_leg_side_r1",
    ]
    for rec in recs:
        assert (rec.states == TRACKED).all() and np.isfinite(rec.positions).all()
        np.testing.assert_allclose(np.diff(rec.time_s), 1 / 30)
        assert rec.extra["clean"] and rec.extra["n_dropped"] == 0


def test_every_generated_file_passes_ingest_validation(corpus_dir: Path) -> None:
    sources = pytest.importorskip("pipeline.ingest.sources")
    from pipeline.config import IngestSettings

    recordings, ledger = sources.ingest_directory("canonical", corpus_dir, IngestSettings())
    bad = ledger[ledger.status != "processed"]
    assert bad.empty, bad[["recording_id", "reason"]].to_string()
    assert len(recordings) == 40
    assert {r.dataset for r in recordings} == {"synthetic"}
    one = sources.read_recording_file(corpus_dir / "syn_s01_left_knee_raise_r1.csv")
    assert one.n_frames > 30


def test_settings_map_onto_the_models() -> None:
    s = load_settings(
        overrides=[
            "synth.noise_scale=0.5",
            "synth.camera_distance_max_m=2.5",
            "synth.motions=['bow']",
        ]
    )
    kwargs = models_from_settings(s.synth)
    assert kwargs["sensor_model"].noise_scale == 0.5
    assert kwargs["camera"].distance_max_m == 2.5
    assert kwargs["motions"] == ("bow",)
    assert models_from_settings(SynthSettings())["motions"] is None
    for bad in ("synth.noise_ar_coef=1.0", "synth.camera_distance_min_m=0.1", "synth.stature_min_m=2.0"):
        with pytest.raises(ConfigError):
            load_settings(overrides=[bad])
    # Motion names are the synth stage's table: it checks them before generating anything.
    from pipeline.synth.generate import iter_corpus

    bad_motion = load_settings(overrides=["synth.motions=['jump']"]).synth
    with pytest.raises(ConfigError, match="unknown motion 'jump'"):
        next(iter(iter_corpus(1, 1, motions=models_from_settings(bad_motion)["motions"])))


def test_cli_writes_the_corpus_and_reports_progress(tmp_path: Path, capsys) -> None:
    out = tmp_path / "syn"
    rc = main(["synth", "--out", str(out), "--subjects", "2", "--repetitions", "1", "--seed", "4",
               "--motions", "squat,left_leg_side"])  # fmt: skip
    assert rc == 0
    text = capsys.readouterr().out
    assert "s01 (1/2)" in text and "s02 (2/2)" in text and "wrote 4 recordings" in text
    manifest = pd.read_csv(out / "manifest.csv")
    assert sorted(manifest.motion.unique()) == ["left_leg_side", "squat"]
    assert json.loads((out / "generator.json").read_text())["seed"] == 4
    assert main(["synth", "--out", str(out), "--motions", "jump"]) == 2
    assert "unknown motion" in capsys.readouterr().err


def test_bad_requests_raise_config_errors() -> None:
    with pytest.raises(ConfigError, match="unknown motion"):
        generate_corpus(1, 1, 0, motions=["moonwalk"])
    with pytest.raises(ConfigError, match="≥ 1"):
        generate_corpus(0, 1, 0)
