"""The physics verdict of one trajectory over several stiffnesses and a robustness variant.

A trajectory passes when, in every run (each ``physics.stiffnesses`` value at nominal
contact and servo parameters, plus — with ``robust_variant`` — the lowest stiffness with
less friction, less damping and a servo command delay):

* it does not fall, and keeps a margin to the fall criteria (torso above
  ``pass_height_ratio`` of its pose's standing height, tilt below ``pass_tilt_deg``);
* no foot slips more than ``max_slip_mm`` while it bears load;
* a foot the trajectory lifts carries no load on at least ``min_lift_unloaded`` of those
  frames (vacuous when nothing is lifted).

The margins and the perturbed run are there because the exported files are replayed on
other simulators and robots: a trajectory that passes by a hair here is not accepted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from pipeline.config import PhysicsSettings
from pipeline.physics.params import physics_params
from pipeline.physics.playback import PlaybackResult, Variant, simulate_playback
from pipeline.robot.model import RobotModel


@dataclass
class PhysicsVerdict:
    """Outcome of :func:`check_trajectory`.

    Attributes
    ----------
    passed : bool
    reason : str
        One line: the first failed criterion, or the worst figures of a pass.
    runs : list of PlaybackResult
        One per (stiffness, variant), nominal runs first.
    """

    passed: bool
    reason: str
    runs: list[PlaybackResult] = field(default_factory=list)

    def table(self) -> pd.DataFrame:
        """One row per run (:meth:`PlaybackResult.summary`) plus its own ``passed`` flag."""
        return pd.DataFrame(
            [r.summary() | {"run_passed": not run_failure(r, None)} for r in self.runs]
        )

    def summary(self) -> dict[str, Any]:
        """Flat worst-case figures over all runs (one row of a candidates table)."""
        runs = self.runs
        lifts = [r.lift_unloaded_fraction for r in runs if not math.isnan(r.lift_unloaded_fraction)]
        return {
            "physics_passed": self.passed,
            "physics_reason": self.reason,
            "physics_falls": int(sum(r.fell for r in runs)),
            "physics_runs": len(runs),
            "physics_min_height_ratio": min((r.min_height_ratio for r in runs), default=math.nan),
            "physics_max_tilt_deg": max((r.max_tilt_deg for r in runs), default=math.nan),
            "physics_slip_mm": max((r.slip_mm for r in runs), default=math.nan),
            "physics_lift_unloaded": min(lifts, default=math.nan),
        }


def run_variants(params: PhysicsSettings) -> list[tuple[float, Variant]]:
    """(stiffness, variant) of every run of a check, nominal runs first."""
    runs = [(float(k), Variant()) for k in params.stiffnesses]
    if params.robust_variant:
        runs.append((
            float(min(params.stiffnesses)),
            Variant(
                name="robust",
                friction=params.friction * params.robust_friction_scale,
                damping_nms_per_rad=params.servo_damping_nms_per_rad * params.robust_damping_scale,
                delay_s=params.robust_delay_s,
                stiffness_scale=params.robust_stiffness_scale,
                sole_scale=params.robust_sole_scale,
            ),
        ))  # fmt: skip
    return runs


def run_failure(r: PlaybackResult, params: PhysicsSettings | None) -> str:
    """Why one run fails the verdict ("" when it passes)."""
    p = params if params is not None else PhysicsSettings()
    where = f"at {r.stiffness_nm_per_rad:g} N·m/rad" + (
        "" if r.variant == "nominal" else f" ({r.variant})"
    )
    if r.fell:
        return f"fell {where} after {r.fall_time_s:.2f} s (torso {r.min_height_ratio:.0%} of standing height, tilt {r.max_tilt_deg:.0f}°)"
    if r.min_height_ratio < p.pass_height_ratio:
        return f"torso sank to {r.min_height_ratio:.0%} of its standing height {where} (needs ≥ {p.pass_height_ratio:.0%})"
    if r.max_tilt_deg > p.pass_tilt_deg:
        return f"torso tilted {r.max_tilt_deg:.0f}° from the pose's upright {where} (needs ≤ {p.pass_tilt_deg:g}°)"
    if r.slip_mm > p.max_slip_mm:
        return f"stance foot slipped {r.slip_mm:.0f} mm {where} (needs ≤ {p.max_slip_mm:g} mm)"
    lift = r.lift_unloaded_fraction
    if not math.isnan(lift) and lift < p.min_lift_unloaded:
        return f"lifted foot still loaded on {1 - lift:.0%} of its lifted frames {where} (needs ≥ {p.min_lift_unloaded:.0%} unloaded)"
    return ""


def check_trajectory(
    traj_df: pd.DataFrame, settings: Any = None, *, model: RobotModel | None = None
) -> PhysicsVerdict:
    """Simulate ``traj_df`` at every stiffness (and the robust variant) and judge it.

    Parameters
    ----------
    traj_df : DataFrame
        ``time_s`` + ``NAO_JOINTS`` (see :func:`~pipeline.physics.playback.simulate_playback`).
    settings : Settings, PhysicsSettings or None
        ``[physics]`` parameters.
    model : RobotModel, optional

    Returns
    -------
    PhysicsVerdict
    """
    p = physics_params(settings)
    runs = [simulate_playback(traj_df, k, p, variant=v, model=model) for k, v in run_variants(p)]
    for r in runs:
        why = run_failure(r, p)
        if why:
            return PhysicsVerdict(False, why, runs)
    lifts = [r.lift_unloaded_fraction for r in runs if not math.isnan(r.lift_unloaded_fraction)]
    lift_txt = f", lifted foot unloaded ≥ {min(lifts):.0%}" if lifts else ", no foot lifted"
    reason = (
        f"no fall at {', '.join(f'{k:g}' for k in p.stiffnesses)} N·m/rad"
        + (" and the robust variant" if p.robust_variant else "")
        + f": torso ≥ {min(r.min_height_ratio for r in runs):.0%} of standing height, "
        f"tilt ≤ {max(r.max_tilt_deg for r in runs):.0f}°, slip ≤ {max(r.slip_mm for r in runs):.1f} mm"
        + lift_txt
    )
    return PhysicsVerdict(True, reason, runs)
