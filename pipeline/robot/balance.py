"""One entry point for NAO balance: the planned CoM trajectory (default) or the paper's ABTN.

:func:`balance_trajectory` (contract C2) dispatches on ``settings.method``:

* ``"planned"`` (:mod:`pipeline.robot.planned`): a CoM ground-projection plan from the
  support phase, minimum-jerk weight transfers, tracked by whole-body leg IK with both
  feet kept in the nominal stance in double support;
* ``"abtn"`` (:mod:`pipeline.robot.abtn`): the paper's Algorithms 1-2 per frame.

Both get the same support phase (``support_rule``: ``"contacts"`` = the human's
``contact_left`` / ``contact_right`` columns, flight counted as double support; without
those columns the foot-height rule; or ``"hip_roll"`` / ``"feet"`` / ``"both"``), and
both are judged the same way (:mod:`pipeline.robot.zmp`): the static CoM and the
cart-table ZMP against the **true** support polygon — the human's contacts for the input
and the ABTN output, the plan for the planned output (its feet are where the plan puts
them).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from pipeline.config import BalanceSettings
from pipeline.errors import ConfigError
from pipeline.joints import NAO_JOINTS
from pipeline.options import BalanceMethod, SupportRule, options_of
from pipeline.robot.abtn import (
    abtn_balance,
    empty_outputs,
    enforce_limits,
    input_matrix,
    recording_groups,
)
from pipeline.robot.angles import LEG_JOINTS, J
from pipeline.robot.com_plan import nominal_stance, phases_from_contacts
from pipeline.robot.kinematics import sole_transforms_matrix
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.planned import PlannedOptions, plan_balance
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
)
from pipeline.robot.zmp import StabilityTrack, stability_track

#: The balance methods (``balance.method``) and support rules (``balance.support_rule``):
#: the Literal aliases of pipeline.options, defined once.
BALANCE_METHODS: tuple[str, ...] = options_of(BalanceMethod)
SUPPORT_RULES: tuple[str, ...] = options_of(SupportRule)
#: Contact columns of the angle store (contract C1).
CONTACT_COLUMNS: tuple[str, str] = ("contact_left", "contact_right")

#: Columns every ``report_df`` has, whatever the method (docs/BALANCE.md).
REPORT_CORE_COLUMNS: tuple[str, ...] = (
    "support", "support_input", "flight",
    "com_ground_x_before", "com_ground_y_before", "com_ground_x", "com_ground_y", "com_z",
    "zmp_x_before", "zmp_y_before", "zmp_x", "zmp_y",
    "margin_before", "margin_after", "zmp_margin_before", "zmp_margin_after",
    "feasible", "held", "swing_clearance_m", *(f"delta_{nm}" for nm in LEG_JOINTS),
)  # fmt: skip


def _setting(s: object, name: str, default: object) -> object:
    return getattr(s, name, default)


def true_support(
    angles_df: pd.DataFrame, q0: np.ndarray, s: BalanceSettings, groups: np.ndarray, model: RobotModel
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Return the support phase the methods use, the flight mask and the contact phase if known.

    Returns
    -------
    phase : ndarray of int8, shape (n,)
        From ``support_rule`` (flight = double support).
    flight : ndarray of bool, shape (n,)
        Neither foot in contact (all False without contact columns).
    contact_phase : ndarray of int8 or None
        The phase from the contact columns (None when absent): the truth the input and
        the ABTN output are judged against.
    """
    rule = _setting(s, "support_rule", "contacts")
    if rule not in SUPPORT_RULES:
        raise ConfigError(f"balance.support_rule must be one of {SUPPORT_RULES}, got {rule!r}")
    has_contacts = all(c in angles_df.columns for c in CONTACT_COLUMNS)
    contact_phase, flight = None, np.zeros(len(q0), dtype=bool)
    if has_contacts:
        contact_phase, flight = phases_from_contacts(
            angles_df["contact_left"].to_numpy(dtype=bool), angles_df["contact_right"].to_numpy(dtype=bool)
        )
    if rule == "contacts" and has_contacts:
        return contact_phase, flight, contact_phase
    if rule == "contacts":
        warnings.warn("no contact_left/contact_right columns: support from foot heights ('feet')",
                      stacklevel=3)
        rule = "feet"
    ph_hip = support_phase_from_hip_roll(q0, np.radians(s.roll_threshold_deg))
    ph_feet = support_phase_from_feet(sole_transforms_matrix(q0, model), s.lift_threshold_m)
    phase = debounce_phases(combine_phases(ph_hip, ph_feet, rule), ph_feet, groups, s.min_phase_frames)
    return phase, flight, contact_phase


