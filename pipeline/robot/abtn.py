"""ABTN: the paper's adaptive balancing technique for NAO (§3.2, Algorithms 1 and 2).

:func:`abtn_balance` turns a NAO joint-angle trajectory into a balanced one,
frame by frame, vectorised over frames (the per-frame decisions are masks):

1. **Sanitise**: joints clipped to their limits (``NAO_V5_LIMITS``; the ankle roll also
   to the pitch-dependent anti-collision table), RHipYawPitch := LHipYawPitch (one motor).
2. **Support phase** from the input pose (:func:`pipeline.robot.support.support_phase`):
   double, left or right support.
3. **Algorithm 1 (pitch control)** on the stance leg (in double support on the mean of
   both legs, the same change then applied to both so the soles stay parallel): ankle
   pitch by eq. 8; if RealZ is outside [realz_min_m, realz_max_m], knee pitch by eq. 11;
   if still outside, hip pitch by eq. 13; each constrained to Table III's limits.
4. **Algorithm 2 (roll control)** in single support on the stance leg: ankle roll by
   eq. 17 from the motion's hip roll, constrained to Table IV and the pitch-dependent
   table; if RealY is outside [realy_min_m, realy_max_m], hip roll by eq. 18.
   Steps 3-4 run ``iterations`` times (the paper's ``for i = 0 to 2``), the CoM (L4, t_p,
   L5, t_r) recomputed by FK between passes. The swing leg is never changed.
5. **Verification** with the full FK CoM and the true support polygon. Where the CoM's
   ground projection is outside, or within ``margin_m`` of the edge, a few damped Newton
   steps move it towards the polygon's centroid: first on the stance ankle (pitch,
   roll), then on the stance hip (pitch, roll); in double support on both ankle pitches
   together and a lateral sway (both ankle rolls +θ, both hip rolls −θ, torso upright).
6. **Infeasible frames** (still outside): the paper's algorithms "exit"; here the frame
   is flagged ``feasible = False`` and the last balanced pose of the same recording is
   held (``held = True``; before the first feasible frame the first feasible one is used,
   and a recording with none holds the balanced zero pose).

The model is quasi-static: the stance sole is flat on level ground and the CoM's ground
projection must lie in the support polygon; velocities, accelerations (ZMP) and contact
forces are not modelled. Resolutions of the paper's ambiguities are documented in
:mod:`pipeline.robot.planar` and ``docs/BALANCE.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np
import pandas as pd

from pipeline.config import BalanceSettings
from pipeline.joints import NAO_JOINTS
from pipeline.robot.angles import LEG_JOINTS, J, clamp_to_limits, joint_matrix, tie_hip_yaw_pitch
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, ankle_roll_limits, robot_model
from pipeline.robot.planar import (
    FrontalModel,
    ankle_pitch_for_balance,
    ankle_roll_for_balance,
    frontal_com_offset,
    frontal_model,
    hip_pitch_for_balance,
    hip_roll_for_balance,
    knee_pitch_for_balance,
    sagittal_com_offset,
    sagittal_model,
)
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    PHASE_NAMES,
    RIGHT,
    SupportState,
    combine_phases,
    debounce_phases,
    foot_lift_heights,
    support_phase_from_feet,
    support_phase_from_hip_roll,
    support_state,
)


class PitchStage(IntEnum):
    """Algorithm 1's outcome per frame: the stage whose RealZ met the range, or FAILED."""

    NONE = 0  # never produced: pitch control always runs
    ANKLE = 1
    KNEE = 2
    HIP = 3
    FAILED = 4


class RollStage(IntEnum):
    """Algorithm 2's outcome per frame (NONE: not in single support)."""

    NONE = 0
    ANKLE_ROLL = 1
    HIP_ROLL = 2
    FAILED = 3


#: Stage code → name, as written in the report.
PITCH_STAGES: tuple[str, ...] = tuple(st.name.lower() for st in PitchStage)
ROLL_STAGES: tuple[str, ...] = tuple(st.name.lower() for st in RollStage)

_FD_STEP = 1e-4  # rad, finite-difference step of the correction's Jacobian
_MAX_STEP = 0.2  # rad, largest Newton step of the correction


