"""Replay exported Webots ``.motion`` files on an independent simulation of NAO.

The pipeline's own physics check (``pipeline.physics``) simulates a MuJoCo NAO that the
project builds from its own robot tables. This script is the cross-check a user would do:
it replays the *exported files* on a different model of the same robot, built from the
Aldebaran/ros-naoqi V5 URDF (``../shared/reference/nao_v50.urdf``, meshes stripped), with
other contact and servo parameters (1 ms Euler steps, other friction, stiffness, damping,
sole size) and its own fall test. Nothing here is imported by the pipeline, and of the
pipeline it uses only :mod:`pipeline.urdf` (the URDF with its meshes stripped, as the tests load it)
and the export's file suffix from :mod:`pipeline.layout`.

Usage::

    .venv/bin/python scripts/independent_replay.py models/motion_library/synthetic
    .venv/bin/python scripts/independent_replay.py models/motion_library/kg10 --kp 40 80 150

Prints one line per (motion, stiffness) and a summary; exits 1 if any replay fell.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.layout import WEBOTS_SUFFIX
from pipeline.urdf import REFERENCE_URDF, write_stripped_urdf

URDF = REFERENCE_URDF
#: Sole box (m), relative to the ankle frame: toe +0.11, heel -0.05, inner 0.038,
#: outer 0.05 (reference/nao.md), the sole plane 45.11 mm below the ankle (URDF).
SOLE_HALF = (0.080, 0.044, 0.004)
SOLE_Z = -0.04511 + SOLE_HALF[2]


@dataclass(frozen=True)
class Params:
    """Contact and servo parameters of the independent simulation."""

    kp: float
    kv: float = 0.4
    friction: float = 0.8
    timestep: float = 0.001
    settle_s: float = 1.0
    hold_s: float = 1.0
    sole_scale: float = 0.95


def load_motion(path: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Parse a Webots ``.motion`` file: times (s), joint names, poses (n, k) radians."""
    lines = [ln.strip() for ln in path.read_text().splitlines() if ln.strip()]
    header = lines[0].split(",")
    if not header[0].startswith("#WEBOTS_MOTION"):
        raise ValueError(f"{path}: not a Webots motion file")
    names = header[2:]
    times, poses = [], []
    for ln in lines[1:]:
        parts = ln.split(",")
        mm, ss, ms = (int(x) for x in parts[0].split(":"))
        times.append(60 * mm + ss + ms / 1000.0)
        poses.append([float(x) if x not in ("", "*") else np.nan for x in parts[2:]])
    return np.array(times), names, np.array(poses, dtype=np.float64)


def build_model(p: Params):
    """MuJoCo model from the URDF with a free base, sole boxes and position servos."""
    import mujoco

    with tempfile.TemporaryDirectory() as d:
        path = write_stripped_urdf(Path(d) / "nao.urdf", URDF, mujoco=True)
        spec = mujoco.MjSpec.from_file(str(path))
    spec.option.timestep = p.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    base = spec.worldbody.first_body()
    base.add_freejoint()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1],
                            friction=[p.friction, 0.005, 0.0001])
    half = [SOLE_HALF[0] * p.sole_scale, SOLE_HALF[1] * p.sole_scale, SOLE_HALF[2]]
    for body_name, side in (("l_ankle", 1.0), ("r_ankle", -1.0)):
        body = spec.body(body_name)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=half, pos=[0.03, side * 0.006, SOLE_Z],
                      friction=[p.friction, 0.005, 0.0001], mass=0)
    for j in spec.joints:
        if j.type != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        j.damping = [0.05, 0.0, 0.0] if np.size(j.damping) == 3 else 0.05
        j.armature = 0.005
        if "Finger" in j.name or "Thumb" in j.name or j.name.endswith("Hand"):
            continue
        act = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.gainprm[0] = p.kp
        act.biasprm[:3] = [0.0, -p.kp, -p.kv]
        effort = 3.348 if ("Hip" in j.name or "Ankle" in j.name or "Knee" in j.name) else 1.8
        act.forcelimited = True
        act.forcerange = [-effort, effort]
    return spec.compile()


