"""The report's stability figures are written as PNGs."""

from __future__ import annotations

from pipeline.robot import abtn_balance
from pipeline.robot.plots import plot_com_track, plot_hip_ankle_roll
from tests.robot.conftest import motion

PNG = b"\x89PNG\r\n\x1a\n"


def test_figures_are_png_files(tmp_path) -> None:
    raw = motion(45, RHipRoll=-0.5, RHipPitch=-0.3)
    balanced, report = abtn_balance(raw)
    assert set(report["support"]) == {"double", "left"}
    for fn, name in ((plot_hip_ankle_roll, "roll.png"), (plot_com_track, "com.png")):
        out = fn(raw, balanced, report, tmp_path / "figs" / name)
        assert out == tmp_path / "figs" / name
        data = out.read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == ["com.png", "roll.png"]


def test_figures_without_time_column_or_single_support(tmp_path) -> None:
    raw = motion(20, LHipPitch=-0.5, RHipPitch=-0.5).drop(columns=["time_s"])
    balanced, report = abtn_balance(raw)
    assert plot_com_track(raw, balanced, report, tmp_path / "c.png").read_bytes().startswith(PNG)
    assert (
        plot_hip_ankle_roll(raw, balanced, report, tmp_path / "r.png", threshold_deg=3)
        .read_bytes()
        .startswith(PNG)
    )


def test_com_track_of_the_planned_balance(tmp_path) -> None:
    from pipeline.robot import balance_trajectory
    from tests.robot.conftest import synthetic_frames

    raw = synthetic_frames("left_leg_side")
    balanced, report = balance_trajectory(raw)
    path = plot_com_track(raw, balanced, report, tmp_path / "planned.png")
    assert path.read_bytes()[:8] == PNG
