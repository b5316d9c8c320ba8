"""Missing optional inputs give "not run in this configuration"; missing metrics raise DataContractError."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest

from pipeline.errors import DataContractError
from pipeline.report import build_report
from tests.report.contract_files import Layout, write_experiments, write_summary
from tests.report.parse import html_images, markdown_tables


def _sections(md: str) -> dict[int, str]:
    parts = re.split(r"^## (\d+)\. .*$", md, flags=re.MULTILINE)
    return {int(parts[i]): parts[i + 1] for i in range(1, len(parts), 2)}


def test_only_summary_csv_gives_a_complete_report(tmp_path):
    layout = Layout(tmp_path)
    write_summary(layout, np.random.default_rng(0), ("kg10",))
    paths = build_report(layout.reports, layout.processed, layout.library)
    md = paths["report_md"].read_text()
    sections = _sections(md)
    assert sorted(sections) == [1, 2, 3, 4, 5, 6, 7]
    for i in (1, 3, 4, 5, 6, 7):
        assert "Not run in this configuration" in sections[i], i
    assert "Not run in this configuration" not in sections[2]
    assert "`data/processed/recordings.parquet` not found" in sections[1]
    assert "`reports/metrics/experiments.csv` not found" in sections[5]
    assert "`models/motion_library/library.json` not found" in sections[7]
    html = paths["index_html"].read_text()
    assert html.count('class="not-run"') == 6
    assert html_images(html) == ["figures/recognition-kg10.png"]
    # every section still names its source file
    for i in range(1, 8):
        assert "Source: " in sections[i], i


def test_experiments_without_optimiser_say_table_vi_not_run(tmp_path):
    layout = Layout(tmp_path)
    rng = np.random.default_rng(0)
    write_summary(layout, rng, ("kg10",))
    exp = write_experiments(layout, rng, ("kg10",))
    exp[exp["experiment"] == "kernel_size"].to_csv(layout.metrics / "experiments.csv", index=False)
    md = build_report(layout.reports, layout.processed, layout.library)["report_md"].read_text()
    sec = _sections(md)[5]
    assert "Optimiser experiment (Table VI): Not run in this configuration." in sec
    rows = markdown_tables(md)["1D-CNN hyper-parameter experiments on kg10 (mean over seeds)"]
    assert {r["Experiment"] for r in rows} == {"kernel_size"}
    assert "figures/experiments-kg10.png" in md


def test_no_metrics_raises_data_contract_error(tmp_path):
    layout = Layout(tmp_path)
    with pytest.raises(DataContractError, match=r"summary\.csv") as err:
        build_report(layout.reports, layout.processed, layout.library)
    assert "\n" not in str(err.value)
    assert not (layout.reports / "index.html").exists()


def test_empty_summary_raises(tmp_path):
    layout = Layout(tmp_path)
    layout.metrics.mkdir(parents=True)
    (layout.metrics / "summary.csv").write_text(
        "dataset,method,split,metric,mean,ci95_low,ci95_high,n_seeds\n"
    )
    with pytest.raises(DataContractError, match="no rows"):
        build_report(layout.reports, layout.processed, layout.library)


def test_summary_without_a_contract_column_raises(tmp_path):
    layout = Layout(tmp_path)
    df = write_summary(layout, np.random.default_rng(0), ("kg10",))
    df.drop(columns=["ci95_high"]).to_csv(layout.metrics / "summary.csv", index=False)
    with pytest.raises(DataContractError, match="missing column.*ci95_high"):
        build_report(layout.reports, layout.processed, layout.library)


def test_non_numeric_metric_raises(tmp_path):
    layout = Layout(tmp_path)
    df = write_summary(layout, np.random.default_rng(0), ("kg10",))
    df["mean"] = df["mean"].astype(object)
    df.loc[3, "mean"] = "high"
    df.to_csv(layout.metrics / "summary.csv", index=False)
    with pytest.raises(DataContractError, match="'mean' has non-numeric value 'high'"):
        build_report(layout.reports, layout.processed, layout.library)


def test_ledger_without_status_raises(tmp_path):
    layout = Layout(tmp_path)
    write_summary(layout, np.random.default_rng(0), ("kg10",))
    layout.processed.mkdir(parents=True)
    pd.DataFrame({"recording_id": ["a"], "dataset": ["kg10"]}).to_parquet(
        layout.processed / "recordings.parquet"
    )
    with pytest.raises(DataContractError, match=r"recordings\.parquet: missing column\(s\) status"):
        build_report(layout.reports, layout.processed, layout.library)


def test_broken_library_json_raises(tmp_path):
    layout = Layout(tmp_path)
    write_summary(layout, np.random.default_rng(0), ("kg10",))
    layout.library.mkdir(parents=True)
    (layout.library / "library.json").write_text(json.dumps({"entries": [{"recording_id": "x"}]}))
    with pytest.raises(DataContractError, match=r"entries\[0\] has no 'motion'"):
        build_report(layout.reports, layout.processed, layout.library)


def test_ledger_before_preprocessing_has_no_length_table(tmp_path):
    layout = Layout(tmp_path)
    write_summary(layout, np.random.default_rng(0), ("kg10",))
    layout.processed.mkdir(parents=True)
    pd.DataFrame(
        {
            "recording_id": ["a", "b"],
            "dataset": ["kg10"] * 2,
            "status": ["processed", "quarantined"],
            "reason_code": ["", "too_short"],
            "reason": ["", "3 frames"],
            "label": ["wave", ""],
        }
    ).to_parquet(layout.processed / "recordings.parquet")
    md = build_report(layout.reports, layout.processed, layout.library)["report_md"].read_text()
    assert "(preprocessing not run)" in md
    status = markdown_tables(md)["Recordings per dataset and status"]
    assert status == [{"Dataset": "kg10", "processed": "1", "quarantined": "1", "total": "2"}]
