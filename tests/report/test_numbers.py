"""The report's numbers equal the files they come from (parsed back from report.md and index.html)."""

from __future__ import annotations

import re

import pandas as pd
import pytest

from pipeline.report.artifacts import report_tables_for_artifacts
from pipeline.report.load import load_report_data
from tests.report.parse import html_tables, markdown_tables, parse_ci

PAPER = {"cnn": 95.0, "mlp": 92.3, "hmm": 89.7}
METRIC_COLUMNS = {
    "accuracy": "Accuracy, %",
    "precision_macro": "Precision (macro), %",
    "sensitivity_macro": "Sensitivity (macro), %",
    "specificity_macro": "Specificity (macro), %",
    "f1_macro": "F1 (macro), %",
}
HALF_ULP_2DP = 0.005 + 1e-9  # a value shown with 2 decimals is within this of the file's value


def _label(d: str) -> str:
    return f"{d} — SYNTHETIC data" if d == "synthetic" else d


def _recognition_tables(tables: dict, dataset: str) -> list[dict]:
    return tables[f"Recognition metrics on {_label(dataset)} (test set; mean [95 % CI] over seeds)"]


def _check_recognition(tables: dict, summary: pd.DataFrame) -> int:
    checked = 0
    for (d, method, split), g in summary.groupby(["dataset", "method", "split"]):
        rows = _recognition_tables(tables, d)
        assert len(rows) == summary[summary["dataset"] == d].groupby(["method", "split"]).ngroups
        (row,) = [r for r in rows if r["Method"].split()[0] == method and r["Split"] == split]
        for _, r in g.iterrows():
            mean, lo, hi = parse_ci(row[METRIC_COLUMNS[r["metric"]]])
            assert mean == pytest.approx(r["mean"] * 100, abs=HALF_ULP_2DP)
            assert lo == pytest.approx(r["ci95_low"] * 100, abs=HALF_ULP_2DP)
            assert hi == pytest.approx(r["ci95_high"] * 100, abs=HALF_ULP_2DP)
        n_acc = int(g.loc[g["metric"] == "accuracy", "n_seeds"].iloc[0])
        assert int(row["n_seeds"]) == n_acc
        paper = row["Accuracy, % — paper (reported)"]
        if method in PAPER:  # the paper reports CNN, MLP and HMM only
            assert float(paper) == PAPER[method]
        else:
            assert paper == "–"
        checked += 1
    return checked


def test_markdown_recognition_numbers_equal_summary_csv(full_report):
    summary = pd.read_csv(full_report["layout"].metrics / "summary.csv")
    n = _check_recognition(markdown_tables(full_report["md"]), summary)
    assert n == 2 * 3 * 2  # datasets × methods × splits


def test_html_recognition_numbers_equal_summary_csv(full_report):
    summary = pd.read_csv(full_report["layout"].metrics / "summary.csv")
    n = _check_recognition(html_tables(full_report["html"]), summary)
    assert n == 12


def test_a_changed_metric_file_changes_the_report(tmp_path):
    """The numbers are read, not typed: the same layout with other random numbers shows other numbers."""
    import numpy as np

    from pipeline.report import build_report
    from tests.report.contract_files import Layout, write_summary

    layout = Layout(tmp_path)
    cells = []
    for seed in (1, 2):
        summary = write_summary(layout, np.random.default_rng(seed), ("kg10",))
        build_report(layout.reports, layout.processed, layout.library)
        tables = markdown_tables((layout.reports / "report.md").read_text())
        assert _check_recognition(tables, summary) == 6
        cells.append([r["Accuracy, %"] for r in _recognition_tables(tables, "kg10")])
    assert cells[0] != cells[1]


def test_paper_values_are_marked_reported(full_report):
    tables = markdown_tables(full_report["md"])
    paper = tables["Accuracy reported by the paper on its own dataset — paper (reported)"]
    assert {r["Method (paper's name)"]: float(r["accuracy, %"]) for r in paper} == {
        "1D-CNN": 95.0,
        "NN": 92.3,
        "HMM": 89.7,
    }
    assert "paper (reported)" in full_report["html"]


