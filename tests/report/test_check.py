"""The headless-browser check: plumbing with a fake browser, and the real one when installed."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from pipeline.report import check
from pipeline.report.check import (
    BrowserCheckError,
    BrowserNotFoundError,
    check_report_in_browser,
    chromium_command,
    find_chromium,
    parse_image_counts,
)
from tests.report.parse import html_images


def _fake_browser(tmp_path: Path, body: str, name: str = "fake-chromium") -> str:
    """An executable that prints ``body`` (and records its arguments) like ``chromium --dump-dom``."""
    script = tmp_path / name
    script.write_text(f'#!/bin/sh\necho "$@" > {tmp_path / "args.txt"}\n{body}\n')
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return str(script)


@pytest.fixture
def page(tmp_path) -> Path:
    p = tmp_path / "index.html"
    p.write_text("<html><body></body></html>")
    return p


def test_parse_image_counts():
    dom = '<html><head></head><body class="x" data-images-total="12" data-images-loaded="11"><p>'
    assert parse_image_counts(dom) == (12, 11)
    assert parse_image_counts("<html><body><img></body></html>") == (None, None)
    assert parse_image_counts("no html") == (None, None)


def test_command_has_the_required_flags(tmp_path):
    cmd = chromium_command("/usr/bin/chromium", tmp_path / "index.html", tmp_path / "profile")
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--virtual-time-budget=5000",
        "--allow-file-access-from-files",
        "--dump-dom",
    ):
        assert flag in cmd
    assert f"--user-data-dir={tmp_path / 'profile'}" in cmd
    assert cmd[-1] == (tmp_path / "index.html").resolve().as_uri()


def test_no_browser_raises_a_clear_error(monkeypatch, tmp_path, page):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(BrowserNotFoundError, match="chromium, chromium-browser, google-chrome"):
        find_chromium()
    with pytest.raises(BrowserNotFoundError):
        check_report_in_browser(page)
    assert check.main([str(page)]) == 2


def test_fake_browser_all_loaded(tmp_path, page, capsys):
    fake = _fake_browser(
        tmp_path, 'echo \'<html><body data-images-total="3" data-images-loaded="3"></body></html>\''
    )
    assert check_report_in_browser(page, chromium=fake) == {
        "loaded": True,
        "images_total": 3,
        "images_loaded": 3,
    }
    args = (tmp_path / "args.txt").read_text()
    assert "--user-data-dir=" in args and page.resolve().as_uri() in args
    assert check.main([str(page), "--chromium", fake]) == 0
    assert json.loads(capsys.readouterr().out)["loaded"] is True


def test_fake_browser_missing_image_fails(tmp_path, page):
    fake = _fake_browser(tmp_path, 'echo \'<body data-images-total="3" data-images-loaded="2">\'')
    assert check_report_in_browser(page, chromium=fake)["loaded"] is False
    assert check.main([str(page), "--chromium", fake]) == 1


def test_script_did_not_run_is_not_loaded(tmp_path, page):
    fake = _fake_browser(tmp_path, "echo '<html><body></body></html>'")
    assert check_report_in_browser(page, chromium=fake) == {
        "loaded": False,
        "images_total": None,
        "images_loaded": None,
    }


def test_browser_failure_and_timeout_raise(tmp_path, page):
    broken = _fake_browser(tmp_path, "echo 'cannot open display' >&2; exit 3", name="broken")
    with pytest.raises(BrowserCheckError, match="status 3: cannot open display"):
        check_report_in_browser(page, chromium=broken)
    slow = _fake_browser(tmp_path, "sleep 30", name="slow")
    with pytest.raises(BrowserCheckError, match="did not finish within 1 s"):
        check_report_in_browser(page, chromium=slow, timeout_s=1)


def test_missing_page_raises(tmp_path):
    with pytest.raises(BrowserCheckError, match="no such report page"):
        check_report_in_browser(tmp_path / "nope.html", chromium="sh")


@pytest.fixture
def browser() -> str:
    """The installed Chromium, or skip (requested before ``full_report`` so a skip costs nothing)."""
    try:
        return find_chromium()
    except BrowserNotFoundError:
        pytest.skip(
            "Chromium is not installed (install Debian's `chromium` to run the browser check)"
        )


def test_report_loads_in_headless_chromium(browser, full_report):
    index = full_report["paths"]["index_html"]
    result = check_report_in_browser(index, chromium=browser, timeout_s=90)
    n = len(html_images(full_report["html"]))
    assert result == {"loaded": True, "images_total": n, "images_loaded": n}


def test_headless_chromium_sees_a_missing_image(browser, tmp_path):
    page = tmp_path / "index.html"
    (tmp_path / "not-an-image.png").write_text("plain text")
    page.write_text(
        '<html><body><img src="missing.png"><img src="not-an-image.png">'
        "<script>window.addEventListener('load', function () {"
        "var i = Array.prototype.slice.call(document.images);"
        "document.body.dataset.imagesTotal = String(i.length);"
        "document.body.dataset.imagesLoaded = String(i.filter(function (x) {"
        "return x.complete && x.naturalWidth > 0; }).length); });</script></body></html>"
    )
    assert check_report_in_browser(page, chromium=browser) == {
        "loaded": False,
        "images_total": 2,
        "images_loaded": 0,
    }
