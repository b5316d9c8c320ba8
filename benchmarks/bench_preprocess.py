"""Preprocessing speed: cubic-spline resampling + mapping + smoothing, frames/s on one core.

Input: the Kinder-Gator KG-10 trials (real Kinect v1 recordings, ~31 fps, median
155 frames) when ``../shared/datasets/kinder_gator`` is present, otherwise synthetic
skeletons of the same size made here (irregular ~31 fps timestamps, moving limbs,
inferred bursts, sometimes a lost arm). Frames/s counts output frames (30 Hz grid) per second of
wall time for each stage, best of ``--repeats`` runs, process pinned to one CPU.
Target: ≥ 20,000 frames/s for spline + mapping + smoothing.

Run: ``python -m benchmarks.bench_preprocess [--synthetic] [--limit N] [--repeats R]``.
Writes ``benchmarks/results/preprocess-<time>.json`` (git-ignored) and prints it.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
from datetime import UTC, datetime  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402

from benchmarks.anchor import with_anchor  # noqa: E402
from benchmarks.common import best_of, save_result  # noqa: E402
from pipeline.config import PreprocessSettings  # noqa: E402
from pipeline.joints import JOINT_INDEX  # noqa: E402
from pipeline.preprocess.holds import fill_from_nearest  # noqa: E402
from pipeline.preprocess.interpolate import resample_recording  # noqa: E402
from pipeline.preprocess.mapping import nao_angle_array  # noqa: E402
from pipeline.preprocess.run import float32_limits, preprocess_recording, smooth_angles  # noqa: E402
from pipeline.recording import Recording  # noqa: E402

DATASETS_DIR = Path(
    os.environ.get(
        "KINECT_NAO_DATASETS", Path(__file__).resolve().parents[2] / "shared" / "datasets"
    )
)
TARGET_FRAMES_PER_S = 20_000

#: Neutral skeleton in a body frame (x forward, y left, z up), metres, for the synthetic input.
_NEUTRAL_B = {
    "SpineBase": (0, 0, 0), "SpineMid": (0, 0, 0.30), "SpineShoulder": (0, 0, 0.50),
    "Neck": (0, 0, 0.56), "Head": (0, 0, 0.70), "ShoulderLeft": (0, 0.18, 0.48),
    "ShoulderRight": (0, -0.18, 0.48), "HipLeft": (0, 0.09, -0.02), "HipRight": (0, -0.09, -0.02),
}  # fmt: skip
_CHAINS = {  # parent → child, length (m), swing axis
    "ElbowLeft": ("ShoulderLeft", 0.28), "WristLeft": ("ElbowLeft", 0.25), "HandLeft": ("WristLeft", 0.08),
    "HandTipLeft": ("HandLeft", 0.06), "ThumbLeft": ("HandLeft", 0.04),
    "ElbowRight": ("ShoulderRight", 0.28), "WristRight": ("ElbowRight", 0.25), "HandRight": ("WristRight", 0.08),
    "HandTipRight": ("HandRight", 0.06), "ThumbRight": ("HandRight", 0.04),
    "KneeLeft": ("HipLeft", 0.42), "AnkleLeft": ("KneeLeft", 0.40), "FootLeft": ("AnkleLeft", 0.13),
    "KneeRight": ("HipRight", 0.42), "AnkleRight": ("KneeRight", 0.40), "FootRight": ("AnkleRight", 0.13),
}  # fmt: skip


def synthetic_recording(rng: np.random.Generator, index: int, n_frames: int) -> Recording:
    """A moving synthetic skeleton in Kinect space (limbs swing on random sinusoids).

    Parameters
    ----------
    rng : numpy.random.Generator
    index : int
        Used in the recording id.
    n_frames : int
        Raw frames (~31 fps, jittered timestamps).

    Returns
    -------
    Recording
        Inferred bursts on two limbs; every 4th recording loses an arm for 10 frames.
    """
    t = np.cumsum(rng.uniform(0.028, 0.036, n_frames))
    p = np.zeros((n_frames, 25, 3))
    for name, xyz in _NEUTRAL_B.items():
        p[:, JOINT_INDEX[name]] = xyz
    for child, (parent, length) in _CHAINS.items():
        freq, phase = rng.uniform(0.2, 1.0, 2), rng.uniform(0, 2 * np.pi, 2)
        pitch = rng.uniform(-1.0, 1.0) + 0.8 * np.sin(2 * np.pi * freq[0] * t + phase[0])
        roll = 0.5 * np.sin(2 * np.pi * freq[1] * t + phase[1])
        d = np.stack(
            [np.sin(pitch), np.sin(roll) * np.cos(pitch), -np.cos(pitch) * np.cos(roll)], axis=1
        )
        p[:, JOINT_INDEX[child]] = p[:, JOINT_INDEX[parent]] + length * d
    psi = rng.uniform(-0.5, 0.5)
    c, s = np.cos(psi), np.sin(psi)
    q = p @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]).T
    k = np.stack([-q[..., 1], q[..., 2], 2.5 - q[..., 0]], axis=-1)
    k += rng.normal(0, 0.005, k.shape)
    # Kinect v2 mostly reports occluded joints as inferred (state 1), in bursts per limb;
    # every 4th recording also loses one arm completely for ~0.3 s (state 0).
    states = np.full((n_frames, 25), 2, dtype=np.int8)
    arm = [
        JOINT_INDEX[j] for j in ("ElbowLeft", "WristLeft", "HandLeft", "HandTipLeft", "ThumbLeft")
    ]
    for limb in (arm, [JOINT_INDEX[j] for j in ("KneeRight", "AnkleRight", "FootRight")]):
        start = int(rng.integers(0, n_frames - 10))
        states[start : start + int(rng.integers(3, 10)), limb] = 1
    if index % 4 == 0:
        start = int(rng.integers(1, n_frames - 11))
        states[start : start + 10, arm] = 0
    k[states == 0] = np.nan
    return Recording(f"synthetic-{index}", t, k, states, dataset="synthetic", motion="mixed")


def load_inputs(synthetic: bool, limit: int | None, seed: int = 0) -> tuple[list[Recording], str]:
    """Kinder-Gator KG-10 recordings if present (unless ``synthetic``), else synthetic ones."""
    root = DATASETS_DIR / "kinder_gator"
    if not synthetic and root.is_dir():
        from pipeline.ingest.kinder_gator import kinder_gator_files, parse_kinder_gator_name
        from pipeline.ingest.label_sets import LABEL_SETS
        from pipeline.ingest.sources import read_recording_file

        kg10 = LABEL_SETS["kg10"]
        paths = [
            p for p in kinder_gator_files(root) if parse_kinder_gator_name(p)["motion"] in kg10
        ]
        recs = [read_recording_file(p, source="kinder-gator") for p in paths[:limit]]
        return recs, f"kinder-gator KG-10 ({root})"
    rng = np.random.default_rng(seed)
    n = limit or 280
    recs = [synthetic_recording(rng, i, int(rng.integers(100, 260))) for i in range(n)]
    return recs, f"synthetic (seed {seed})"


def _stage_seconds(
    recs: list[Recording], resampled: list[Any], s: PreprocessSettings, repeats: int
) -> dict[str, float]:
    """Best-of-``repeats`` wall time of each stage (and of the bare primitives), seconds."""
    raws = [nao_angle_array(r.positions, r.valid, clamp=False) for r in resampled]
    lo, hi = float32_limits()

    def smooth_clamp() -> None:
        for raw in raws:
            np.clip(smooth_angles(fill_from_nearest(raw), s).astype(np.float32), lo, hi)

    def pipeline_stages() -> None:
        for r in recs:
            res, _ = resample_recording(r, s.sample_rate_hz, s.inferred, s.max_gap_s)
            raw = nao_angle_array(res.positions, res.valid, clamp=False)
            np.clip(smooth_angles(fill_from_nearest(raw), s).astype(np.float32), lo, hi)

    def bare_primitives() -> None:
        # the same numpy/scipy primitives called bare: one SciPy spline through all 75
        # coordinates and one Savitzky-Golay pass over 24 columns per recording
        from scipy.interpolate import CubicSpline
        from scipy.signal import savgol_filter

        for r, res in zip(recs, resampled, strict=True):
            k = np.nan_to_num(r.positions.reshape(r.time_s.shape[0], -1))
            y = CubicSpline(r.time_s, k, axis=0)(res.time_s)
            if res.n_frames >= s.savgol_window:
                savgol_filter(y[:, :24], s.savgol_window, s.savgol_order, axis=0, mode="interp")

    return {
        "bare_primitives": best_of(bare_primitives, repeats),
        "resample": best_of(
            lambda: [
                resample_recording(r, s.sample_rate_hz, s.inferred, s.max_gap_s) for r in recs
            ],
            repeats,
        ),
        "map": best_of(
            lambda: [nao_angle_array(r.positions, r.valid, clamp=False) for r in resampled], repeats
        ),
        "smooth_clamp": best_of(smooth_clamp, repeats),
        "spline_map_smooth": best_of(pipeline_stages, repeats),
        "preprocess_recording": best_of(
            lambda: [preprocess_recording(r, s) for r in recs], repeats
        ),
    }


def run(synthetic: bool = False, limit: int | None = None, repeats: int = 3) -> dict[str, Any]:
    """Time each stage over all input recordings; return the result record."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    recs, source = load_inputs(synthetic, limit)
    s = PreprocessSettings()
    resampled = [resample_recording(r, s.sample_rate_hz, s.inferred, s.max_gap_s)[0] for r in recs]
    n_out = sum(r.n_frames for r in resampled)
    seconds = _stage_seconds(recs, resampled, s, repeats)
    fps = {k: n_out / v for k, v in seconds.items()}
    return {
        "benchmark": "preprocess",
        "timestamp": datetime.now(UTC).isoformat(timespec="seconds"),
        "input": source,
        "n_recordings": len(recs),
        "n_frames_raw": int(sum(r.n_frames for r in recs)),
        "n_frames_out": int(n_out),
        "repeats": repeats,
        "seconds": seconds,
        "frames_per_s": fps,
        "target_frames_per_s": TARGET_FRAMES_PER_S,
        "meets_target": fps["spline_map_smooth"] >= TARGET_FRAMES_PER_S,
        "cpus_used": 1,
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
        },
    }