def test_ledger_tables_equal_ledger(full_report):
    ledger = pd.read_parquet(full_report["layout"].processed / "recordings.parquet")
    tables = markdown_tables(full_report["md"])
    status = {
        r["Dataset"]: r
        for r in tables[
            "Recordings per dataset and status (rows marked SYNTHETIC data are synthetic)"
        ]
    }
    for d, g in ledger.groupby("dataset"):
        row = status[_label(d)]
        assert int(row["processed"]) == (g["status"] == "processed").sum()
        assert int(row["quarantined"]) == (g["status"] == "quarantined").sum()
        assert int(row["total"]) == len(g)
    reasons = tables[
        "Quarantined recordings by reason code (rows marked SYNTHETIC data are synthetic)"
    ]
    q = ledger[ledger["status"] == "quarantined"]
    expected = q.groupby(["dataset", "reason_code"]).size()
    assert len(reasons) == len(expected)
    for r in reasons:
        d = r["Dataset"].split(" — ")[0]
        assert int(r["count"]) == expected[(d, r["reason_code"])]
        assert r["example reason"] in set(q.loc[q["reason_code"] == r["reason_code"], "reason"])
    classes = tables[
        "Processed recordings per class (ledger column 'label') (rows marked SYNTHETIC data are synthetic)"
    ]
    p = ledger[ledger["status"] == "processed"]
    assert sum(int(r["recordings"]) for r in classes) == len(p)
    lengths = {
        r["Dataset"]: r
        for r in tables[
            "Lengths of processed recordings (rows marked SYNTHETIC data are synthetic)"
        ]
    }
    for d, g in p.groupby("dataset"):
        assert int(lengths[_label(d)]["n_frames max"]) == int(g["n_frames"].max())
        assert float(lengths[_label(d)]["duration_s median"]) == pytest.approx(
            g["duration_s"].median(), abs=0.005 + 1e-9
        )


def test_training_table_equals_history(full_report):
    h = pd.read_csv(full_report["layout"].metrics / "history.csv")
    last = h.sort_values("epoch").groupby(["dataset", "split", "seed"]).tail(1)
    rows = markdown_tables(full_report["md"])[
        "1D-CNN training curves: values at each seed's last epoch, mean over seeds (rows marked SYNTHETIC data are synthetic)"
    ]
    measured = [r for r in rows if not r["Dataset"].startswith("paper")]
    assert len(measured) == 4
    for r in measured:
        g = last[(last["dataset"] == r["Dataset"].split(" — ")[0]) & (last["split"] == r["Split"])]
        assert float(r["train accuracy, %"]) == pytest.approx(
            g["accuracy"].mean() * 100, abs=HALF_ULP_2DP
        )
        assert float(r["val loss"]) == pytest.approx(g["val_loss"].mean(), abs=5e-5 + 1e-9)
        assert int(r["seeds"]) == 3
    (paper,) = [r for r in rows if r["Dataset"].startswith("paper (reported)")]
    assert float(paper["train accuracy, %"]) == 98.30 and float(paper["val loss"]) == 0.76


def test_experiment_tables_equal_experiments_csv(full_report):
    exp = pd.read_csv(full_report["layout"].metrics / "experiments.csv", dtype={"value": str})
    tables = markdown_tables(full_report["md"])
    for d in ("kg10", "synthetic"):
        e = exp[exp["dataset"] == d]
        rows = tables[f"1D-CNN hyper-parameter experiments on {_label(d)} (mean over seeds)"]
        order = [r["Experiment"] for r in rows]
        assert order == sorted(
            order, key=["kernel_size", "pool_size", "learning_rate"].index
        )  # the paper's order
        assert [r["value"] for r in rows if r["Experiment"] == "kernel_size"] == [
            "3",
            "4",
            "5",
            "7",
            "200",
        ]
        for r in rows:
            g = e[(e["experiment"] == r["Experiment"]) & (e["value"] == r["value"])]
            if r["value"] == "200":  # could not be built: empty accuracies, the error is shown
                assert (r["train accuracy, %"], r["test accuracy, %"]) == ("–", "–")
                assert r["note"] == "kernel_size 200 exceeds the input length 120"
                continue
            assert float(r["test accuracy, %"]) == pytest.approx(
                g["test_accuracy"].mean() * 100, abs=HALF_ULP_2DP
            )
            assert int(r["seeds"]) == 2 and r["note"] == ""
        hmm = tables[
            f"HMM states × symbols grid on {_label(d)} (value: states x symbols; mean over seeds)"
        ]
        assert [r["value"] for r in hmm] == ["10x12", "5x12", "5x24"]
        for r in hmm:
            g = e[(e["experiment"] == "hmm_grid") & (e["value"] == r["value"])]
            assert float(r["val accuracy, %"]) == pytest.approx(
                g["val_accuracy"].mean() * 100, abs=HALF_ULP_2DP
            )
        opt = tables[f"Optimisers (Table VI analogue) on {_label(d)}"]
        names = {
            "Adam": "adam",
            "AdaMax": "adamax",
            "Nadam": "nadam",
            "RMSProp": "rmsprop",
            "SGD + momentum": "sgd",
        }
        paper = {"adam": 95.0, "adamax": 94.54, "nadam": 92.72, "rmsprop": 89.09, "sgd": 89.0}
        assert len(opt) == 5
        for r in opt:
            g = e[(e["experiment"] == "optimizer") & (e["value"] == names[r["Optimiser"]])]
            assert float(r["val accuracy, %"]) == pytest.approx(
                g["val_accuracy"].mean() * 100, abs=HALF_ULP_2DP
            )
            assert (
                float(r["accuracy, % — paper (reported) (Table VI)"])
                == paper[names[r["Optimiser"]]]
            )


