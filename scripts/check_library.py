"""Check every exported exemplar of a motion library against the playability rules.

For each entry of ``library.json`` it reads the exported trajectory Parquet file (the
exact times; the Webots, NAOqi and ROS files carry the same samples) and checks:

* it starts at NAOqi's StandInit at t = 0;
* every angle within NAO V5's joint limits;
* no joint speed above NAO's URDF velocity limit, and no angle step between two samples
  above that limit × the step's duration;
* no joint acceleration above the stated bound (``[retime]``: legs 15, arms and head
  50 rad/s²; checked on 3-sample windows, as the retiming bounds it);
* in the project's simulation (``pipeline.physics.check_trajectory``) at every
  ``physics.stiffnesses`` value: no fall, stance slip ≤ 20 mm, a lifted foot unloaded on
  ≥ 50 % of its lifted frames.

Usage::

    .venv/bin/python scripts/check_library.py models/motion_library/synthetic
    .venv/bin/python scripts/check_library.py models/motion_library/kg10 --no-physics

Prints one line per entry and a summary; exits 1 when any entry fails a rule.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipeline import layout  # noqa: E402
from pipeline.config import Settings, load_settings  # noqa: E402
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS, NAO_V5_VELOCITY_LIMITS  # noqa: E402
from pipeline.library.parsers import read_trajectory_parquet  # noqa: E402
from pipeline.robot.posture import stand_init_vector  # noqa: E402

LEG_PREFIXES = ("LHip", "RHip", "LKnee", "RKnee", "LAnkle", "RAnkle")


def kinematic_checks(t: np.ndarray, q: np.ndarray, settings: Settings) -> dict[str, float]:
    """Worst ratios of one trajectory (≤ 1 passes) and its StandInit start error (rad).

    Parameters
    ----------
    t : ndarray, shape (n,), seconds
    q : ndarray, shape (n, 24), radians (``NAO_JOINTS`` order)
    settings : Settings
        ``[retime]`` gives the acceleration bounds.
    """
    vmax = np.array([NAO_V5_VELOCITY_LIMITS[j] for j in NAO_JOINTS])
    lo = np.array([NAO_V5_LIMITS[j][0] for j in NAO_JOINTS])
    hi = np.array([NAO_V5_LIMITS[j][1] for j in NAO_JOINTS])
    dt = np.diff(t)
    step = np.abs(np.diff(q, axis=0))
    speed = step / dt[:, None]
    accel = np.abs(np.diff(speed, axis=0)) / ((dt[1:] + dt[:-1]) / 2)[:, None]
    legs = np.array([j.startswith(LEG_PREFIXES) for j in NAO_JOINTS])
    amax = np.where(legs, settings.retime.accel_limit_rad_s2, settings.retime.upper_accel_limit_rad_s2)
    tol = 1e-6  # the file's 7-decimal angles
    return {
        "start_error_rad": float(np.abs(q[0] - stand_init_vector()).max()) if t[0] == 0 else np.inf,
        "limit_excess_rad": float(max((lo - tol - q).max(), (q - hi - tol).max(), 0.0)),
        "speed_ratio": float((speed / vmax).max()),
        "step_ratio": float((step / (vmax * dt[:, None])).max()),
        "accel_ratio": float((accel / amax).max()) if len(accel) else 0.0,
    }


def check_entry(entry_dir: Path, motion: str, settings: Settings, physics: bool) -> dict:
    """All checks of one exported entry (its trajectory Parquet file in ``entry_dir``)."""
    traj = read_trajectory_parquet(entry_dir / layout.TRAJECTORY_FILE)
    t = traj["time_s"].to_numpy(np.float64)
    q = traj[list(NAO_JOINTS)].to_numpy(np.float64)
    row = {"motion": motion, **kinematic_checks(t, q, settings)}
    ok = (row["start_error_rad"] < 1e-5 and row["limit_excess_rad"] == 0.0
          and row["speed_ratio"] <= 1.0 and row["step_ratio"] <= 1.0 and row["accel_ratio"] <= 1.0)  # fmt: skip
    why = []
    if physics:
        from pipeline.physics import check_trajectory
        from pipeline.physics.verdict import run_failure

        verdict = check_trajectory(traj[["time_s", *NAO_JOINTS]], settings)
        nominal = [r for r in verdict.runs if r.variant == "nominal"]
        why = [w for r in nominal if (w := run_failure(r, settings.physics))]
        row["falls"] = sum(r.fell for r in nominal)
        row["slip_mm"] = max(r.slip_mm for r in nominal)
        lifts = [r.lift_unloaded_fraction for r in nominal if not np.isnan(r.lift_unloaded_fraction)]
        row["lift_unloaded"] = min(lifts) if lifts else float("nan")
        ok = ok and not why
    row["ok"] = ok
    row["why"] = "; ".join(why)
    return row


def main(argv: list[str] | None = None) -> int:
    """Check a library folder; print a table and return 1 when an entry fails."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("library", type=Path, help=f"a motion library folder (holds {layout.LIBRARY_FILE})")
    ap.add_argument("--config", type=Path, default=ROOT / "pipeline.toml")
    ap.add_argument("--no-physics", action="store_true", help="kinematic checks only")
    args = ap.parse_args(argv)
    lib = json.loads((args.library / layout.LIBRARY_FILE).read_text())
    settings = load_settings(args.config) if args.config.is_file() else Settings()
    rows = [check_entry(args.library / e["motion"], e["motion"], settings, not args.no_physics)
            for e in lib["entries"]]  # fmt: skip
    table = pd.DataFrame(rows)
    with pd.option_context("display.width", 200, "display.max_colwidth", 80):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    missing = [u["motion"] for u in lib.get("unavailable", [])]
    print(f"{int(table['ok'].sum())} of {len(table)} exported entries pass every check"
          + (f"; not exported: {', '.join(missing)}" if missing else ""))  # fmt: skip
    return 0 if table["ok"].all() else 1


if __name__ == "__main__":
    sys.exit(main())