def enforce_limits(q: np.ndarray, model: RobotModel) -> np.ndarray:
    """Joint limits, the pitch-dependent ankle-roll limit and the shared hip motor.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians

    Returns
    -------
    ndarray, shape (n, 24): a new array inside every limit, RHipYawPitch = LHipYawPitch.
    """
    q = tie_hip_yaw_pitch(clamp_to_limits(q, model.limits))
    for side in "LR":
        lo, hi = ankle_roll_limits(q[:, J[f"{side}AnklePitch"]], side, model)
        q[:, J[f"{side}AnkleRoll"]] = np.clip(q[:, J[f"{side}AnkleRoll"]], lo, hi)
    return q


def _limits(name: str, model: RobotModel) -> tuple[float, float]:
    return model.limits[name]


def _stance_limits(
    joint: str, phase: np.ndarray, model: RobotModel
) -> tuple[np.ndarray, np.ndarray]:
    """Limits of ``joint`` (e.g. "KneePitch") for the stance leg(s); both legs' intersection in double support."""
    llo, lhi = _limits(f"L{joint}", model)
    rlo, rhi = _limits(f"R{joint}", model)
    lo = np.where(phase == LEFT, llo, np.where(phase == RIGHT, rlo, max(llo, rlo)))
    hi = np.where(phase == LEFT, lhi, np.where(phase == RIGHT, rhi, min(lhi, rhi)))
    return lo, hi


def pitch_control(
    q: np.ndarray, com: np.ndarray, phase: np.ndarray, model: RobotModel, settings: BalanceSettings
) -> tuple[np.ndarray, np.ndarray]:
    """One pass of Algorithm 1 over all frames.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    com : ndarray, shape (n, 3), metres
        Whole-body CoM of ``q`` in the torso frame (gives L4 and t_p).
    phase : ndarray of int, shape (n,)
    model : RobotModel
    settings : BalanceSettings

    Returns
    -------
    q_new : ndarray, shape (n, 24)
    stage : ndarray of int8, shape (n,)
        1 ankle, 2 knee, 3 hip (the stage whose RealZ met the range), 4 failed.
    """
    wl = (phase != RIGHT).astype(np.float64)
    wr = (phase != LEFT).astype(np.float64)
    w = wl + wr

    def stance(joint: str) -> np.ndarray:
        return (wl * q[:, J[f"L{joint}"]] + wr * q[:, J[f"R{joint}"]]) / w

    a0, k0, h0 = stance("AnklePitch"), stance("KneePitch"), stance("HipPitch")
    sag = sagittal_model(com, model)
    lo_a, hi_a = _stance_limits("AnklePitch", phase, model)
    lo_k, hi_k = _stance_limits("KneePitch", phase, model)
    lo_h, hi_h = _stance_limits("HipPitch", phase, model)

    def in_range(a: np.ndarray, k: np.ndarray, h: np.ndarray) -> np.ndarray:
        x = sagittal_com_offset(a, k, h, sag)
        return (settings.realz_min_m < x) & (x < settings.realz_max_m)

    a1 = np.clip(ankle_pitch_for_balance(h0, k0, sag), lo_a, hi_a)
    ok1 = in_range(a1, k0, h0)
    k1 = np.where(ok1, k0, knee_pitch_for_balance(a1, h0, k0, lo_k, hi_k, sag))
    ok2 = ~ok1 & in_range(a1, k1, h0)
    h1 = np.where(ok1 | ok2, h0, hip_pitch_for_balance(a1, k1, h0, lo_h, hi_h, sag))
    ok3 = ~ok1 & ~ok2 & in_range(a1, k1, h1)
    stage = np.select(
        [ok1, ok2, ok3], [PitchStage.ANKLE, PitchStage.KNEE, PitchStage.HIP], PitchStage.FAILED
    ).astype(np.int8)

    out = q.copy()
    for joint, delta in (("AnklePitch", a1 - a0), ("KneePitch", k1 - k0), ("HipPitch", h1 - h0)):
        out[:, J[f"L{joint}"]] += wl * delta
        out[:, J[f"R{joint}"]] += wr * delta
    return clamp_to_limits(out, model.limits), stage


