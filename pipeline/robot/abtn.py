"""ABTN: the paper's adaptive balancing technique for NAO (§3.2, Algorithms 1 and 2).

:func:`balance_trajectory` turns a NAO joint-angle trajectory into a balanced one,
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

import numpy as np
import pandas as pd

from pipeline.config import BalanceSettings
from pipeline.joints import NAO_JOINTS
from pipeline.robot.angles import LEG_JOINTS, J, clamp_to_limits, joint_matrix, tie_hip_yaw_pitch
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, ankle_roll_limits, robot_model
from pipeline.robot.planar import (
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
    combine_phases,
    debounce_phases,
    foot_lift_heights,
    support_phase_from_feet,
    support_phase_from_hip_roll,
    support_state,
)

#: Pitch-stage codes → names (0 is never used: pitch control always runs).
PITCH_STAGES: tuple[str, ...] = ("none", "ankle", "knee", "hip", "failed")
#: Roll-stage codes → names (0: not in single support).
ROLL_STAGES: tuple[str, ...] = ("none", "ankle_roll", "hip_roll", "failed")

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

    def in_range(a, k, h):
        x = sagittal_com_offset(a, k, h, sag)
        return (settings.realz_min_m < x) & (x < settings.realz_max_m)

    a1 = np.clip(ankle_pitch_for_balance(h0, k0, sag), lo_a, hi_a)
    ok1 = in_range(a1, k0, h0)
    k1 = np.where(ok1, k0, knee_pitch_for_balance(a1, h0, k0, lo_k, hi_k, sag))
    ok2 = ~ok1 & in_range(a1, k1, h0)
    h1 = np.where(ok1 | ok2, h0, hip_pitch_for_balance(a1, k1, h0, lo_h, hi_h, sag))
    ok3 = ~ok1 & ~ok2 & in_range(a1, k1, h1)
    stage = np.select([ok1, ok2, ok3], [1, 2, 3], 4).astype(np.int8)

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

        def in_range(a, h, fr=fr, outward=outward):
            y = outward * frontal_com_offset(a, h, fr)
            return (settings.realy_min_m < y) & (y < settings.realy_max_m)

        ar = np.clip(ankle_roll_for_balance(hr0, fr), lo_a, hi_a)
        ok1 = in_range(ar, hr0)
        hr = np.where(ok1, hr0, hip_roll_for_balance(ar, hr0, lo_h, hi_h, fr))
        ok2 = ~ok1 & in_range(ar, hr)
        stage[m] = np.select([ok1, ok2], [1, 2], 3)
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
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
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
    state : dict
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
            todo = np.flatnonzero(state["margin"] < settings.margin_m)
            if todo.size == 0:
                return q, corrected, state
            qs, ph, Ds = q[todo], phase[todo], D[todo]
            base = state["com_ref"][todo, :2]
            jac = np.empty((todo.size, 2, 2))
            for j in range(2):
                sj = support_state(qs + _FD_STEP * Ds[:, j], ph, model)
                jac[:, :, j] = (sj["com_ref"][:, :2] - base) / _FD_STEP
            err = state["centroid"][todo] - base
            jt = np.swapaxes(jac, 1, 2)
            lhs = jt @ jac + 1e-6 * np.eye(2)
            u = np.linalg.solve(lhs, (jt @ err[:, :, None]))[:, :, 0]
            u = np.clip(u, -_MAX_STEP, _MAX_STEP)
            q_new = enforce_limits(qs + u[:, 0:1] * Ds[:, 0] + u[:, 1:2] * Ds[:, 1], model)
            s_new = support_state(q_new, ph, model)
            better = s_new["margin"] > state["margin"][todo]
            idx = todo[better]
            q[idx] = q_new[better]
            corrected[idx] = True
            for key, val in state.items():
                val[idx] = s_new[key][better]
    return q, corrected, state


# --------------------------------------------------------------------------- driver


def _hold_sources(feasible: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """For each frame, the row to copy: itself if feasible, else the last feasible row of
    its group (the first one after it if none before); −1 where the group has none."""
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


def _balance_matrix(
    q_in: np.ndarray, model: RobotModel, s: BalanceSettings, groups: np.ndarray
) -> dict[str, np.ndarray]:
    """Steps 1-5 of the module docstring on an angle matrix (no holding)."""
    q0 = enforce_limits(q_in, model)
    soles0 = sole_transforms_matrix(q0, model)
    ph_hip = support_phase_from_hip_roll(q0, np.radians(s.roll_threshold_deg))
    ph_feet = support_phase_from_feet(soles0, s.lift_threshold_m)
    phase = debounce_phases(
        combine_phases(ph_hip, ph_feet, s.support_rule), ph_feet, groups, s.min_phase_frames
    )
    before = support_state(q0, phase, model)

    q = q0.copy()
    # deepest successful stage over the passes; "failed" if the last pass failed
    pitch_best = np.zeros(len(q), dtype=np.int8)
    roll_best = np.zeros(len(q), dtype=np.int8)
    for it in range(s.iterations):
        com = before["com"] if it == 0 else com_matrix(q, model)
        q, ps = pitch_control(q, com, phase, model, s)
        q, rs = roll_control(q, com, phase, model, s)
        q = enforce_limits(q, model)
        pitch_best = np.maximum(pitch_best, np.where(ps == 4, 0, ps))
        roll_best = np.maximum(roll_best, np.where(rs == 3, 0, rs))
    pitch_stage = np.where(ps == 4, 4, pitch_best).astype(np.int8)
    roll_stage = np.where(rs == 3, 3, roll_best).astype(np.int8)
    q, corrected, after = correct_com(q, phase, model, s)
    return {
        "q0": q0, "q": q, "phase": phase, "ph_hip": ph_hip, "ph_feet": ph_feet,
        "before": before, "after": after, "pitch_stage": pitch_stage,
        "roll_stage": roll_stage, "corrected": corrected,
    }  # fmt: skip


def balance_trajectory(
    angles_df: pd.DataFrame,
    settings: BalanceSettings | None = None,
    model: RobotModel | None = None,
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

    Returns
    -------
    balanced_df : DataFrame
        Same index; the passthrough columns, then all 24 ``NAO_JOINTS`` (float64 radians,
        ankles included, inside every limit, RHipYawPitch = LHipYawPitch).
    report_df : DataFrame
        Same index, one row per frame:

        * ``support`` ("double" | "left" | "right"; "left" = standing on the left foot),
          ``support_hip_roll`` (the paper's rule alone), ``support_feet`` (foot heights),
          ``balance_leg_rad`` (the paper's ``LHR − (−RHR)`` of the input);
        * ``com_x, com_y, com_z``: CoM of the output pose, torso frame, metres;
          ``com_ground_x, com_ground_y`` and ``*_before``: its ground projection in the
          reference sole frame (stance sole; left sole in double support), after / before;
        * ``margin_before``, ``margin_after``: signed distance to the support polygon's
          edge, metres, positive inside (before: input pose, after: output pose);
        * ``pitch_stage`` (ankle | knee | hip | failed), ``roll_stage`` (none | ankle_roll |
          hip_roll | failed), ``corrected`` (the FK correction changed the frame),
          ``stage``: the step that balanced the frame — ``correction`` if corrected, else
          ``roll`` in single support when the roll stage met its range, else the pitch
          stage that met RealZ, else ``none`` (no stage met its criterion; held frames
          are ``none`` too);
        * ``feasible`` (margin_after ≥ margin_m before holding), ``held`` (the pose is
          another frame's), ``held_from`` (row position of the held pose, −1 when not
          held or when the zero pose was used);
        * ``swing_clearance_m``: in single support, the lowest point of the swing sole
          above the stance sole's plane (negative = it would touch the ground), else NaN;
        * ``delta_<joint>`` for the 12 leg joints (output − input, radians) and ``changed``
          (comma-separated leg joints with a change above 1e-6 rad).

    Raises
    ------
    DataContractError
        Joint columns that are not numeric or hold NaN / infinite values.
    """
    s = settings or BalanceSettings()
    model = model or robot_model(s.robot_version)
    q_in = joint_matrix(angles_df)
    if "LHipYawPitch" not in angles_df.columns and "RHipYawPitch" in angles_df.columns:
        q_in[:, J["LHipYawPitch"]] = q_in[:, J["RHipYawPitch"]]
    n = len(q_in)
    passthrough = [c for c in angles_df.columns if c not in NAO_JOINTS]
    if n == 0:
        return _empty_outputs(angles_df, passthrough)
    groups = (
        pd.factorize(angles_df["recording_id"])[0]
        if "recording_id" in angles_df.columns
        else np.zeros(n, dtype=np.int64)
    )
    res = _balance_matrix(q_in, model, s, groups)
    q, after, before, phase = res["q"], res["after"], res["before"], res["phase"]
    margin_after = after["margin"].copy()
    feasible = margin_after >= s.margin_m

    # hold the last balanced pose where infeasible
    held = ~feasible
    held_from = np.full(n, -1, dtype=np.int64)
    out_phase = phase.copy()
    com_out, ground_out = after["com"].copy(), after["com_ref"][:, :2].copy()
    soles_out = after["soles"].copy()
    if held.any():
        src = _hold_sources(feasible, groups)
        take = held & (src >= 0)
        idx = np.flatnonzero(take)
        q[idx] = q[src[idx]]
        held_from[idx] = src[idx]
        for arr in (margin_after, out_phase, com_out, ground_out, soles_out):
            arr[idx] = arr[src[idx]]
        none = np.flatnonzero(held & (src < 0))
        if none.size:
            zero = _balance_matrix(np.zeros((1, len(NAO_JOINTS))), model, s, np.zeros(1))
            q[none] = zero["q"][0]
            margin_after[none] = zero["after"]["margin"][0]
            out_phase[none] = zero["phase"][0]
            com_out[none] = zero["after"]["com"][0]
            ground_out[none] = zero["after"]["com_ref"][0, :2]
            soles_out[none] = zero["after"]["soles"][0]

    balanced = pd.DataFrame(
        {
            **{c: angles_df[c].array for c in passthrough},
            **{nm: q[:, j] for j, nm in enumerate(NAO_JOINTS)},
        },
        index=angles_df.index,
    )

    lift = foot_lift_heights(soles_out)
    clearance = np.where(
        out_phase == LEFT, lift[:, 1], np.where(out_phase == RIGHT, lift[:, 0], np.nan)
    )

    ps, rs = res["pitch_stage"], res["roll_stage"]
    stage = np.array(PITCH_STAGES, dtype=object)[np.where(ps < 4, ps, 0)]
    stage[(phase != DOUBLE) & ((rs == 1) | (rs == 2))] = "roll"
    stage[res["corrected"]] = "correction"
    stage[held] = "none"
    leg_idx = [J[nm] for nm in LEG_JOINTS]
    delta = q[:, leg_idx] - q_in[:, leg_idx]
    names = np.array(PHASE_NAMES, dtype=object)
    report = pd.DataFrame(
        {
            "support": names[phase],
            "support_hip_roll": names[res["ph_hip"]],
            "support_feet": names[res["ph_feet"]],
            "balance_leg_rad": q_in[:, J["LHipRoll"]] + q_in[:, J["RHipRoll"]],
            "com_x": com_out[:, 0], "com_y": com_out[:, 1], "com_z": com_out[:, 2],
            "com_ground_x_before": before["com_ref"][:, 0],
            "com_ground_y_before": before["com_ref"][:, 1],
            "com_ground_x": ground_out[:, 0], "com_ground_y": ground_out[:, 1],
            "margin_before": before["margin"],
            "margin_after": margin_after,
            "pitch_stage": np.array(PITCH_STAGES, dtype=object)[ps],
            "roll_stage": np.array(ROLL_STAGES, dtype=object)[rs],
            "corrected": res["corrected"] & ~held,
            "stage": stage,
            "feasible": feasible,
            "held": held,
            "held_from": held_from,
            "swing_clearance_m": clearance,
            **{f"delta_{nm}": delta[:, i] for i, nm in enumerate(LEG_JOINTS)},
            "changed": _changed_strings(delta, LEG_JOINTS),
        },
        index=angles_df.index,
    )  # fmt: skip
    return balanced, report


