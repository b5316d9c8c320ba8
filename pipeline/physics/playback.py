"""Play a joint trajectory on the simulated NAO: settle, play at the exported timing, hold.

:func:`simulate_playback` places the robot on its lower sole in the trajectory's first
pose, lets it settle under servo control (``settle_s``), plays the joint targets
interpolated at the simulation step, holds the last pose ``hold_s`` and reports falls,
stance-foot slip, whether lifted feet really leave the floor, and the centre of pressure.
The simulation runs open loop through ``mujoco.rollout`` in one-second chunks (no Python
per step) and stops at the first chunk that contains a fall.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from pipeline.config import PhysicsSettings
from pipeline.joints import NAO_JOINTS
from pipeline.physics import metrics
from pipeline.physics.commands import (
    initial_placement,
    interpolate_commands,
    lifted_feet,
    pose_references,
    trajectory_arrays,
)
from pipeline.physics.model import SENSOR_LAYOUT, compiled_model, joint_qpos_index
from pipeline.physics.params import physics_params
from pipeline.robot.model import RobotModel, robot_model

if TYPE_CHECKING:
    import mujoco

_OFFSETS: dict[str, slice] = {}
_start = 0
for _name, _width in SENSOR_LAYOUT:
    _OFFSETS[_name] = slice(_start, _start + _width)
    _start += _width


@dataclass(frozen=True)
class Variant:
    """Contact / servo parameters of one run (None = the parameters' nominal value)."""

    name: str = "nominal"
    friction: float | None = None
    damping_nms_per_rad: float | None = None
    delay_s: float = 0.0
    #: Scales of the servo stiffness and of the sole boxes' length and width.
    stiffness_scale: float = 1.0
    sole_scale: float = 1.0


@dataclass
class PlaybackResult:
    """What one playback did (scalars, then per-recorded-frame traces after settling).

    Attributes
    ----------
    fell : bool
    fall_time_s : float
        Seconds from the start of playback (negative: during settling); NaN if no fall.
    min_height_ratio : float
        Lowest torso height over its pose's standing height.
    max_tilt_deg : float
        Largest torso tilt from the pose's upright, degrees.
    slip_mm, slip_left_mm, slip_right_mm : float
        Largest horizontal displacement of a foot while it bears load, millimetres.
    lift_unloaded_fraction : float
        Share of lifted (frame, foot) pairs with no contact force (NaN: nothing lifted).
    n_lifted : int
    time_s : ndarray (m,), force_n (m, 2), cop_xy (m, 2), com_xy (m, 2)
        Recorded traces from the start of playback (world x/y, metres; newtons).
    """

    stiffness_nm_per_rad: float
    variant: str
    fell: bool
    fall_time_s: float
    min_height_ratio: float
    max_tilt_deg: float
    slip_mm: float
    slip_left_mm: float
    slip_right_mm: float
    lift_unloaded_fraction: float
    n_lifted: int
    sim_s: float
    wall_s: float
    time_s: np.ndarray = field(repr=False)
    force_n: np.ndarray = field(repr=False)
    cop_xy: np.ndarray = field(repr=False)
    com_xy: np.ndarray = field(repr=False)

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_s / self.wall_s if self.wall_s > 0 else float("inf")

    def summary(self) -> dict[str, Any]:
        """Return the scalar fields as a flat dict (one row of a physics table)."""
        keys = ("stiffness_nm_per_rad", "variant", "fell", "fall_time_s", "min_height_ratio",
                "max_tilt_deg", "slip_mm", "slip_left_mm", "slip_right_mm",
                "lift_unloaded_fraction", "n_lifted", "sim_s", "wall_s")  # fmt: skip
        out = {k: getattr(self, k) for k in keys}
        out["realtime_factor"] = self.realtime_factor
        return out


def _actuator_columns(mj_model: mujoco.MjModel) -> np.ndarray:
    """Column of the (m, 24) command matrix that drives each actuator, shape (nu,)."""
    import mujoco

    names = [
        mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(mj_model.nu)
    ]
    return np.array([NAO_JOINTS.index(n) for n in names])


def _initial_state(mj_model: mujoco.MjModel, q0: np.ndarray, model: RobotModel) -> np.ndarray:
    import mujoco

    data = mujoco.MjData(mj_model)
    pos, quat = initial_placement(q0, model)
    data.qpos[:3], data.qpos[3:7] = pos, quat
    for j, adr in joint_qpos_index(mj_model).items():
        data.qpos[adr] = q0[NAO_JOINTS.index(j)]
    mujoco.mj_forward(mj_model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(mj_model, spec))
    mujoco.mj_getState(mj_model, data, state, spec)
    return state


def _fallen(
    sens: np.ndarray, ref: dict[str, np.ndarray], p: PhysicsSettings
) -> tuple[np.ndarray, np.ndarray]:
    """Height ratio and tilt error (deg) of recorded frames against their pose references."""
    ratio = sens[:, _OFFSETS["torso_pos"]][:, 2] / ref["height"]
    tilt = metrics.tilt_error_deg(sens[:, _OFFSETS["torso_quat"]], ref["up"])
    return ratio, tilt


def _literal(sens: np.ndarray, t_rec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the literal fall signals: torso height over its settled height, tilt from vertical (deg).

    The settled height is the torso's at the end of the settle (the last frame before
    playback, the StandInit pose).
    """
    z = sens[:, _OFFSETS["torso_pos"]][:, 2]
    i0 = max(int(np.searchsorted(t_rec, 0.0)) - 1, 0)
    vertical = np.broadcast_to([0.0, 0.0, 1.0], (len(z), 3))
    up = metrics.tilt_error_deg(sens[:, _OFFSETS["torso_quat"]], vertical)
    return z / z[i0], up


def _run(mj_model: mujoco.MjModel, state0: np.ndarray, ctrl: np.ndarray, ref: dict, p: PhysicsSettings) -> np.ndarray:
    """Roll out ``ctrl`` (m, nu) in one-second chunks; recorded sensor rows (k, nsensor)."""
    import mujoco
    from mujoco import rollout

    data = mujoco.MjData(mj_model)
    chunk = max(p.record_every, int(round(1.0 / p.timestep_s)) // p.record_every * p.record_every)
    rows, state = [], state0
    for start in range(0, len(ctrl), chunk):
        c = ctrl[start : start + chunk]
        states, sens = rollout.rollout(mj_model, data, state[None, :], c[None, :, :])
        rec = sens[0, p.record_every - 1 :: p.record_every]
        rows.append(rec)
        state = states[0, -1]
        k0 = start // p.record_every
        sub = {key: v[k0 : k0 + len(rec)] for key, v in ref.items()}
        ratio, tilt = _fallen(rec, sub, p)
        if metrics.fall_index(ratio, tilt, p.fall_height_ratio, p.fall_tilt_deg) >= 0:
            break
    return np.concatenate(rows) if rows else np.zeros((0, mj_model.nsensordata))


def simulate_playback(
    traj_df: pd.DataFrame,
    stiffness_nm_per_rad: float,
    settings: Any = None,
    *,
    variant: Variant | None = None,
    model: RobotModel | None = None,
) -> PlaybackResult:
    """Settle in the first pose, play ``traj_df`` at its timing, hold the last pose.

    Parameters
    ----------
    traj_df : DataFrame
        ``time_s`` (s, strictly increasing) and the 24 ``NAO_JOINTS`` (rad); optional bool
        ``contact_left`` / ``contact_right`` (the plan's contacts; else lifted feet are
        found kinematically, :func:`~pipeline.physics.commands.lifted_feet`).
    stiffness_nm_per_rad : float
        Servo stiffness of every joint.
    settings : Settings, PhysicsSettings or None
        The ``[physics]`` parameters (:func:`~pipeline.physics.params.physics_params`).
    variant : Variant, optional
        Friction / damping / command-delay perturbation (default nominal).
    model : RobotModel, optional
        Default V5.

    Returns
    -------
    PlaybackResult
    """
    p, v, model = physics_params(settings), variant or Variant(), model or robot_model()
    t, q = trajectory_arrays(traj_df, model)
    lifted = lifted_feet(traj_df, q, model, p.lift_threshold_m, p.min_lift_s, t)
    stiffness = float(stiffness_nm_per_rad) * v.stiffness_scale
    mj_model = compiled_model(
        stiffness, p, v.friction, v.damping_nms_per_rad, model.version, v.sole_scale
    )
    h = p.timestep_s
    n_settle = int(math.ceil(p.settle_s / h / p.record_every)) * p.record_every
    n_play = int(math.ceil((t[-1] + p.hold_s) / h / p.record_every)) * p.record_every
    tau = (np.arange(n_settle + n_play) - n_settle) * h  # playback time of each step's command
    commands = interpolate_commands(t, q, tau - v.delay_s)
    ctrl = commands[:, _actuator_columns(mj_model)]
    rec_steps = np.arange(p.record_every - 1, len(tau), p.record_every)
    ref = pose_references(commands[rec_steps], model)
    wall = time.perf_counter()
    sens = _run(mj_model, _initial_state(mj_model, q[0], model), ctrl, ref, p)
    wall = time.perf_counter() - wall
    return _result(sens, tau[rec_steps] + h, t, lifted, ref, p, stiffness, v.name, wall)


def _result(
    sens: np.ndarray,
    t_rec: np.ndarray,
    t: np.ndarray,
    lifted: np.ndarray,
    ref: dict,
    p: PhysicsSettings,
    stiffness: float,
    name: str,
    wall: float,
) -> PlaybackResult:
    """Metrics of the recorded rows (the run may have stopped early at a fall)."""
    k = len(sens)
    t_rec = t_rec[:k]
    ratio, tilt = _fallen(sens, {key: v[:k] for key, v in ref.items()}, p)
    i_fall = metrics.fall_index(ratio, tilt, p.fall_height_ratio, p.fall_tilt_deg)
    if p.literal_fall and k:
        i_abs = metrics.fall_index(*_literal(sens, t_rec), p.fall_height_ratio, p.fall_tilt_deg)
        i_fall = i_abs if i_fall < 0 or 0 <= i_abs < i_fall else i_fall
    end = k if i_fall < 0 else i_fall
    play = (t_rec >= 0) & (np.arange(k) < end)
    force = np.stack(
        [np.linalg.norm(sens[:, _OFFSETS[f"{s}_contact"]][:, :3], axis=1) for s in "lr"], axis=1
    )
    foot_cop = np.stack([sens[:, _OFFSETS[f"{s}_contact"]][:, 3:5] for s in "lr"], axis=1)
    loaded = force > p.contact_force_n
    slips = [1000.0 * metrics.stance_slip_m(sens[play, _OFFSETS[f"{s}_sole_pos"]][:, :2], loaded[play, i])
             for i, s in enumerate("lr")]  # fmt: skip
    idx = np.clip(np.searchsorted(t, t_rec, side="right") - 1, 0, len(t) - 1)
    lift_mask = lifted[idx] & (t_rec <= t[-1])[:, None] & play[:, None]
    frac, n_lift = metrics.lift_unloaded_fraction(lift_mask, force, p.contact_force_n)
    return PlaybackResult(
        stiffness_nm_per_rad=stiffness, variant=name, fell=i_fall >= 0,
        fall_time_s=float(t_rec[i_fall]) if i_fall >= 0 else float("nan"),
        min_height_ratio=float(ratio[:end + 1].min()) if k else float("nan"),
        max_tilt_deg=float(tilt[:end + 1].max()) if k else float("nan"),
        slip_mm=max(slips), slip_left_mm=slips[0], slip_right_mm=slips[1],
        lift_unloaded_fraction=frac, n_lifted=n_lift,
        sim_s=float(k * p.record_every * p.timestep_s), wall_s=wall,
        time_s=t_rec[t_rec >= 0], force_n=force[t_rec >= 0],
        cop_xy=metrics.centre_of_pressure(force, foot_cop, p.contact_force_n)[t_rec >= 0],
        com_xy=sens[t_rec >= 0, _OFFSETS["com"]][:, :2],
    )  # fmt: skip