def test_balance_table_equals_balance_summary(full_report):
    b = pd.read_csv(full_report["layout"].reports / "balance" / "balance_summary.csv")
    rows = markdown_tables(full_report["md"])[
        "ABTN balance: CoM margin to the support polygon before and after balancing (rows marked SYNTHETIC data are synthetic)"
    ]
    assert len(rows) == len(b)
    for r in rows:
        (src,) = b[
            (b["dataset"] == r["Dataset"].split(" — ")[0]) & (b["motion"] == r["motion"])
        ].to_dict("records")
        assert int(r["frames"]) == src["n_frames"]
        assert int(r["infeasible frames"]) == src["n_infeasible"]
        assert float(r["min margin before, m"]) == pytest.approx(
            src["min_margin_before_m"], abs=5e-5 + 1e-12
        )
        assert float(r["min margin after, m"]) == pytest.approx(
            src["min_margin_after_m"], abs=5e-5 + 1e-12
        )
        assert float(r["inside before, %"]) == pytest.approx(
            src["fraction_inside_before"] * 100, abs=0.05 + 1e-9
        )
        assert float(r["inside after, %"]) == pytest.approx(
            src["fraction_inside_after"] * 100, abs=0.05 + 1e-9
        )


def test_library_tables_equal_library_json(full_report):
    lib = full_report["written"]["library"]
    tables = markdown_tables(full_report["md"])
    entries = tables[
        "Motion library (synthetic — SYNTHETIC data): chosen exemplar per motion and its score"
    ]
    figures = tables[
        "Motion library (synthetic — SYNTHETIC data): stability and fidelity before / after balancing"
    ]
    files = tables["Motion library (synthetic — SYNTHETIC data): exported files"]
    assert [r["Motion"] for r in entries] == [e["motion"] for e in lib["entries"]]
    for r, f, links, e in zip(entries, figures, files, lib["entries"], strict=True):
        assert r["recording"] == e["recording_id"] and r["reason"] == e["reason"]
        for k in ("total", "confidence", "typicality", "stability"):
            col = "score" if k == "total" else k
            assert float(r[col]) == pytest.approx(e["score"][k], abs=5e-4 + 1e-12)
        assert float(f["min margin after, m"]) == pytest.approx(
            e["stability"]["min_margin_after_m"], abs=5e-5 + 1e-12
        )
        assert float(f["WBF after"]) == pytest.approx(e["fidelity"]["wbf_after"], abs=5e-4 + 1e-12)
        assert int(f["infeasible frames"]) == e["stability"]["n_infeasible"]
        assert (
            links["NAOqi JSON"]
            == f"[naoqi.json](../models/motion_library/{e['motion']}/naoqi.json)"
        )
    assert files[2]["ROS JSON"] == "ros_trajectory.json (missing)"


def test_html_links_point_at_library_files(full_report):
    reports = full_report["layout"].reports
    hrefs = re.findall(r'<a href="(\.\./models/[^"]+)"', full_report["html"])
    assert len(hrefs) == 11  # 3 entries × 4 exports, one missing on disk
    for h in hrefs:
        assert (reports / h).resolve().is_file()


def test_artifacts_carry_the_same_numbers(full_report):
    layout = full_report["layout"]
    data = load_report_data(layout.reports, layout.processed, layout.library)
    arts = report_tables_for_artifacts(data)
    keys = [k for k, _ in arts]
    assert len(keys) == len(set(keys))
    assert all(re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", k) for k in keys)
    assert {
        "recognition-summary",
        "paper-reported",
        "dataset-summary",
        "training-curves",
        "experiments",
        "balance-summary",
        "motion-library",
    } <= set(keys)
    rows = dict(arts)["recognition-summary"]
    assert isinstance(rows, list) and len(rows) == 12
    md_rows = markdown_tables(full_report["md"])
    for r in rows:
        d = r["Dataset"].split(" — ")[0]
        (same,) = [
            m
            for m in _recognition_tables(md_rows, d)
            if m["Method"] == r["Method"] and m["Split"] == r["Split"]
        ]
        assert {k: v for k, v in r.items() if k != "Dataset"} == same
    assert (
        isinstance(dict(arts)["dataset-summary"], str)
        and "**Table:" in dict(arts)["dataset-summary"]
    )


def test_percent_scaled_summary_shows_the_same_numbers(tmp_path):
    """A summary.csv written in percent (values > 1) is shown as is, not multiplied again."""
    import numpy as np

    from pipeline.report import build_report
    from tests.report.contract_files import Layout, write_summary

    layout = Layout(tmp_path)
    summary = write_summary(layout, np.random.default_rng(3), ("kg10",))
    pct = summary.copy()
    for c in ("mean", "ci95_low", "ci95_high"):
        pct[c] = pct[c] * 100
    pct.to_csv(layout.metrics / "summary.csv", index=False)
    build_report(layout.reports, layout.processed, layout.library)
    tables = markdown_tables((layout.reports / "report.md").read_text())
    assert _check_recognition(tables, summary) == 6
