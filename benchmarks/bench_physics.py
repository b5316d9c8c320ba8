"""MuJoCo playback speed: simulated seconds per wall second, beside MuJoCo's bare stepping.

``pipeline.physics.simulate_playback`` plays a 4 s trajectory (StandInit, then a
slow two-arm raise and a knee bend, 30 Hz rows) at 100 N·m/rad; the anchor is
``mujoco.mj_step`` called bare on the same compiled model for the same number of
steps (no command interpolation, sensors read-out or metrics). Ratio = playback's
real-time factor / the bare real-time factor (1 = no overhead beyond the engine).

Run: ``python -m benchmarks.bench_physics``.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np
import pandas as pd

from benchmarks.common import Figure


def trajectory(seconds: float = 4.0, rate_hz: float = 30.0) -> pd.DataFrame:
    """StandInit with a slow arm raise and a small knee bend, shape (seconds·rate + 1, 25)."""
    from pipeline.joints import NAO_JOINTS
    from pipeline.robot import STAND_INIT

    t = np.arange(int(seconds * rate_hz) + 1) / rate_hz
    s = np.sin(np.pi * t / seconds) ** 2
    df = pd.DataFrame({j: np.full(t.shape, STAND_INIT.get(j, 0.0)) for j in NAO_JOINTS})
    for side in "LR":
        df[f"{side}ShoulderPitch"] -= 1.0 * s
        df[f"{side}KneePitch"] += 0.3 * s
        df[f"{side}HipPitch"] -= 0.15 * s
        df[f"{side}AnklePitch"] -= 0.15 * s
    df.insert(0, "time_s", t)
    return df


def run(stiffness: float = 100.0) -> dict[str, Any]:
    import mujoco

    from pipeline.physics import simulate_playback
    from pipeline.physics.model import compiled_model
    from pipeline.physics.params import physics_params

    traj = trajectory()
    simulate_playback(traj.iloc[:10], stiffness)  # compile + warm caches
    result = simulate_playback(traj, stiffness)
    params = physics_params()
    model = compiled_model(stiffness, params)
    data = mujoco.MjData(model)
    steps = int(round(result.sim_s / model.opt.timestep))
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    bare_wall = time.perf_counter() - t0
    return {
        "benchmark": "physics",
        "trajectory_s": float(traj["time_s"].iloc[-1]),
        "sim_s": result.sim_s,
        "playback_wall_s": result.wall_s,
        "playback_realtime_factor": result.realtime_factor,
        "bare_steps": steps,
        "bare_wall_s": bare_wall,
        "bare_realtime_factor": result.sim_s / bare_wall,
        "timestep_s": float(model.opt.timestep),
        "fell": bool(result.fell),
    }


def figures(result: dict[str, Any]) -> list[Figure]:
    return [Figure(
        name="mujoco_playback_realtime_factor",
        what=f"simulate_playback, {result['sim_s']:.1f} simulated s (timestep {result['timestep_s'] * 1e3:g} ms)",
        value=result["playback_realtime_factor"], unit="simulated s / wall s",
        anchor="bare mujoco.mj_step loop, same model and step count",
        anchor_value=result["bare_realtime_factor"],
        ratio=result["playback_realtime_factor"] / result["bare_realtime_factor"],
        ratio_meaning="playback real-time factor / bare engine's (1 = no overhead)",
    )]  # fmt: skip


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stiffness", type=float, default=100.0)
    args = parser.parse_args(argv)
    result = run(args.stiffness)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
