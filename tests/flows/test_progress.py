"""One progress line per stage: counts, elapsed, ETA; throttled off a terminal; logged."""

from __future__ import annotations

from flows import common


def test_progress_line_has_counts_elapsed_and_eta(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("KINECT_NAO_LOG", str(tmp_path / "run.log"))
    now = [0.0]
    monkeypatch.setattr(common.time, "monotonic", lambda: now[0])
    p = common.Progress("train", total=4, unit="fits", every_s=10.0)
    for t in (10.0, 12.0, 15.0, 40.0):
        now[0] = t
        p.step()
    printed = capsys.readouterr().out.strip().splitlines()
    # not a terminal: the first step, then at most every 10 s, and the last
    assert printed[0] == "[train] 1/4 fits (10 s elapsed, ETA 30 s)"
    assert printed[-1] == "[train] 4/4 fits (40 s elapsed)"
    assert len(printed) == 2
    logged = (tmp_path / "run.log").read_text()
    assert logged.count("[train] ") == 4  # every step is in the run log


def test_durations_read_naturally():
    assert common._duration(5.2) == "5 s"
    assert common._duration(125) == "2 min 05 s"
    assert common._duration(3 * 3600 + 120) == "3 h 02 min"
