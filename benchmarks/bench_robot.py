"""Robot stage speed: vectorised whole-body CoM vs a Pinocchio loop, and ABTN frames/s.

Side by side in one run, on the same random NAO configurations (uniform within the V5
limits, seed 0, HipYawPitch tied):

* ``whole_body_com`` (Table I / II forward kinematics, vectorised over frames) on N frames
  (default 100,000), best of ``--repeats``;
* a Python loop over Pinocchio's ``centerOfMass`` on the stripped V5.0 URDF (free-flyer
  root) on the same frames. If a 10,000-frame subset predicts more than ``--max-loop-s``
  seconds for all N, only the subset is timed and the N-frame time is extrapolated (the
  JSON says so); the max CoM difference on the timed frames is recorded too;
* ``balance_trajectory`` (ABTN) frames/s on N frames of two inputs: flat-mode designed
  motions (the preprocess stage's output: AnklePitch = −(HP + KP), AnkleRoll = −HR) and
  the random configurations (worst case: most frames single support, many corrected).
  Target: ≥ 10,000 frames/s.

Run: ``python -m benchmarks.bench_robot [--frames N] [--repeats R] [--max-loop-s S]``.
Writes ``benchmarks/results/robot-<time>.json`` (git-ignored) and prints it.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
from datetime import UTC, datetime  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from benchmarks.anchor import with_anchor  # noqa: E402
from benchmarks.common import best_of, result_path  # noqa: E402
from pipeline.atomic import write_json_atomic  # noqa: E402
from pipeline.joints import NAO_JOINTS  # noqa: E402
from pipeline.robot import balance_trajectory, stability_summary, whole_body_com  # noqa: E402
from pipeline.robot.synthetic_angles import flat_mode_motion, uniform_random_angles  # noqa: E402
from pipeline.urdf import REFERENCE_URDF, write_stripped_urdf  # noqa: E402

URDF_PATH = REFERENCE_URDF
TARGET_ABTN_FRAMES_PER_S = 10_000
SUBSET = 10_000


def random_configurations(n: int, seed: int = 0) -> np.ndarray:
    """Uniform random NAO angles within the V5 limits, shape (n, 24), radians."""
    return uniform_random_angles(np.random.default_rng(seed), n)


def designed_motions(n: int, seed: int = 0) -> pd.DataFrame:
    """Flat-mode motions (squats, bows, leg abductions, knee raises, arm raises), n frames."""
    rng = np.random.default_rng(seed)
    kinds = [
        {"LHipPitch": -0.9, "RHipPitch": -0.9, "LKneePitch": 1.8, "RKneePitch": 1.8},
        {"LHipPitch": -1.2, "RHipPitch": -1.2, "LKneePitch": 0.4, "RKneePitch": 0.4},
        {"RHipRoll": -0.5, "LShoulderRoll": 1.0},
        {"LHipRoll": 0.5, "RShoulderRoll": -1.0},
        {"LHipPitch": -1.0, "LKneePitch": 1.5},
        {"RHipPitch": -1.0, "RKneePitch": 1.5, "LShoulderPitch": -1.5},
    ]
    length = 90
    parts, rid = [], 0
    while sum(len(p) for p in parts) < n:
        kind = kinds[rid % len(kinds)]
        parts.append(flat_mode_motion(length, kind, f"m{rid:05d}", amplitude=rng.uniform(0.6, 1.0)))
        rid += 1
    out = pd.concat(parts, ignore_index=True).iloc[:n]
    joints = list(NAO_JOINTS)
    out[joints] = out[joints].astype(np.float32)
    return out


def pinocchio_model() -> tuple[Any, Any, np.ndarray, np.ndarray]:
    """Pinocchio model of the mesh-stripped URDF with a free-flyer root."""
    import pinocchio as pin

    with tempfile.TemporaryDirectory() as tmp:
        path = write_stripped_urdf(Path(tmp) / "nao.urdf", URDF_PATH)
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    idx = np.array([model.joints[model.getJointId(j)].idx_q for j in NAO_JOINTS])
    return pin, model, idx, pin.neutral(model)


def pinocchio_loop(
    q: np.ndarray, pin: Any, model: Any, idx: np.ndarray, q0: np.ndarray
) -> np.ndarray:
    """CoM of each frame by ``pin.centerOfMass`` in a Python loop, shape (n, 3)."""
    data = model.createData()
    out = np.empty((len(q), 3))
    cfg = q0.copy()
    for i, row in enumerate(q):
        cfg[idx] = row
        out[i] = pin.centerOfMass(model, data, cfg)
    return out


def _com_loop_figures(q: np.ndarray, t_vec: float, max_loop_s: float, machine: dict[str, Any]) -> dict[str, Any]:
    """The Pinocchio-loop CoM timing beside the vectorised one (``t_vec``), result keys."""
    if not URDF_PATH.is_file():
        return {"com_pinocchio_loop": {"skipped": f"URDF not found at {URDF_PATH}"}}
    frames = len(q)
    pin, model, idx, q0 = pinocchio_model()
    machine["pinocchio"] = pin.__version__
    sub = q[:SUBSET]
    t_sub = best_of(lambda: pinocchio_loop(sub, pin, model, idx, q0), 1)
    predicted = t_sub * frames / len(sub)
    if predicted <= max_loop_s and frames > len(sub):
        t_loop = best_of(lambda: pinocchio_loop(q, pin, model, idx, q0), 1)
        timed, extrapolated = frames, False
    else:
        t_loop, timed, extrapolated = predicted, len(sub), frames > len(sub)
    ref = pinocchio_loop(q[:timed] if timed < frames else q, pin, model, idx, q0)
    err = np.abs(whole_body_com(q[: len(ref)]) - ref).max()
    return {
        "com_pinocchio_loop": {
            "seconds": t_loop, "frames_per_s": frames / t_loop, "frames_timed": timed,
            "extrapolated_from_subset": extrapolated,
            "max_abs_difference_m": float(err),
        },
        "speedup_vectorised_over_pinocchio_loop": t_loop / t_vec,
    }  # fmt: skip


def _abtn_figures(df: pd.DataFrame, frames: int, repeats: int) -> dict[str, Any]:
    """ABTN frames/s on one input (best of ``repeats``), its stage counts and stability."""
    holder: dict[str, Any] = {}

    def once() -> None:
        holder["out"] = balance_trajectory(df)

    t = best_of(once, repeats)
    _, report = holder["out"]
    return {
        "seconds": t, "frames_per_s": frames / t,
        "meets_target": frames / t >= TARGET_ABTN_FRAMES_PER_S,
        "stage_counts": report["stage"].value_counts().to_dict(),
        **stability_summary(report),
    }  # fmt: skip


def run(frames: int = 100_000, repeats: int = 3, max_loop_s: float = 120.0, abtn: bool = True) -> dict[str, Any]:
    """Run the benchmark and return its results (also written as JSON)."""
    q = random_configurations(frames)
    res: dict[str, Any] = {
        "benchmark": "robot",
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "frames": frames,
        "repeats": repeats,
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "cpu_count": os.cpu_count(),
        },  # fmt: skip
    }
    t_vec = best_of(lambda: whole_body_com(q), repeats)
    res["com_vectorised"] = {"seconds": t_vec, "frames_per_s": frames / t_vec}
    res.update(_com_loop_figures(q, t_vec, max_loop_s, res["machine"]))
    inputs = () if not abtn else (
        ("abtn_designed_flat_mode", designed_motions(frames)),
        ("abtn_random_configurations", pd.DataFrame(q, columns=list(NAO_JOINTS))),
    )
    for name, df in inputs:
        res[name] = _abtn_figures(df, frames, repeats)
    res["target_abtn_frames_per_s"] = TARGET_ABTN_FRAMES_PER_S
    if abtn:
        with_anchor(res, {n: res[n]["frames_per_s"] for n in ("abtn_designed_flat_mode", "abtn_random_configurations")})
    res["path"] = str(write_json_atomic(result_path("robot"), res))
    return res


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--max-loop-s", type=float, default=120.0,
                        help="time the Pinocchio loop on all frames only if predicted below this")  # fmt: skip
    args = parser.parse_args(argv)
    print(json.dumps(run(args.frames, args.repeats, args.max_loop_s), indent=2, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


def figures(result: dict[str, Any]) -> list[Any]:
    """The ``make bench`` figure: vectorised whole-body CoM beside a Pinocchio loop."""
    from benchmarks.common import Figure

    loop = result.get("com_pinocchio_loop", {})
    if "frames_per_s" not in loop:
        return []
    note = f"Pinocchio loop timed on {loop['frames_timed']:,} frames" + (
        ", extrapolated" if loop["extrapolated_from_subset"] else ""
    ) + f"; max |ΔCoM| {loop['max_abs_difference_m']:.1e} m"
    return [Figure(
        name="com_vs_pinocchio_loop",
        what=f"whole_body_com, {result['frames']:,} random V5 configurations",
        value=result["com_vectorised"]["frames_per_s"], unit="frames/s",
        anchor="pinocchio.centerOfMass in a Python loop (V5.0 URDF)",
        anchor_value=loop["frames_per_s"], anchor_unit="frames/s",
        ratio=result["speedup_vectorised_over_pinocchio_loop"],
        ratio_meaning="Pinocchio loop time / our time (> 1: faster)", note=note,
    )]  # fmt: skip