def roll_control(
    q: np.ndarray, com: np.ndarray, phase: np.ndarray, model: RobotModel, settings: BalanceSettings
) -> tuple[np.ndarray, np.ndarray]:
    """One pass of Algorithm 2 over the single-support frames.

    Returns
    -------
    q_new : ndarray, shape (n, 24)
    stage : ndarray of int8, shape (n,)
        0 double support (not applied), 1 ankle roll, 2 hip roll (the stage whose RealY
        met the range), 3 failed.
    """
    out = q.copy()
    stage = np.zeros(len(q), dtype=np.int8)
    for side, code, outward in (("L", LEFT, 1.0), ("R", RIGHT, -1.0)):
        m = phase == code
        if not m.any():
            continue
        qs = q[m]
        ap, kp = qs[:, J[f"{side}AnklePitch"]], qs[:, J[f"{side}KneePitch"]]
        hr0 = qs[:, J[f"{side}HipRoll"]]
        fr = frontal_model(com[m], side, ap, kp, model)
        lo_a, hi_a = ankle_roll_limits(ap, side, model)
        lo_h, hi_h = _limits(f"{side}HipRoll", model)

        def in_range(
            a: np.ndarray, h: np.ndarray, fr: FrontalModel = fr, outward: float = outward
        ) -> np.ndarray:
            y = outward * frontal_com_offset(a, h, fr)
            return (settings.realy_min_m < y) & (y < settings.realy_max_m)

        ar = np.clip(ankle_roll_for_balance(hr0, fr), lo_a, hi_a)
        ok1 = in_range(ar, hr0)
        hr = np.where(ok1, hr0, hip_roll_for_balance(ar, hr0, lo_h, hi_h, fr))
        ok2 = ~ok1 & in_range(ar, hr)
        stage[m] = np.select([ok1, ok2], [RollStage.ANKLE_ROLL, RollStage.HIP_ROLL], RollStage.FAILED)
        out[np.flatnonzero(m), J[f"{side}AnkleRoll"]] = ar
        out[np.flatnonzero(m), J[f"{side}HipRoll"]] = hr
    return out, stage


# --------------------------------------------------------------------------- correction


def _unit(*names: str, signs: tuple[float, ...] | None = None) -> np.ndarray:
    v = np.zeros(len(NAO_JOINTS))
    for name, sgn in zip(names, signs or (1.0,) * len(names), strict=True):
        v[J[name]] = sgn
    return v


#: Correction directions in joint space per phase and level: (2, 24) each.
_SWAY = _unit("LAnkleRoll", "RAnkleRoll", "LHipRoll", "RHipRoll", signs=(1.0, 1.0, -1.0, -1.0))
_DIRECTIONS = {
    ("ankle", LEFT): np.stack([_unit("LAnklePitch"), _unit("LAnkleRoll")]),
    ("ankle", RIGHT): np.stack([_unit("RAnklePitch"), _unit("RAnkleRoll")]),
    ("ankle", DOUBLE): np.stack([_unit("LAnklePitch", "RAnklePitch"), _SWAY]),
    ("hip", LEFT): np.stack([_unit("LHipPitch"), _unit("LHipRoll")]),
    ("hip", RIGHT): np.stack([_unit("RHipPitch"), _unit("RHipRoll")]),
    ("hip", DOUBLE): np.stack([_unit("LHipPitch", "RHipPitch"), _SWAY]),
}


