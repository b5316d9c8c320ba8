"""The end-to-end flow on a tiny synthetic corpus: every stage for real, few epochs."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from tests.flows.conftest import tiny_settings


@pytest.fixture(scope="module")
def e2e(tmp_path_factory, prefect_harness):
    from flows.end_to_end import run_end_to_end

    root = tmp_path_factory.mktemp("e2e")
    settings = tiny_settings(root, experiments="true")
    result = run_end_to_end(settings)
    return {"root": root, "settings": settings, "result": result}


def test_report_and_library_written(e2e):
    result = e2e["result"]
    index = Path(result["report"]["index_html"])
    assert index.is_file() and Path(result["report"]["report_md"]).is_file()
    assert result["dataset"] == "synthetic"
    assert "SYNTHETIC" in index.read_text()
    # every motion is either exported or listed as not exported, with the reason
    lib = json.loads((Path(result["library"]["library_dir"]) / "library.json").read_text())
    unavailable = lib.get("unavailable", [])
    assert result["library"]["n_entries"] + len(unavailable) == 10
    assert all(u["reason"] for u in unavailable)


def test_library_exports_parse(e2e):
    from pipeline.library.parsers import (
        read_library,
        read_naoqi_json,
        read_ros_trajectory,
        read_trajectory_parquet,
        read_webots_motion,
    )

    lib_dir = Path(e2e["result"]["library"]["library_dir"])
    lib = read_library(lib_dir / "library.json")
    assert lib["synthetic"] is True
    assert len(lib["entries"]) + len(lib.get("unavailable", [])) == 10
    for entry in lib["entries"]:
        files = entry["files"]
        read_trajectory_parquet(lib_dir / files["parquet"])
        read_naoqi_json(lib_dir / files["naoqi"])
        read_webots_motion(lib_dir / files["webots"])
        read_ros_trajectory(lib_dir / files["ros"])


def test_exported_motions_respect_nao_limits(e2e):
    """Issue 10: every export starts at StandInit, stays inside NAO's position limits,
    and no joint moves faster than its velocity limit (from the .motion file itself)."""
    import numpy as np

    from pipeline.joints import NAO_V5_LIMITS, NAO_V5_VELOCITY_LIMITS
    from pipeline.library.parsers import read_library, read_webots_motion
    from pipeline.robot import STAND_INIT

    lib_dir = Path(e2e["result"]["library"]["library_dir"])
    lib = read_library(lib_dir / "library.json")
    for entry in lib["entries"]:
        traj = read_webots_motion(lib_dir / entry["files"]["webots"])
        t = traj["time_s"].to_numpy()
        for joint, (lo, hi) in NAO_V5_LIMITS.items():
            q = traj[joint].to_numpy()
            assert q[0] == pytest.approx(STAND_INIT.get(joint, 0.0), abs=1e-3), joint
            assert (q >= lo - 1e-4).all() and (q <= hi + 1e-4).all(), joint
            speed = np.abs(np.diff(q)) / np.diff(t)
            assert (speed <= NAO_V5_VELOCITY_LIMITS[joint] * (1 + 1e-3)).all(), joint


def test_report_numbers_equal_metric_files(e2e):
    from tests.report.parse import markdown_tables
    from tests.report.test_numbers import _check_recognition

    reports = Path(e2e["settings"].paths.reports_dir)
    summary = pd.read_csv(reports / "metrics" / "summary.csv")
    md = (reports / "report.md").read_text()
    methods = e2e["settings"].training.methods
    assert _check_recognition(markdown_tables(md), summary) == len(methods) * 2  # methods × splits


def test_metric_tables_cover_every_method_split_and_seed(e2e):
    runs = pd.read_csv(Path(e2e["settings"].paths.reports_dir) / "metrics" / "runs.csv")
    assert set(runs["method"]) == set(e2e["settings"].training.methods)
    assert set(runs["split"]) == {"random", "subject"}
    n_seeds = len(e2e["settings"].training.seeds)
    per_method = runs.groupby(["method", "split"]).size()
    cap = {"cnn_plus": e2e["settings"].cnn_plus.max_seeds or n_seeds}
    for (method, _split), n in per_method.items():
        assert n == min(n_seeds, cap.get(method, n_seeds)), method
    assert runs["accuracy"].between(0, 1).all()
    experiments = pd.read_csv(Path(e2e["settings"].paths.reports_dir) / "metrics" / "experiments.csv")
    assert {"kernel_size", "pool_size", "learning_rate", "optimizer"} <= set(experiments["experiment"])


def test_balance_outputs(e2e):
    reports = Path(e2e["settings"].paths.reports_dir)
    summary = pd.read_csv(reports / "balance" / "balance_summary.csv")
    assert set(summary["motion"]) >= {"left_leg_side", "squat"}
    assert (summary["fraction_inside_after"] >= summary["fraction_inside_before"] - 1e-9).all()
    processed = Path(e2e["settings"].paths.processed_dir) / "synthetic"
    frames = pd.read_parquet(processed / "balance_frames.parquet")
    outside = (frames["margin_after"] < 0) & frames["feasible"].astype(bool)
    assert not outside.any(), "no frame may be emitted as balanced while outside the support polygon"


def test_effective_configs_written(e2e):
    processed = Path(e2e["settings"].paths.processed_dir) / "synthetic"
    cfg = json.loads((processed / "config.json").read_text())
    assert cfg["preprocess"]["savgol_window"] == 13


def test_report_loads_in_headless_browser(e2e):
    import shutil

    from pipeline.report.check import check_report_in_browser

    if not any(shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome")):
        pytest.skip("no Chromium on this machine (.ci/run installs Debian's chromium)")
    result = check_report_in_browser(e2e["result"]["report"]["index_html"])
    assert result["loaded"] and result["images_total"] > 0
    assert result["images_loaded"] == result["images_total"]


def test_balanced_single_support_motions_and_joint_limits(e2e):
    """Issue 5: raw single-support motions leave the polygon somewhere, balanced ones never
    do unless flagged; balanced angles stay inside the joint limits."""
    from pipeline.joints import NAO_V5_LIMITS

    processed = Path(e2e["settings"].paths.processed_dir) / "synthetic"
    frames = pd.read_parquet(processed / "balance_frames.parquet")
    motions = pd.read_parquet(processed / "balance_recordings.parquet").set_index("recording_id")["motion"]
    frames["motion"] = frames["recording_id"].map(motions)
    for motion in ("left_leg_side", "right_leg_side", "left_knee_raise"):
        g = frames[frames["motion"] == motion]
        assert (g["margin_before"] < 0).any(), motion
        ok = g["feasible"].astype(bool)
        assert (g.loc[ok, "margin_after"] >= 0).all(), motion
    balanced = pd.read_parquet(processed / "balanced.parquet")
    for joint, (lo, hi) in NAO_V5_LIMITS.items():
        values = balanced[joint].to_numpy()
        assert (values >= lo - 1e-6).all() and (values <= hi + 1e-6).all(), joint
    assert (balanced["LHipYawPitch"] == balanced["RHipYawPitch"]).all()


def test_predict_on_a_canonical_csv(e2e, capsys):
    from flows.cli import main

    settings = e2e["settings"]
    raw = Path(settings.synth.out_dir)
    manifest = pd.read_csv(raw / "manifest.csv")
    row = manifest[manifest["motion"] == "squat"].iloc[0]
    model = Path(settings.paths.models_dir) / "synthetic" / "cnn"
    assert main(["predict", str(raw / row["path"]), "--model", str(model), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["predicted"] in set(manifest["motion"])
    assert sum(out["probabilities"].values()) == pytest.approx(1.0, abs=1e-5)
    assert out["n_frames"] > 30


def test_predict_on_a_kinder_gator_file(e2e, capsys, kinder_gator_dir):
    from flows.cli import main

    file = sorted((kinder_gator_dir / "Adults").glob("*Bow*.csv"))[0]
    model = Path(e2e["settings"].paths.models_dir) / "synthetic" / "cnn"
    assert main(["predict", str(file), "--model", str(model)]) == 0
    text = capsys.readouterr().out
    assert file.name in text and "p = " in text


def test_predict_bad_file_is_one_line_error(e2e, tmp_path, capsys):
    from flows.cli import main

    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,foo\n1,2\n")
    model = Path(e2e["settings"].paths.models_dir) / "synthetic" / "cnn"
    assert main(["predict", str(bad), "--model", str(model)]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err