def frame_times(angles_df: pd.DataFrame) -> np.ndarray:
    """Return the frame times ``time_s`` as float64 seconds (``frame / 30`` when absent).

    Parameters
    ----------
    angles_df : DataFrame
        Angle frames, n rows, optionally with ``time_s`` (s) or ``frame`` columns.

    Returns
    -------
    ndarray of float64, shape (n,)
        Time of each frame in seconds (30 fps assumed without ``time_s``).
    """
    if "time_s" in angles_df.columns:
        return angles_df["time_s"].to_numpy(dtype=np.float64)
    if "frame" in angles_df.columns:
        return angles_df["frame"].to_numpy(dtype=np.float64) / 30.0
    return np.arange(len(angles_df), dtype=np.float64) / 30.0


def _clearance(track: StabilityTrack, phase: np.ndarray) -> np.ndarray:
    lift = foot_lift_heights(track.soles)
    return np.where(phase == LEFT, lift[:, 1], np.where(phase == RIGHT, lift[:, 0], np.nan))


def core_report(
    q_in: np.ndarray, q_out: np.ndarray, before: StabilityTrack, after: StabilityTrack,
    phase_out: np.ndarray, phase_in: np.ndarray, flight: np.ndarray, feasible: np.ndarray,
    held: np.ndarray, index: pd.Index,
) -> pd.DataFrame:
    """Build the :data:`REPORT_CORE_COLUMNS` of a balanced trajectory (world frame, metres)."""
    names = np.array(PHASE_NAMES, dtype=object)
    leg = [J[nm] for nm in LEG_JOINTS]
    delta = q_out[:, leg] - q_in[:, leg]
    return pd.DataFrame(
        {
            "support": names[phase_out], "support_input": names[phase_in], "flight": flight,
            "com_ground_x_before": before.com_world[:, 0], "com_ground_y_before": before.com_world[:, 1],
            "com_ground_x": after.com_world[:, 0], "com_ground_y": after.com_world[:, 1],
            "com_z": after.com_world[:, 2],
            "zmp_x_before": before.zmp[:, 0], "zmp_y_before": before.zmp[:, 1],
            "zmp_x": after.zmp[:, 0], "zmp_y": after.zmp[:, 1],
            "margin_before": before.margin, "margin_after": after.margin,
            "zmp_margin_before": before.zmp_margin, "zmp_margin_after": after.zmp_margin,
            "feasible": feasible, "held": held, "swing_clearance_m": _clearance(after, phase_out),
            **{f"delta_{nm}": delta[:, i] for i, nm in enumerate(LEG_JOINTS)},
        },
        index=index,
    )  # fmt: skip


def _planned(
    angles_df: pd.DataFrame, q_in: np.ndarray, phase: np.ndarray, flight: np.ndarray,
    contact_phase: np.ndarray | None, t: np.ndarray, groups: np.ndarray, s: BalanceSettings,
    model: RobotModel,
) -> tuple[np.ndarray, pd.DataFrame]:
    """Run the planned method: output angles (n, 24) and its report (core + planned columns)."""
    res = plan_balance(q_in, phase, t, groups, model, PlannedOptions.from_settings(s))
    truth = contact_phase if contact_phase is not None else phase
    q0 = enforce_limits(q_in, model)
    before = stability_track(q0, truth, t, groups, res.stance, model)
    after = stability_track(res.q, res.phase, t, groups, res.stance, model)
    ok = (res.com_error_m < 0.002) & ~(res.feet_error_m > 0.001) & (after.margin >= s.margin_m)
    report = core_report(q_in, res.q, before, after, res.phase, phase, flight, ok,
                         np.zeros(len(q_in), dtype=bool), angles_df.index)
    report["com_target_x"], report["com_target_y"] = res.plan.target[:, 0], res.plan.target[:, 1]
    report["com_error_m"], report["feet_error_m"] = res.com_error_m, res.feet_error_m
    report["envelope_scale"] = res.envelope_scale
    return res.q, report


