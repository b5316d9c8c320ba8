"""Check in headless Chromium that ``index.html`` opens and every image loads.

``index.html`` carries an inline script that, on ``window.load``, writes the number
of ``<img>`` elements and of those that loaded (``img.complete && img.naturalWidth > 0``)
to ``document.body.dataset.imagesTotal`` / ``imagesLoaded``. Chromium's ``--dump-dom``
prints the DOM after the page has run, and :func:`parse_image_counts` reads the two
``data-images-*`` attributes back.

Command line::

    python -m pipeline.report.check reports/index.html

prints the result as JSON and exits 0 when every image loaded, 1 when not, 2 when the
check could not run (no Chromium, timeout, no such file).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.layout import REPORT_HTML_FILE

#: Executable names tried, in order, when no browser is given.
BROWSER_NAMES: tuple[str, ...] = ("chromium", "chromium-browser", "google-chrome")


class BrowserCheckError(PipelineError):
    """The headless-browser check could not run (no browser, timeout, browser failure)."""


class BrowserNotFoundError(BrowserCheckError):
    """No Chromium executable was found."""


def find_chromium(chromium: str | None = None) -> str:
    """Path of the Chromium executable: ``chromium`` if given, else the first of :data:`BROWSER_NAMES` on PATH.

    Raises
    ------
    BrowserNotFoundError
        Nothing usable was found.
    """
    if chromium:
        found = shutil.which(chromium)
        if found:
            return found
        raise BrowserNotFoundError(f"browser {chromium!r} not found or not executable")
    for name in BROWSER_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise BrowserNotFoundError(
        "no Chromium found on PATH (looked for " + ", ".join(BROWSER_NAMES) + "); "
        "install it, e.g. Debian's `chromium` package"
    )


def chromium_command(
    browser: str, index_html: Path, user_data_dir: str | Path, budget_ms: int = 5000
) -> list[str]:
    """Return the headless Chromium command line that dumps ``index_html``'s DOM after it has loaded."""
    return [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={user_data_dir}",
        f"--virtual-time-budget={budget_ms}",
        "--allow-file-access-from-files",
        "--dump-dom",
        index_html.resolve().as_uri(),
    ]


_BODY = re.compile(r"<body\b([^>]*)>", re.IGNORECASE | re.DOTALL)


def parse_image_counts(dom: str) -> tuple[int | None, int | None]:
    """``(data-images-total, data-images-loaded)`` of the ``<body>`` tag of ``dom`` (``None`` if absent)."""
    m = _BODY.search(dom)
    if not m:
        return None, None
    attrs = m.group(1)

    def attr(name: str) -> int | None:
        a = re.search(rf'\b{name}\s*=\s*["\']?(\d+)', attrs)
        return int(a.group(1)) if a else None

    return attr("data-images-total"), attr("data-images-loaded")


def _run(cmd: list[str], timeout_s: float) -> tuple[int, str, str]:
    """Run ``cmd`` in its own process group; on timeout kill the whole group."""
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise BrowserCheckError(f"{cmd[0]} did not finish within {timeout_s:g} s") from None
    return proc.returncode, out, err


def check_report_in_browser(
    index_html: str | Path, chromium: str | None = None, timeout_s: float = 60
) -> dict:
    """Open ``index_html`` in headless Chromium and count the images that loaded.

    Parameters
    ----------
    index_html : str or Path
        The report page (``reports/index.html``).
    chromium : str, optional
        Browser executable (name or path); default: the first of :data:`BROWSER_NAMES` on PATH.
    timeout_s : float
        Wall-clock limit for the browser, seconds.

    Returns
    -------
    dict
        ``{"loaded": bool, "images_total": int | None, "images_loaded": int | None}``;
        ``loaded`` is true when the page's script ran and every image loaded.

    Raises
    ------
    BrowserNotFoundError
        No Chromium was found.
    BrowserCheckError
        The file does not exist, the browser timed out, or it failed without output.
    """
    index = Path(index_html)
    if not index.is_file():
        raise BrowserCheckError(f"{index}: no such report page")
    browser = find_chromium(chromium)
    with tempfile.TemporaryDirectory(
        prefix="kinect-nao-chromium-", ignore_cleanup_errors=True
    ) as profile:
        rc, dom, err = _run(chromium_command(browser, index, profile), timeout_s)
    if rc != 0 and not dom.strip():
        tail = err.strip().splitlines()[-1:] or ["no output"]
        raise BrowserCheckError(f"{browser} exited with status {rc}: {tail[0]}")
    total, loaded = parse_image_counts(dom)
    return {
        "loaded": total is not None and loaded is not None and loaded == total,
        "images_total": total,
        "images_loaded": loaded,
    }


def main(argv: list[str] | None = None) -> int:
    """``python -m pipeline.report.check INDEX_HTML``: 0 all images loaded, 1 not, 2 could not check."""
    parser = argparse.ArgumentParser(
        prog="python -m pipeline.report.check",
        description="Open the report in headless Chromium and check that every image loads.",
    )
    parser.add_argument("index_html", help=f"path of reports/{REPORT_HTML_FILE}")
    parser.add_argument(
        "--chromium", default=None, help="browser executable (default: found on PATH)"
    )
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds (default 60)")
    args = parser.parse_args(argv)
    try:
        result = check_report_in_browser(
            args.index_html, chromium=args.chromium, timeout_s=args.timeout
        )
    except BrowserCheckError as exc:
        print(f"report check: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    if not result["loaded"]:
        print(
            f"report check: {result['images_loaded']} of {result['images_total']} images loaded",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
