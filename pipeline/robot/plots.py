"""Stability figures for the report: the paper's Fig. 5 / Fig. 6 analogues and CoM tracks.

Matplotlib's object-oriented API with the Agg canvas (no pyplot, no global backend
change); PNGs are written atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pipeline.atomic import write_with_atomic
from pipeline.robot.angles import J, joint_matrix
from pipeline.robot.com_plan import nominal_stance
from pipeline.robot.kinematics import sole_transforms_matrix
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    RIGHT,
    relative_transform,
    sole_outline,
    support_polygons,
)

_PHASE_COLOURS = {"left": "#1f77b4", "right": "#d62728", "double": "#7f7f7f"}


def _time_axis(df: pd.DataFrame) -> tuple[np.ndarray, str]:
    if "time_s" in df.columns:
        return df["time_s"].to_numpy(dtype=np.float64), "time (s)"
    return np.arange(len(df), dtype=np.float64), "frame"


def _save(fig: Figure, path: str | Path) -> Path:
    FigureCanvasAgg(fig)
    return write_with_atomic(
        Path(path), lambda tmp: fig.savefig(tmp, format="png", dpi=120), suffix=".png"
    )


def _shade_support(ax: Axes, t: np.ndarray, support: np.ndarray) -> None:
    """Shade the single-support spans of ``support`` ("left"/"right") behind a time series."""
    if len(t) == 0:
        return
    dt = np.median(np.diff(t)) if len(t) > 1 else 1.0
    change = np.flatnonzero(support[1:] != support[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(t)]])
    for a, b in zip(starts, ends, strict=True):
        phase = support[a]
        if phase in ("left", "right"):
            ax.axvspan(
                t[a] - dt / 2, t[b - 1] + dt / 2, color=_PHASE_COLOURS[phase], alpha=0.08, lw=0
            )


def plot_hip_ankle_roll(
    raw_df: pd.DataFrame,
    balanced_df: pd.DataFrame,
    report_df: pd.DataFrame,
    path: str | Path,
    threshold_deg: float = 2.0,
) -> Path:
    """Raw and processed hip-roll / ankle-roll traces (the paper's Figs. 5 and 6).

    Parameters
    ----------
    raw_df, balanced_df : DataFrame
        Input and output angle tables of :func:`~pipeline.robot.abtn.balance_trajectory`
        (radians; ``time_s`` used for the x axis when present).
    report_df : DataFrame
        Its report (``support`` shades the single-support spans).
    path : str or Path
        PNG to write.
    threshold_deg : float
        The balance-leg threshold band, degrees (paper: 2°).

    Returns
    -------
    Path
        ``path``.
    """
    t, xlabel = _time_axis(raw_df)
    support = (
        report_df["support"].astype(str).to_numpy() if "support" in report_df else np.array([])
    )
    fig = Figure(figsize=(9, 6.5))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, df, title in (
        (axes[0], raw_df, "Raw joint angles (cf. paper Fig. 5)"),
        (axes[1], balanced_df, "After ABTN roll control (cf. paper Fig. 6)"),
    ):
        q = np.degrees(joint_matrix(df))
        lhr, rhr = q[:, J["LHipRoll"]], q[:, J["RHipRoll"]]
        _shade_support(ax, t, support)
        ax.axhspan(-threshold_deg, threshold_deg, color="red", alpha=0.07, lw=0)
        ax.axhline(threshold_deg, color="red", ls=":", lw=1)
        ax.axhline(-threshold_deg, color="red", ls=":", lw=1)
        ax.plot(t, lhr, color="#1f77b4", lw=1.6, label="LHipRoll")
        ax.plot(t, rhr, color="#ff7f0e", lw=1.6, label="RHipRoll")
        ax.plot(t, q[:, J["LAnkleRoll"]], color="#1f77b4", ls="--", lw=1.2, label="LAnkleRoll")
        ax.plot(t, q[:, J["RAnkleRoll"]], color="#ff7f0e", ls="--", lw=1.2, label="RAnkleRoll")
        ax.plot(t, lhr + rhr, color="red", lw=1.2, label="LHipRoll − (−RHipRoll)")
        ax.set_ylabel("angle (deg)")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7, ncol=3)
    axes[1].set_xlabel(
        xlabel + f"   (shaded: single support, blue left / red right; band ±{threshold_deg:g}°)"
    )
    fig.tight_layout()
    return _save(fig, path)


def _sole_panel(ax: Axes, phase: str, m: np.ndarray, report_df: pd.DataFrame, q_bal: np.ndarray,
                model: RobotModel) -> None:  # fmt: skip
    """Draw one support phase's panel: sole outline(s), CoM (and ZMP) tracks.

    Drawn in the phase's reference sole frame, millimetres.
    """
    code = {"double": DOUBLE, "left": LEFT, "right": RIGHT}[phase]
    foot = "right" if code == RIGHT else "left"
    outline = np.vstack([sole_outline(foot), sole_outline(foot)[:1]])
    ax.fill(outline[:, 1] * 1000, outline[:, 0] * 1000, color="#2ca02c", alpha=0.12)
    ax.plot(outline[:, 1] * 1000, outline[:, 0] * 1000, color="#2ca02c", lw=1.2, label=f"{foot} sole")
    if code == DOUBLE and m.any():
        soles = sole_transforms_matrix(q_bal[m], model)
        rel = relative_transform(soles[:, 0], soles[:, 1])
        k = len(rel) // 2
        pts = np.column_stack([sole_outline("right"), np.zeros(10)]) @ rel[k, :3, :3].T + rel[k, :3, 3]
        pts = np.vstack([pts, pts[:1]])
        ax.plot(pts[:, 1] * 1000, pts[:, 0] * 1000, color="#2ca02c", lw=1.0, ls="--", label="right sole")
        hull = support_polygons(soles[k : k + 1], np.array([DOUBLE]))[0]
        hull = np.vstack([hull, hull[:1]])
        ax.fill(hull[:, 1] * 1000, hull[:, 0] * 1000, color="#2ca02c", alpha=0.08)
        ax.plot(hull[:, 1] * 1000, hull[:, 0] * 1000, color="#2ca02c", lw=0.8, ls=":",
                label="support polygon")  # fmt: skip
    # the balance entry point reports world-frame tracks: move them into the reference sole
    world = "zmp_x" in report_df.columns
    dx, dy = nominal_stance(model).sole_offset[code] if world else (0.0, 0.0)
    series = [("com_ground", "_before", "x", "#7f7f7f", "CoM before"),
              ("com_ground", "", ".", _PHASE_COLOURS[phase], "CoM after")]  # fmt: skip
    if world:
        series.append(("zmp", "", "+", "#d62728", "ZMP after"))
    for stem, when, marker, colour, label in series if m.any() else []:
        x = report_df[f"{stem}_x{when}"].to_numpy()[m] - dx
        y = report_df[f"{stem}_y{when}"].to_numpy()[m] - dy
        ax.plot(y * 1000, x * 1000, marker, color=colour, ms=4, label=label)
    ax.set_title(f"{phase} support ({int(m.sum())} frames)", fontsize=10)
    ax.set_xlabel("y (mm, left +)")
    ax.set_ylabel("x (mm, forward)")
    ax.invert_xaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")


def _margin_panel(ax: Axes, t: np.ndarray, xlabel: str, support: np.ndarray, report_df: pd.DataFrame) -> None:
    """Plot the static (and ZMP) margins over time, infeasible frames marked."""
    _shade_support(ax, t, support)
    ax.axhline(0, color="black", lw=0.8)
    ax.plot(t, report_df["margin_before"].to_numpy() * 1000, color="#7f7f7f", lw=1.2, label="margin before")
    ax.plot(t, report_df["margin_after"].to_numpy() * 1000, color="#2ca02c", lw=1.6, label="margin after")
    if "zmp_margin_after" in report_df.columns:
        ax.plot(t, report_df["zmp_margin_after"].to_numpy() * 1000, color="#d62728", lw=1.0,
                ls="--", label="ZMP margin after")  # fmt: skip
    held = report_df["held"].to_numpy(dtype=bool) if "held" in report_df else np.zeros(len(t), bool)
    if held.any():
        ax.plot(t[held], report_df["margin_after"].to_numpy()[held] * 1000, "v", color="red", ms=4,
                label="infeasible (held)")  # fmt: skip
    ax.set_xlabel(xlabel)
    ax.set_ylabel("stability margin (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")


def plot_com_track(
    raw_angles_df: pd.DataFrame,
    balanced_df: pd.DataFrame,
    report_df: pd.DataFrame,
    path: str | Path,
) -> Path:
    """CoM ground track inside the support polygon, before and after balancing.

    One panel per support phase present, drawn in that phase's reference sole frame
    (stance sole; left sole in double support, with the right sole's outline of the
    median double-support frame of the balanced pose), plus the stability margins over
    time. Reports of :func:`pipeline.robot.balance_trajectory` (world frame, with ZMP)
    and of :func:`pipeline.robot.abtn.abtn_balance` (reference sole frame) both work.

    Parameters
    ----------
    raw_angles_df, balanced_df : DataFrame
        Input and output angle tables (radians).
    report_df : DataFrame
        The balance report.
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
        ``path``.
    """
    support = report_df["support"].astype(str).to_numpy()
    phases = [p for p in ("double", "left", "right") if (support == p).any()] or ["double"]
    fig = Figure(figsize=(4.0 * len(phases) + 1, 7.5))
    gs = fig.add_gridspec(2, len(phases), height_ratios=[1.6, 1.0])
    model = robot_model()
    q_bal = joint_matrix(balanced_df)
    for col, phase in enumerate(phases):
        _sole_panel(fig.add_subplot(gs[0, col]), phase, support == phase, report_df, q_bal, model)
    t, xlabel = _time_axis(raw_angles_df if len(raw_angles_df) == len(report_df) else report_df)
    _margin_panel(fig.add_subplot(gs[1, :]), t, xlabel, support, report_df)
    fig.tight_layout()
    return _save(fig, path)