#: Columns of ``report_df`` in order (see :func:`balance_trajectory`).
REPORT_COLUMNS: tuple[str, ...] = (
    "support", "support_hip_roll", "support_feet", "balance_leg_rad",
    "com_x", "com_y", "com_z", "com_ground_x_before", "com_ground_y_before",
    "com_ground_x", "com_ground_y", "margin_before", "margin_after",
    "pitch_stage", "roll_stage", "corrected", "stage", "feasible", "held", "held_from",
    "swing_clearance_m", *(f"delta_{nm}" for nm in LEG_JOINTS), "changed",
)  # fmt: skip


def _empty_outputs(
    angles_df: pd.DataFrame, passthrough: list[str]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    balanced = pd.concat(
        [
            angles_df[passthrough],
            pd.DataFrame(columns=list(NAO_JOINTS), index=angles_df.index, dtype=np.float64),
        ],
        axis=1,
    )
    report = pd.DataFrame(
        {c: pd.Series(dtype=object) for c in REPORT_COLUMNS}, index=angles_df.index
    )
    return balanced, report


def stability_summary(report_df: pd.DataFrame) -> dict[str, float | int]:
    """Stability figures of one ABTN report (for the library and report stages).

    Parameters
    ----------
    report_df : DataFrame
        The ``report_df`` of :func:`balance_trajectory`.

    Returns
    -------
    dict
        ``n_frames``; ``min_margin_before_m``, ``min_margin_after_m`` (metres, NaN when
        empty); ``fraction_inside_before``, ``fraction_inside_after`` (margin ≥ 0);
        ``n_infeasible`` (frames flagged infeasible, i.e. held); ``fraction_single_support``;
        ``n_corrected`` (frames the FK correction changed).
    """
    n = len(report_df)
    mb = report_df["margin_before"].to_numpy(dtype=np.float64)
    ma = report_df["margin_after"].to_numpy(dtype=np.float64)
    return {
        "n_frames": int(n),
        "min_margin_before_m": float(mb.min()) if n else float("nan"),
        "min_margin_after_m": float(ma.min()) if n else float("nan"),
        "fraction_inside_before": float(np.mean(mb >= 0)) if n else float("nan"),
        "fraction_inside_after": float(np.mean(ma >= 0)) if n else float("nan"),
        "n_infeasible": int((~report_df["feasible"].astype(bool)).sum()),
        "fraction_single_support": float(np.mean(report_df["support"] != "double"))
        if n
        else float("nan"),
        "n_corrected": int(report_df["corrected"].astype(bool).sum()),
    }
