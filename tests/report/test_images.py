"""Every image of index.html exists and is a valid PNG; report.md references the same figures."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg

from pipeline.report import build_report
from tests.report.contract_files import write_all
from tests.report.parse import html_images, markdown_images

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_every_img_is_a_readable_png(full_report):
    reports = full_report["layout"].reports
    srcs = html_images(full_report["html"])
    assert len(srcs) == len(full_report["paths"]["figures"]) >= 15
    for src in srcs:
        assert src.startswith("figures/") and not Path(src).is_absolute()
        path = reports / src
        assert path.is_file(), src
        assert path.read_bytes()[:8] == PNG_MAGIC, src
        img = mpimg.imread(path)
        assert img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50, src


def test_markdown_references_the_same_figures(full_report):
    assert markdown_images(full_report["md"]) == html_images(full_report["html"])
    returned = [
        p.relative_to(full_report["layout"].reports).as_posix()
        for p in full_report["paths"]["figures"]
    ]
    assert returned == html_images(full_report["html"])


def test_balance_pngs_are_copied_and_broken_ones_skipped(full_report):
    srcs = html_images(full_report["html"])
    for d in ("kg10", "synthetic"):
        assert f"figures/balance-{d}-hip-ankle-roll.png" in srcs
        assert f"figures/balance-{d}-com-track.png" in srcs
    assert not any("broken" in s for s in srcs)
    assert "Skipped (not PNG files): `broken.png`" in full_report["md"]
    src = full_report["layout"].reports / "balance" / "synthetic_hip_ankle_roll.png"
    copy = full_report["layout"].reports / "figures" / "balance-synthetic-hip-ankle-roll.png"
    assert copy.read_bytes() == src.read_bytes()
    md = full_report["md"]
    assert "*Figure: synthetic_com_track.png (written by the robot stage) — SYNTHETIC data*" in md
    assert "*Figure: kg10_com_track.png (written by the robot stage)*" in md


def test_html_has_the_image_counting_script_and_captions(full_report):
    html = full_report["html"]
    assert (
        "document.body.dataset.imagesTotal" in html and "document.body.dataset.imagesLoaded" in html
    )
    assert "img.complete && img.naturalWidth > 0" in html
    assert html.count("<caption>") == html.count("<table")
    assert (
        "<link" not in html and "http://" not in html and "https://" not in html
    )  # self-contained


def test_stale_figures_of_an_earlier_run_are_removed(tmp_path):
    written = write_all(tmp_path, seed=1, datasets=("kg10",))
    layout = written["layout"]
    stale = layout.reports / "figures" / "confusion-old-dataset.png"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(PNG_MAGIC)
    paths = build_report(layout.reports, layout.processed, layout.library)
    assert not stale.exists()
    assert sorted(p.name for p in (layout.reports / "figures").glob("*.png")) == sorted(
        p.name for p in paths["figures"]
    )
