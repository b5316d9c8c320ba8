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
    assert result["library"]["n_entries"] == 10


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
    assert lib["synthetic"] is True and len(lib["entries"]) == 10
    for entry in lib["entries"]:
        files = entry["files"]
        read_trajectory_parquet(lib_dir / files["parquet"])
        read_naoqi_json(lib_dir / files["naoqi"])
        read_webots_motion(lib_dir / files["webots"])
        read_ros_trajectory(lib_dir / files["ros"])


def test_report_numbers_equal_metric_files(e2e):
    from tests.report.parse import markdown_tables
    from tests.report.test_numbers import _check_recognition

    reports = Path(e2e["settings"].paths.reports_dir)
    summary = pd.read_csv(reports / "metrics" / "summary.csv")
    md = (reports / "report.md").read_text()
    assert _check_recognition(markdown_tables(md), summary) == 3 * 2  # methods × splits


def test_metric_tables_cover_every_method_split_and_seed(e2e):
    runs = pd.read_csv(Path(e2e["settings"].paths.reports_dir) / "metrics" / "runs.csv")
    assert set(runs["method"]) == {"cnn", "hmm", "mlp"}
    assert set(runs["split"]) == {"random", "subject"}
    assert runs.groupby(["method", "split"]).size().eq(2).all()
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