def correct_com(
    q: np.ndarray, phase: np.ndarray, model: RobotModel, settings: BalanceSettings
) -> tuple[np.ndarray, np.ndarray, SupportState]:
    """Full-FK verification and correction of the CoM's ground projection.

    For frames whose margin is below ``settings.margin_m``, damped Newton steps (finite-
    difference Jacobian of the projection, joint limits enforced after each step, a step
    kept only if it raises the margin) move the CoM projection towards the support
    polygon's centroid: ``correction_steps`` on the ankle level, then as many on the hip
    level (see the module docstring for the directions).

    Returns
    -------
    q_new : ndarray, shape (n, 24)
    corrected : ndarray of bool, shape (n,)
        Frames the correction changed.
    state : SupportState
        :func:`pipeline.robot.support.support_state` of ``q_new``.
    """
    q = q.copy()
    state = support_state(q, phase, model)
    corrected = np.zeros(len(q), dtype=bool)
    for level in ("ankle", "hip"):
        D = np.empty((len(q), 2, len(NAO_JOINTS)))
        for code in (DOUBLE, LEFT, RIGHT):
            D[phase == code] = _DIRECTIONS[(level, code)]
        for _ in range(settings.correction_steps):
            todo = np.flatnonzero(state.margin < settings.margin_m)
            if todo.size == 0:
                return q, corrected, state
            qs, ph, Ds = q[todo], phase[todo], D[todo]
            base = state.com_ref[todo, :2]
            jac = np.empty((todo.size, 2, 2))
            for j in range(2):
                sj = support_state(qs + _FD_STEP * Ds[:, j], ph, model)
                jac[:, :, j] = (sj.com_ref[:, :2] - base) / _FD_STEP
            err = state.centroid[todo] - base
            jt = np.swapaxes(jac, 1, 2)
            lhs = jt @ jac + 1e-6 * np.eye(2)
            u = np.linalg.solve(lhs, (jt @ err[:, :, None]))[:, :, 0]
            u = np.clip(u, -_MAX_STEP, _MAX_STEP)
            q_new = enforce_limits(qs + u[:, 0:1] * Ds[:, 0] + u[:, 1:2] * Ds[:, 1], model)
            s_new = support_state(q_new, ph, model)
            better = s_new.margin > state.margin[todo]
            idx = todo[better]
            q[idx] = q_new[better]
            corrected[idx] = True
            for val, new in zip(state, s_new, strict=True):
                val[idx] = new[better]
    return q, corrected, state


# --------------------------------------------------------------------------- driver