def _abtn(
    angles_df: pd.DataFrame, q_in: np.ndarray, phase: np.ndarray, flight: np.ndarray,
    contact_phase: np.ndarray | None, t: np.ndarray, groups: np.ndarray, s: BalanceSettings,
    model: RobotModel,
) -> tuple[np.ndarray, pd.DataFrame]:
    """Run ABTN: output angles (n, 24) and its report.

    The report holds the core columns judged against the true support, then ABTN's own
    columns.
    """
    rule = _setting(s, "support_rule", "contacts")
    bal, rep = abtn_balance(angles_df, s, model, phase=phase if rule == "contacts" else None)
    q = bal[list(NAO_JOINTS)].to_numpy(dtype=np.float64)
    truth = contact_phase if contact_phase is not None else phase
    stance = nominal_stance(model)
    before = stability_track(enforce_limits(q_in, model), truth, t, groups, stance, model)
    after = stability_track(q, truth, t, groups, stance, model)
    names = {nm: i for i, nm in enumerate(PHASE_NAMES)}
    abtn_phase = rep["support"].map(names).to_numpy(dtype=np.int8)
    report = core_report(q_in, q, before, after, truth, abtn_phase, flight,
                         rep["feasible"].to_numpy(dtype=bool), rep["held"].to_numpy(dtype=bool),
                         angles_df.index)
    extra = rep.drop(columns=[c for c in rep.columns if c in report.columns or c.startswith("delta_")])
    extra = extra.rename(columns={c: f"abtn_{c}" for c in ("com_x", "com_y", "com_z")})
    extra["abtn_margin_after"] = rep["margin_after"]
    return q, pd.concat([report, extra], axis=1)


def balance_trajectory(
    angles_df: pd.DataFrame,
    settings: BalanceSettings | None = None,
    model: RobotModel | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Balance NAO joint-angle trajectories (contract C2): planned (default) or ABTN.

    Parameters
    ----------
    angles_df : DataFrame
        One row per frame: NAO joint columns (radians; absent joints are 0), optional
        ``contact_left`` / ``contact_right`` (bool), ``time_s`` (s), ``recording_id``;
        every other column is passed through. Rows of one recording contiguous, in time
        order.
    settings : BalanceSettings, optional
        ``method`` ("planned" | "abtn"), ``support_rule`` and the method's settings.
    model : RobotModel, optional

    Returns
    -------
    balanced_df : DataFrame
        Same index: the passthrough columns then all 24 ``NAO_JOINTS`` (float64 rad, inside
        every limit, both HipYawPitch equal). Planned: ``contact_left`` / ``contact_right``
        are the **output's** contacts (the plan: flight and dropped lifts are double
        support), added when the input has none; ABTN passes the input's through.
    report_df : DataFrame
        Same index: :data:`REPORT_CORE_COLUMNS` (support phase of the output, the input
        phase, flight, CoM ground projection and ZMP before / after in the world frame,
        static and ZMP margins against the true support polygon, ``feasible``, ``held``,
        swing clearance, leg deltas) plus the method's own columns (planned:
        ``com_target_x/y``, ``com_error_m``, ``feet_error_m``; ABTN: its stages and
        ``abtn_*`` figures, ``abtn_margin_after`` against its own phase).
    """
    s = settings or BalanceSettings()
    method = _setting(s, "method", "planned")
    if method not in BALANCE_METHODS:
        raise ConfigError(f"balance.method must be one of {BALANCE_METHODS}, got {method!r}")
    model = model or robot_model(s.robot_version)
    q_in = input_matrix(angles_df)
    passthrough = [c for c in angles_df.columns if c not in NAO_JOINTS]
    if len(q_in) == 0:
        return empty_outputs(angles_df, passthrough, REPORT_CORE_COLUMNS)
    groups = recording_groups(angles_df)
    t = frame_times(angles_df)
    phase, flight, contact_phase = true_support(angles_df, enforce_limits(q_in, model), s, groups, model)
    run = _planned if method == "planned" else _abtn
    q, report = run(angles_df, q_in, phase, flight, contact_phase, t, groups, s, model)
    balanced = pd.DataFrame(
        {**{c: angles_df[c].array for c in passthrough},
         **{nm: q[:, j] for j, nm in enumerate(NAO_JOINTS)}},
        index=angles_df.index,
    )  # fmt: skip
    if method == "planned":  # the output's own feet: the plan (flight is double support)
        support = report["support"].to_numpy()
        balanced["contact_left"] = support != "right"
        balanced["contact_right"] = support != "left"
    return balanced, report


__all__ = [
    "BALANCE_METHODS", "CONTACT_COLUMNS", "DOUBLE", "REPORT_CORE_COLUMNS", "SUPPORT_RULES",
    "BalanceMethod", "SupportRule", "balance_trajectory", "core_report", "frame_times", "true_support",
]  # fmt: skip