def figures(result: dict[str, Any]) -> list[Any]:
    """The ``make bench`` figure: spline + map + smooth beside the bare primitives."""
    from benchmarks.common import Figure

    fps = result["frames_per_s"]
    return [Figure(
        name="spline_map_smooth_vs_bare_primitives",
        what=f"resample + map + smooth + clamp, {result['n_recordings']} recordings ({result['input']}), 1 core",
        value=fps["spline_map_smooth"], unit="frames/s",
        anchor="SciPy CubicSpline (75 coords) + savgol_filter (24 cols) per recording, bare",
        anchor_value=fps["bare_primitives"], anchor_unit="frames/s",
        ratio=fps["spline_map_smooth"] / fps["bare_primitives"],
        ratio_meaning="our frames/s / bare primitives' frames/s (1 = no overhead beyond them)",
        target=f">= {TARGET_FRAMES_PER_S:,} frames/s", met=bool(result["meets_target"]),
    )]  # fmt: skip


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry: run, write the JSON result, print it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--synthetic", action="store_true", help="ignore Kinder-Gator, use synthetic skeletons"
    )
    parser.add_argument("--limit", type=int, default=None, help="at most this many recordings")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    result = run(args.synthetic, args.limit, args.repeats)
    with_anchor(result, {k: v for k, v in result["frames_per_s"].items()})
    save_result("preprocess", result)
    return result


if __name__ == "__main__":
    main()
