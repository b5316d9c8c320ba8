"""Results of synthetic data are labelled "SYNTHETIC data" in headings, captions and figure titles."""

from __future__ import annotations

import re

import numpy as np

from pipeline.report import build_report
from pipeline.report import figures as figs
from tests.report.contract_files import Layout, write_all, write_ledger, write_summary
from tests.report.parse import markdown_tables

LABEL = "SYNTHETIC data"


def test_headings_and_captions_of_synthetic_results_are_labelled(full_report):
    md, html = full_report["md"], full_report["html"]
    headings = re.findall(r"^###? .*synthetic.*$", md, flags=re.MULTILINE)
    assert headings and all(LABEL in h for h in headings)
    assert "<h3>Dataset synthetic — SYNTHETIC data</h3>" in html
    assert "## 7. Motion library — synthetic — SYNTHETIC data" in md
    for caption in markdown_tables(md):
        if "synthetic" in caption.lower():
            assert LABEL in caption, caption
    for caption in re.findall(r"<caption>(.*?)</caption>", html):
        if "synthetic" in caption.lower():
            assert LABEL in caption, caption
    for alt in re.findall(r"!\[([^\]]*)\]\(figures/[^)]*synthetic[^)]*\)", md):
        assert LABEL in alt, alt
    assert 'class="synthetic-banner"' in html and md.count(f"> **{LABEL}") == 1


def test_real_rows_are_not_labelled(full_report):
    md = full_report["md"]
    assert "### Dataset kg10\n" in md
    assert "Recognition metrics on kg10 (test set" in md


def test_figure_titles_carry_the_label(tmp_path, monkeypatch):
    titles: dict[str, str] = {}
    save = figs.save_figure

    def recording_save(fig, path):
        titles[path.name] = figs.title_of(fig)
        return save(fig, path)

    monkeypatch.setattr(figs, "save_figure", recording_save)
    layout = write_all(tmp_path, seed=2)["layout"]
    build_report(layout.reports, layout.processed, layout.library)
    synthetic = {
        n: t for n, t in titles.items() if "synthetic" in n or n == "library-stability.png"
    }
    real = {n: t for n, t in titles.items() if "kg10" in n}
    assert len(synthetic) >= 7 and len(real) >= 7
    assert all(LABEL in t for t in synthetic.values()), synthetic
    assert not any(LABEL in t for t in real.values()), real


def test_ledger_source_synthetic_marks_a_dataset_with_another_name(tmp_path):
    layout = Layout(tmp_path)
    rng = np.random.default_rng(0)
    write_summary(layout, rng, ("gen01", "kg10"))
    write_ledger(
        layout,
        rng,
        ("gen01", "kg10"),
        source_of=lambda d: "synthetic" if d == "gen01" else "kinder-gator",
    )
    paths = build_report(layout.reports, layout.processed, layout.library)
    md = paths["report_md"].read_text()
    assert "### Dataset gen01 — SYNTHETIC data" in md
    assert "### Dataset kg10\n" in md
    assert "Recognition metrics on gen01 — SYNTHETIC data (test set" in md


def test_all_synthetic_title_and_no_label_for_real_only(tmp_path):
    synth = Layout(tmp_path / "s")
    write_summary(synth, np.random.default_rng(0), ("synthetic",))
    md = build_report(synth.reports, synth.processed, synth.library)["report_md"].read_text()
    assert md.splitlines()[0] == f"# Kinect → NAO motion pipeline: report — {LABEL}"

    real = Layout(tmp_path / "r")
    write_summary(real, np.random.default_rng(0), ("kg10",))
    paths = build_report(real.reports, real.processed, real.library, title="My run")
    md = paths["report_md"].read_text()
    assert md.splitlines()[0] == "# My run"
    assert "SYNTHETIC" not in md and "SYNTHETIC" not in paths["index_html"].read_text()