def _hold_sources(feasible: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """Return, for each frame, the row to copy (−1 where its group has no feasible row).

    The row is the frame itself if feasible, else the last feasible row of its group
    (the first one after it if none before).
    """
    n = len(feasible)
    pos = np.arange(n)
    last = pd.Series(np.where(feasible, pos, -1)).groupby(groups).cummax().to_numpy()
    nxt_rev = pd.Series(np.where(feasible, pos, n)[::-1]).groupby(groups[::-1]).cummin().to_numpy()
    nxt = nxt_rev[::-1]
    return np.where(last >= 0, last, np.where(nxt < n, nxt, -1))


def _changed_strings(delta: np.ndarray, names: tuple[str, ...], tol: float = 1e-6) -> np.ndarray:
    """Comma-separated names of the joints with |delta| > tol, per frame (vectorised via bitmasks)."""
    mask = np.abs(delta) > tol
    bits = (mask * (1 << np.arange(len(names)))).sum(axis=1)
    uniq, inv = np.unique(bits, return_inverse=True)
    labels = np.array(
        [",".join(nm for i, nm in enumerate(names) if b >> i & 1) for b in uniq], dtype=object
    )
    return labels[inv.reshape(-1)]


@dataclass
class AbtnResult:
    """Steps 1-5 of the module docstring on an angle matrix (before holding).

    Attributes
    ----------
    q0, q : ndarray, shape (n, 24)
        Sanitised input and balanced output, radians.
    phase, ph_hip, ph_feet : ndarray of int8, shape (n,)
        The phase used, the hip-roll rule's and the foot-height rule's.
    before, after : SupportState
        Of ``q0`` and ``q`` under ``phase``.
    pitch_stage, roll_stage : ndarray of int8, shape (n,)
        :class:`PitchStage` / :class:`RollStage` codes.
    corrected : ndarray of bool, shape (n,)
    """

    q0: np.ndarray
    q: np.ndarray
    phase: np.ndarray
    ph_hip: np.ndarray
    ph_feet: np.ndarray
    before: SupportState
    after: SupportState
    pitch_stage: np.ndarray
    roll_stage: np.ndarray
    corrected: np.ndarray


def _abtn_passes(q: np.ndarray, com0: np.ndarray, phase: np.ndarray, model: RobotModel,
                 s: BalanceSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run ``iterations`` passes of Algorithms 1 + 2.

    Returns the balanced angles and the deepest successful pitch / roll stage per frame
    ("failed" if the last pass failed).
    """
    pitch_best = np.zeros(len(q), dtype=np.int8)
    roll_best = np.zeros(len(q), dtype=np.int8)
    ps = rs = np.zeros(len(q), dtype=np.int8)
    for it in range(s.iterations):
        com = com0 if it == 0 else com_matrix(q, model)
        q, ps = pitch_control(q, com, phase, model, s)
        q, rs = roll_control(q, com, phase, model, s)
        q = enforce_limits(q, model)
        pitch_best = np.maximum(pitch_best, np.where(ps == PitchStage.FAILED, 0, ps))
        roll_best = np.maximum(roll_best, np.where(rs == RollStage.FAILED, 0, rs))
    pitch = np.where(ps == PitchStage.FAILED, PitchStage.FAILED, pitch_best).astype(np.int8)
    roll = np.where(rs == RollStage.FAILED, RollStage.FAILED, roll_best).astype(np.int8)
    return q, pitch, roll


def _abtn_rule(s: BalanceSettings) -> str:
    """Return ABTN's own phase rule.

    "contacts" without a given phase falls back to "both" (the rule ABTN used before
    contacts existed; the balance entry point passes the contacts).
    """
    return "both" if s.support_rule == "contacts" else s.support_rule


def abtn_matrix(
    q_in: np.ndarray, model: RobotModel, s: BalanceSettings, groups: np.ndarray,
    phase: np.ndarray | None = None,
) -> AbtnResult:
    """Run steps 1-5 of the module docstring on an angle matrix (no holding).

    ``phase`` overrides the support rule (e.g. the human's contacts); by default it comes
    from ``s.support_rule`` ("both" | "hip_roll" | "feet") on the input pose.

    Parameters
    ----------
    q_in : ndarray, shape (n, 24), radians
        Input joint angles in :data:`NAO_JOINTS` order.
    model : RobotModel
    s : BalanceSettings
    groups : ndarray of int, shape (n,)
        Recording code per frame (phases are debounced within a recording).
    phase : ndarray of int, shape (n,), optional
        Support phase per frame; overrides ``s.support_rule``.

    Returns
    -------
    AbtnResult
    """
    q0 = enforce_limits(q_in, model)
    soles0 = sole_transforms_matrix(q0, model)
    ph_hip = support_phase_from_hip_roll(q0, np.radians(s.roll_threshold_deg))
    ph_feet = support_phase_from_feet(soles0, s.lift_threshold_m)
    if phase is None:
        phase = debounce_phases(
            combine_phases(ph_hip, ph_feet, _abtn_rule(s)), ph_feet, groups, s.min_phase_frames
        )
    phase = np.asarray(phase, dtype=np.int8)
    before = support_state(q0, phase, model)
    q, pitch_stage, roll_stage = _abtn_passes(q0.copy(), before.com, phase, model, s)
    q, corrected, after = correct_com(q, phase, model, s)
    return AbtnResult(q0, q, phase, ph_hip, ph_feet, before, after, pitch_stage, roll_stage, corrected)


class _Held(NamedTuple):
    q: np.ndarray
    margin: np.ndarray
    phase: np.ndarray
    com: np.ndarray
    ground: np.ndarray
    soles: np.ndarray
    held: np.ndarray
    held_from: np.ndarray
    feasible: np.ndarray


def _hold_infeasible(res: AbtnResult, model: RobotModel, s: BalanceSettings, groups: np.ndarray) -> _Held:
    """Step 6: infeasible frames hold the last balanced pose of their recording."""
    q, after = res.q.copy(), res.after
    out = _Held(q, after.margin.copy(), res.phase.copy(), after.com.copy(),
                after.com_ref[:, :2].copy(), after.soles.copy(),
                np.zeros(len(q), dtype=bool), np.full(len(q), -1, dtype=np.int64),
                after.margin >= s.margin_m)
    out.held[:] = ~out.feasible
    if not out.held.any():
        return out
    src = _hold_sources(out.feasible, groups)
    idx = np.flatnonzero(out.held & (src >= 0))
    out.held_from[idx] = src[idx]
    for arr in (out.q, out.margin, out.phase, out.com, out.ground, out.soles):
        arr[idx] = arr[src[idx]]
    none = np.flatnonzero(out.held & (src < 0))
    if none.size:
        z = abtn_matrix(np.zeros((1, len(NAO_JOINTS))), model, s, np.zeros(1))
        zero = (z.q[0], z.after.margin[0], z.phase[0], z.after.com[0], z.after.com_ref[0, :2], z.after.soles[0])
        for arr, val in zip((out.q, out.margin, out.phase, out.com, out.ground, out.soles), zero, strict=True):
            arr[none] = val
    return out


def _stage_names(res: AbtnResult, held: np.ndarray) -> np.ndarray:
    """Return the ``stage`` column: correction > roll (single support) > pitch stage > none."""
    ps, rs = res.pitch_stage, res.roll_stage
    stage = np.array(PITCH_STAGES, dtype=object)[np.where(ps < PitchStage.FAILED, ps, 0)]
    stage[(res.phase != DOUBLE) & np.isin(rs, (RollStage.ANKLE_ROLL, RollStage.HIP_ROLL))] = "roll"
    stage[res.corrected] = "correction"
    stage[held] = "none"
    return stage


def _abtn_report(q_in: np.ndarray, res: AbtnResult, h: _Held, index: pd.Index) -> pd.DataFrame:
    """``report_df`` of :func:`abtn_balance` (columns :data:`REPORT_COLUMNS`)."""
    lift = foot_lift_heights(h.soles)
    clearance = np.where(h.phase == LEFT, lift[:, 1], np.where(h.phase == RIGHT, lift[:, 0], np.nan))
    leg_idx = [J[nm] for nm in LEG_JOINTS]
    delta = h.q[:, leg_idx] - q_in[:, leg_idx]
    names = np.array(PHASE_NAMES, dtype=object)
    return pd.DataFrame(
        {
            "support": names[res.phase],
            "support_hip_roll": names[res.ph_hip],
            "support_feet": names[res.ph_feet],
            "balance_leg_rad": q_in[:, J["LHipRoll"]] + q_in[:, J["RHipRoll"]],
            "com_x": h.com[:, 0], "com_y": h.com[:, 1], "com_z": h.com[:, 2],
            "com_ground_x_before": res.before.com_ref[:, 0],
            "com_ground_y_before": res.before.com_ref[:, 1],
            "com_ground_x": h.ground[:, 0], "com_ground_y": h.ground[:, 1],
            "margin_before": res.before.margin,
            "margin_after": h.margin,
            "pitch_stage": np.array(PITCH_STAGES, dtype=object)[res.pitch_stage],
            "roll_stage": np.array(ROLL_STAGES, dtype=object)[res.roll_stage],
            "corrected": res.corrected & ~h.held,
            "stage": _stage_names(res, h.held),
            "feasible": h.feasible,
            "held": h.held,
            "held_from": h.held_from,
            "swing_clearance_m": clearance,
            **{f"delta_{nm}": delta[:, i] for i, nm in enumerate(LEG_JOINTS)},
            "changed": _changed_strings(delta, LEG_JOINTS),
        },
        index=index,
    )  # fmt: skip


def abtn_balance(
    angles_df: pd.DataFrame,
    settings: BalanceSettings | None = None,
    model: RobotModel | None = None,
    phase: np.ndarray | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Balance a NAO joint-angle trajectory with ABTN (Algorithms 1 and 2) plus an FK check.

    Parameters
    ----------
    angles_df : DataFrame
        One row per frame. Columns named after NAO joints are angles in radians (absent
        joints are 0); every other column (``recording_id``, ``frame``, ``time_s``, …) is
        passed through. Rows of several recordings may be mixed: holding never crosses a
        ``recording_id``. Frames must be in time order within a recording.
    settings : BalanceSettings, optional
        Default ``BalanceSettings()``.
    model : RobotModel, optional
        Default: ``robot_model(settings.robot_version)``.
    phase : ndarray of int, shape (n,), optional
        Support phase per row (e.g. from the human's contacts); default: ``support_rule``.

    Returns
    -------
    balanced_df : DataFrame
        Same index; the passthrough columns, then all 24 ``NAO_JOINTS`` (float64 radians,
        ankles included, inside every limit, RHipYawPitch = LHipYawPitch).
    report_df : DataFrame
        Same index, :data:`REPORT_COLUMNS` (docs/BALANCE.md, "ABTN report"): support
        phases, CoM (torso frame) and ground projections (reference sole frame) before /
        after, margins against ABTN's own phase's polygon, stages, ``feasible``, ``held``,
        ``held_from``, ``swing_clearance_m``, leg-joint deltas and ``changed``.

    Raises
    ------
    DataContractError
        Joint columns that are not numeric or hold NaN / infinite values.
    """
    s = settings or BalanceSettings()
    model = model or robot_model(s.robot_version)
    q_in = input_matrix(angles_df)
    passthrough = [c for c in angles_df.columns if c not in NAO_JOINTS]
    if len(q_in) == 0:
        return empty_outputs(angles_df, passthrough)
    groups = recording_groups(angles_df)
    res = abtn_matrix(q_in, model, s, groups, phase)
    held = _hold_infeasible(res, model, s, groups)
    balanced = pd.DataFrame(
        {**{c: angles_df[c].array for c in passthrough},
         **{nm: held.q[:, j] for j, nm in enumerate(NAO_JOINTS)}},
        index=angles_df.index,
    )  # fmt: skip
    return balanced, _abtn_report(q_in, res, held, angles_df.index)


def input_matrix(angles_df: pd.DataFrame) -> np.ndarray:
    """Return the (n, 24) angle matrix of a frame table, radians.

    An input with only RHipYawPitch uses it for both hip yaw-pitch joints.

    Parameters
    ----------
    angles_df : DataFrame, n rows
        Joint-angle columns (radians) named as in :data:`NAO_JOINTS`.

    Returns
    -------
    ndarray, shape (n, 24), radians
    """
    q_in = joint_matrix(angles_df)
    if "LHipYawPitch" not in angles_df.columns and "RHipYawPitch" in angles_df.columns:
        q_in[:, J["LHipYawPitch"]] = q_in[:, J["RHipYawPitch"]]
    return q_in


def recording_groups(angles_df: pd.DataFrame) -> np.ndarray:
    """Integer recording code per row (0 for all rows without ``recording_id``)."""
    if "recording_id" in angles_df.columns:
        return pd.factorize(angles_df["recording_id"])[0]
    return np.zeros(len(angles_df), dtype=np.int64)


#: Columns of ABTN's ``report_df`` in order (see :func:`abtn_balance`).
REPORT_COLUMNS: tuple[str, ...] = (
    "support", "support_hip_roll", "support_feet", "balance_leg_rad",
    "com_x", "com_y", "com_z", "com_ground_x_before", "com_ground_y_before",
    "com_ground_x", "com_ground_y", "margin_before", "margin_after",
    "pitch_stage", "roll_stage", "corrected", "stage", "feasible", "held", "held_from",
    "swing_clearance_m", *(f"delta_{nm}" for nm in LEG_JOINTS), "changed",
)  # fmt: skip


def empty_outputs(
    angles_df: pd.DataFrame, passthrough: list[str], columns: tuple[str, ...] = REPORT_COLUMNS
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Return ``(balanced_df, report_df)`` of an empty input.

    ``balanced_df`` has the passthrough and joint columns, ``report_df`` the report
    ``columns``; neither has rows.
    """
    balanced = pd.concat(
        [
            angles_df[passthrough],
            pd.DataFrame(columns=list(NAO_JOINTS), index=angles_df.index, dtype=np.float64),
        ],
        axis=1,
    )
    report = pd.DataFrame({c: pd.Series(dtype=object) for c in columns}, index=angles_df.index)
    return balanced, report