def _targets(model, names: list[str], pose: np.ndarray) -> np.ndarray:
    """Actuator targets for one pose; HipYawPitch (one motor) commands both sides."""
    import mujoco

    ctrl = np.zeros(model.nu)
    value = dict(zip(names, pose, strict=True))
    if "LHipYawPitch" in value:
        value.setdefault("RHipYawPitch", value["LHipYawPitch"])
    for i in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        v = value.get(name, 0.0)
        ctrl[i] = 0.0 if not np.isfinite(v) else v
    return ctrl


def _place(model, data, ctrl: np.ndarray) -> None:
    """Put the robot in the commanded pose with the lower sole on the floor."""
    import mujoco

    for i in range(model.nu):
        jid = model.actuator_trnid[i, 0]
        data.qpos[model.jnt_qposadr[jid]] = ctrl[i]
    data.qpos[:3] = 0.0
    data.qpos[3:7] = [1, 0, 0, 0]
    mujoco.mj_forward(model, data)
    soles = [data.site_xpos[k][2] for k in range(model.nsite)] if model.nsite else []
    lowest = min([data.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b)][2]
                  for b in ("l_sole", "r_sole")] + soles)
    data.qpos[2] = -lowest + 0.0005
    mujoco.mj_forward(model, data)


def replay(path: Path, p: Params) -> dict[str, float | bool]:
    """Settle in the first pose, play the file at its timing, hold; falls and tilt."""
    import mujoco

    times, names, poses = load_motion(path)
    model = build_model(p)
    data = mujoco.MjData(model)
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")
    _place(model, data, _targets(model, names, poses[0]))
    total = p.settle_s + times[-1] + p.hold_s
    n = int(total / p.timestep)
    z0, min_ratio, max_tilt, fell_at = None, 1.0, 0.0, math.nan
    for k in range(n):
        t = k * p.timestep - p.settle_s
        pose = np.array([np.interp(t, times, poses[:, c]) for c in range(poses.shape[1])])
        data.ctrl[:] = _targets(model, names, pose)
        mujoco.mj_step(model, data)
        if k % 10:
            continue
        z = data.xpos[torso][2]
        if z0 is None and t >= -0.5:
            z0 = z
        up = data.xmat[torso].reshape(3, 3)[:, 2]
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, up[2]))))
        max_tilt = max(max_tilt, tilt)
        if z0:
            min_ratio = min(min_ratio, z / z0)
        if (z0 and z < 0.6 * z0) or tilt > 45.0:
            fell_at = t
            break
    return {"fell": not math.isnan(fell_at), "fall_time_s": fell_at,
            "min_height_ratio": min_ratio, "max_tilt_deg": max_tilt}


def main(argv: list[str] | None = None) -> int:
    """Replay every ``*.motion`` under the given library folders; exit 1 on any fall."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("library", nargs="+", type=Path, help="motion library folder(s)")
    ap.add_argument("--kp", nargs="+", type=float, default=[40.0, 80.0, 150.0])
    ap.add_argument("--friction", type=float, default=0.8)
    args = ap.parse_args(argv)
    if not URDF.is_file():
        print(f"reference URDF not found at {URDF}", file=sys.stderr)
        return 2
    files = sorted(f for d in args.library for f in d.rglob(f"*{WEBOTS_SUFFIX}"))
    if not files:
        print(f"no {WEBOTS_SUFFIX} files found", file=sys.stderr)
        return 2
    falls = 0
    for f in files:
        for kp in args.kp:
            r = replay(f, Params(kp=kp, friction=args.friction))
            falls += bool(r["fell"])
            print(f"{f.parent.name:28s} kp={kp:5.0f}  {'FELL' if r['fell'] else 'ok  '}"
                  f"  min height {r['min_height_ratio']:.2f}  max tilt {r['max_tilt_deg']:5.1f} deg")
    print(f"{falls} of {len(files) * len(args.kp)} replays fell ({len(files)} motions)")
    return 1 if falls else 0


if __name__ == "__main__":
    raise SystemExit(main())
