"""Build the motion library: best balanced exemplar per motion, exported (paper §4, last step).

``build_library`` wires the pure pieces together: typicality by DTW to the class medoid
(:mod:`pipeline.library.dtw`), ABTN balancing of every competing candidate and its
stability figures, the scoring rule (:mod:`pipeline.library.select`), fidelity
(:mod:`pipeline.library.fidelity`) and the exports (:mod:`pipeline.library.exports`); it
writes ``models/motion_library/`` as docs/CONTRACTS.md specifies. The balance and
similarity stages are imported only when no callable is passed, so this module imports
without them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.atomic import write_json_atomic, write_text_atomic
from pipeline.config import LibrarySettings, Settings
from pipeline.errors import DataContractError, PipelineError
from pipeline.joints import FEATURE_SETS, NAO_JOINTS
from pipeline.layout import CANDIDATES_FILE, LIBRARY_FILE  # re-exported (the catalogue names them)
from pipeline.library.dtw import pairwise_dtw, typicality_from_distances
from pipeline.library.exports import export_entry, library_trajectory, motion_slug
from pipeline.library.fidelity import SimilarityFn, imitation_fidelity
from pipeline.library.select import (
    candidate_pools,
    exemplars_after_gate,
    exemplars_from_scores,
    gate_candidates,
    score_candidates,
    selection_rule_text,
    selection_weights,
)

#: ``balance_fn(angles_df) -> (balanced_df, report_df)`` (pipeline.robot.balance_trajectory
#: with its settings bound).
BalanceFn = Callable[[pd.DataFrame], tuple[pd.DataFrame, pd.DataFrame]]

#: ``trajectory_fn(balanced_one_recording_df) -> (traj_df, info)``: the exported trajectory
#: (``pipeline.library.retime.playable_trajectory`` with its settings bound; ``info`` is a
#: RetimeInfo or None).
TrajectoryFn = Callable[[pd.DataFrame], tuple[pd.DataFrame, Any]]
#: ``physics_fn(traj_df) -> verdict``: ``pipeline.physics.check_trajectory`` with its
#: settings bound (an object with ``passed``, ``reason`` and ``summary()``, or a mapping
#: with ``physics_passed`` / ``physics_reason``).
PhysicsFn = Callable[[pd.DataFrame], Any]

LIBRARY_FORMAT_VERSION = "1.1"

#: The stability figures of a library entry (docs/CONTRACTS.md).
STABILITY_KEYS: tuple[str, ...] = (
    "min_margin_before_m",
    "min_margin_after_m",
    "fraction_inside_before",
    "fraction_inside_after",
    "n_infeasible",
)

#: Column order of candidates.csv (then any other input columns).
CANDIDATE_COLUMNS: tuple[str, ...] = (
    "motion", "recording_id", "subject", "correct", "confidence", "eligible", "pool",
    "rank", "selected", "score_total", "score_confidence", "score_typicality",
    "score_stability", "typicality", "dtw_to_medoid_rad", "is_medoid", "n_frames",
    "duration_s", "min_margin_before_m", "min_margin_after_m", "fraction_inside_before",
    "fraction_inside_after", "n_infeasible",
)  # fmt: skip


def stability_figures(report: pd.DataFrame) -> dict[str, float | int]:
    """Stability figures of one balanced trajectory from its per-frame ABTN report.

    Parameters
    ----------
    report : DataFrame, one row per frame
        ``margin_before_m`` / ``margin_after_m`` (or ``margin_before`` / ``margin_after``):
        signed distance of the CoM ground projection inside the support polygon, metres,
        positive inside; optional bool ``feasible`` (ABTN found a balanced posture).

    Returns
    -------
    dict
        ``min_margin_before_m``, ``min_margin_after_m`` (metres, NaN-ignoring minima),
        ``fraction_inside_before``, ``fraction_inside_after`` (share of frames with a margin
        ≥ 0; NaN counts as outside) and ``n_infeasible`` (frames not feasible; without a
        ``feasible`` column, frames whose margin after is < 0 or NaN).
    """
    from pipeline.robot.summary import stability_summary  # the one stability summary

    for stem in ("margin_before", "margin_after"):
        if stem not in report.columns and f"{stem}_m" not in report.columns:
            raise DataContractError(
                f"balance report lacks a {stem!r} column (has {list(report.columns)})"
            )
    summary = stability_summary(report).as_dict()
    return {k: summary[k] for k in STABILITY_KEYS}


def default_balance_fn(settings: Settings) -> BalanceFn:
    """``pipeline.robot.balance_trajectory`` bound to ``settings.balance`` (imported lazily)."""
    from pipeline.robot import balance_trajectory

    return lambda angles: balance_trajectory(angles, settings.balance)


def default_trajectory_fn(settings: Settings) -> TrajectoryFn:
    """Return the retimed, StandInit-first export trajectory (``pipeline.library.retime``).

    Falls back to the balanced frames at their own timing (:func:`library_trajectory`)
    while the retiming stage is not importable.
    """
    try:
        from pipeline.library.retime import playable_trajectory
    except ImportError:
        return lambda bal: (library_trajectory(bal), None)
    return lambda bal: playable_trajectory(bal, settings)


def default_physics_fn(settings: Settings) -> PhysicsFn:
    """``pipeline.physics.check_trajectory`` bound to ``settings`` (imported lazily)."""
    from pipeline.physics import check_trajectory

    return lambda traj: check_trajectory(traj, settings)


def verdict_row(verdict: Any) -> dict[str, Any]:
    """Candidate-table columns of a physics verdict (``physics_passed``, ``physics_reason``, ...)."""
    if isinstance(verdict, Mapping):
        row = dict(verdict)
    elif hasattr(verdict, "summary"):
        row = dict(verdict.summary())
    else:
        row = {"physics_passed": bool(verdict.passed), "physics_reason": str(verdict.reason)}
    row["physics_passed"] = bool(row["physics_passed"])
    row["physics_reason"] = str(row.get("physics_reason", ""))
    return row


def _info_dict(info: Any) -> dict[str, Any] | None:
    """Convert a RetimeInfo (dataclass, NamedTuple or mapping) to a plain dict, or None."""
    import dataclasses

    if info is None:
        return None
    if dataclasses.is_dataclass(info):
        return dataclasses.asdict(info)
    if hasattr(info, "_asdict"):
        return dict(info._asdict())
    return dict(info) if isinstance(info, Mapping) else {"value": str(info)}


def default_similarity_fn() -> SimilarityFn:
    """``pipeline.preprocess.similarity.imitation_scores`` (imported lazily)."""
    try:
        from pipeline.preprocess.similarity import imitation_scores
    except ImportError as exc:
        raise PipelineError(
            f"the similarity metrics (pipeline.preprocess.similarity) are not available: {exc}; "
            "pass similarity_fn= or leave positions_by_recording out"
        ) from None
    return imitation_scores


def dtw_joints(settings: LibrarySettings) -> tuple[str, ...]:
    """Joints compared by the typicality DTW (``dtw_feature_set``; "all" = NAO_JOINTS)."""
    return (
        NAO_JOINTS if settings.dtw_feature_set == "all" else FEATURE_SETS[settings.dtw_feature_set]
    )


def class_typicality(
    trajectories: Mapping[str, pd.DataFrame], joints: tuple[str, ...], band: float
) -> pd.DataFrame:
    """DTW typicality of one class's candidates.

    Parameters
    ----------
    trajectories : mapping recording_id → DataFrame
        The class's candidates (raw mapped angles, radians, any lengths).
    joints : tuple of str
        Columns compared.
    band : float
        Sakoe-Chiba radius in normalised time.

    Returns
    -------
    DataFrame
        Indexed by recording id (sorted): ``typicality`` (0, 1], ``dtw_to_medoid_rad``,
        ``is_medoid``.
    """
    rids = sorted(trajectories)
    for rid in rids:
        missing = [j for j in joints if j not in trajectories[rid].columns]
        if missing:
            raise DataContractError(f"recording {rid}: angles lack {missing}")
        if not np.isfinite(trajectories[rid][list(joints)].to_numpy(dtype=np.float64)).all():
            raise DataContractError(f"recording {rid}: angles hold NaN or infinite values")
    dist = pairwise_dtw([trajectories[r][list(joints)].to_numpy() for r in rids], band=band)
    medoid, d, typ = typicality_from_distances(dist)
    return pd.DataFrame(
        {"typicality": typ, "dtw_to_medoid_rad": d, "is_medoid": np.arange(len(rids)) == medoid},
        index=pd.Index(rids, name="recording_id"),
    )


def _json_value(x: Any) -> Any:
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _json_entry(entry: dict[str, Any]) -> dict[str, Any]:
    """Plain-JSON copy of an entry: numpy scalars → Python, NaN / inf → null."""
    return {
        k: {kk: _json_value(vv) for kk, vv in v.items()} if isinstance(v, dict) else _json_value(v)
        for k, v in entry.items()
    }


def _lookup(mapping: Mapping[Any, Any] | None, rid: str) -> Any:
    if mapping is None:
        return None
    if rid in mapping:
        return mapping[rid]
    by_str = {str(k): v for k, v in mapping.items()}
    return by_str.get(rid)


def _unique_slugs(motions: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    used: set[str] = set()
    for motion in motions:
        base = slug = motion_slug(motion)
        k = 2
        while slug.lower() in used:
            slug, k = f"{base}_{k}", k + 1
        used.add(slug.lower())
        out[motion] = slug
    return out


def build_library(
    angles_by_recording: Mapping[str, pd.DataFrame],
    candidates_df: pd.DataFrame,
    out_dir: str | Path,
    *,
    dataset: str,
    synthetic: bool,
    balance_fn: BalanceFn | None = None,
    similarity_fn: SimilarityFn | None = None,
    positions_by_recording: Mapping[str, np.ndarray] | None = None,
    settings: Settings | None = None,
    balanced_by_recording: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]] | None = None,
    trajectory_fn: TrajectoryFn | None = None,
    physics_fn: PhysicsFn | None = None,
) -> dict[str, Any]:
    """Select, balance, physics-check and export the best exemplar of every motion.

    Parameters
    ----------
    angles_by_recording : mapping recording_id → DataFrame
        Raw mapped (unbalanced) angles of each candidate: ``time_s`` + the 24 NAO joints, rad.
    candidates_df : DataFrame
        One row per candidate: ``recording_id``, ``motion``, ``confidence`` (recogniser
        probability of the true class); optional ``correct`` (only these compete unless a
        motion has none), ``subject``, ``typicality`` (else DTW to the class medoid).
    out_dir : str or Path
        The library folder (``models/motion_library/<dataset>``).
    dataset, synthetic : str, bool
        Recorded in library.json.
    balance_fn, trajectory_fn, physics_fn : callable, optional
        :data:`BalanceFn`, :data:`TrajectoryFn`, :data:`PhysicsFn` (default: ``default_*_fn``;
        physics with ``physics.gate_library``). Each motion exports its best-ranked candidate
        that passes the physics check, else it is listed under ``unavailable``.
    similarity_fn, positions_by_recording : optional
        ``similarity_fn(positions, angles_df) -> scores`` (``wbf`` / ``llf``; default
        :func:`default_similarity_fn`) and the skeletons (n, 25, 3) it needs (else null).
    settings : Settings, optional
        ``library``, ``balance``, ``retime`` and ``physics`` sections (default Settings()).
    balanced_by_recording : mapping recording_id → (balanced_df, report_df), optional
        Precomputed balance results; ``balance_fn`` runs for the other candidates only.

    Returns
    -------
    dict
        The library.json content (also written to ``out_dir/library.json``).

    Raises
    ------
    DataContractError, PipelineError
        Bad candidates or trajectories; a needed balance / similarity stage not importable.
    """
    settings = settings if settings is not None else Settings()
    scored, chosen, unavailable, exports, figures = _ranked(
        angles_by_recording, candidates_df, balance_fn, balanced_by_recording, trajectory_fn,
        physics_fn, settings,
    )  # fmt: skip
    out, lib = Path(out_dir), settings.library
    entries = _export_chosen(chosen, exports, figures, out, dataset, lib.lead_in_s,
                             positions_by_recording, similarity_fn)  # fmt: skip
    return _write_library(out, scored, entries, unavailable, dataset, synthetic, lib)


def _ranked(
    angles_by_recording: Mapping[str, pd.DataFrame],
    candidates_df: pd.DataFrame,
    balance_fn: BalanceFn | None,
    balanced_by_recording: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]] | None,
    trajectory_fn: TrajectoryFn | None,
    physics_fn: PhysicsFn | None,
    settings: Settings,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, _Exports, dict[str, dict[str, Any]]]:
    """Typicality, balance, scores and the (physics-gated) choice of :func:`build_library`.

    Returns the scored candidates, the chosen row per motion, the motions left
    unavailable, the exported trajectories and each candidate's stability figures.
    """
    lib = settings.library
    cands, raw = _competing(angles_by_recording, candidates_df)
    cands = _with_typicality(cands, raw, lib)
    balanced, figures = _balance_all(raw, balance_fn, balanced_by_recording, settings)
    scored = _scored(cands, figures, lib)
    exports = _Exports(raw, balanced, trajectory_fn or default_trajectory_fn(settings))
    scored, chosen, unavailable = _choose(scored, exports, physics_fn, settings)
    return scored, chosen, unavailable, exports, figures


def _export_chosen(
    chosen: pd.DataFrame,
    exports: _Exports,
    figures: Mapping[str, dict[str, Any]],
    out: Path,
    dataset: str,
    lead_in_s: float,
    positions_by_recording: Mapping[str, np.ndarray] | None,
    similarity_fn: SimilarityFn | None,
) -> list[dict[str, Any]]:
    """Export every chosen candidate (one folder per motion, unique slugs); their library.json entries.

    Without ``similarity_fn``, positions are scored by :func:`default_similarity_fn`.
    """
    if positions_by_recording is not None and similarity_fn is None:
        similarity_fn = default_similarity_fn()
    slugs = _unique_slugs(chosen["motion"].tolist())
    return [
        _export_row(row, exports, figures, out, slugs[row["motion"]], dataset, lead_in_s,
                    _lookup(positions_by_recording, row["recording_id"]), similarity_fn)
        for _, row in chosen.iterrows()
    ]  # fmt: skip


def _scored(
    cands: pd.DataFrame, figures: Mapping[str, dict[str, Any]], lib: LibrarySettings
) -> pd.DataFrame:
    """Score the candidates (:func:`score_candidates`) with their stability figures added."""
    fig_df = pd.DataFrame.from_dict(figures, orient="index")
    for col in (*STABILITY_KEYS, "n_frames", "duration_s"):
        cands[col] = cands["recording_id"].map(fig_df[col]) if len(fig_df) else np.nan
    for col in ("n_frames", "n_infeasible"):
        cands[col] = cands[col].astype("Int64")
    return score_candidates(
        cands.drop(columns=["eligible_"]), lib, stability_scale_m=lib.stability_scale_m
    )


def _write_library(
    out: Path, scored: pd.DataFrame, entries: list[dict[str, Any]], unavailable: pd.DataFrame,
    dataset: str, synthetic: bool, lib: LibrarySettings,
) -> dict[str, Any]:  # fmt: skip
    """Write the candidates table and library.json to ``out``; return the library.json content."""
    ordered = [c for c in CANDIDATE_COLUMNS if c in scored.columns]
    table = scored[ordered + [c for c in scored.columns if c not in ordered]]
    write_text_atomic(out / CANDIDATES_FILE, table.to_csv(index=False))
    library = {
        "version": LIBRARY_FORMAT_VERSION,
        "dataset": dataset,
        "synthetic": bool(synthetic),
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "selection": {"weights": selection_weights(lib), "rule": selection_rule_text(lib)},
        "entries": [_json_entry(e) for e in entries],
        "unavailable": [
            {"motion": str(r["motion"]), "reason": str(r["reason"])}
            for _, r in unavailable.iterrows()
        ],
    }
    write_json_atomic(out / LIBRARY_FILE, library, allow_nan=False)
    return library


def _competing(
    angles_by_recording: Mapping[str, pd.DataFrame], candidates_df: pd.DataFrame
) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Return the candidate table (string ids, ``eligible_``) and the competing candidates' angles."""
    missing = [
        c for c in ("recording_id", "motion", "confidence") if c not in candidates_df.columns
    ]
    if missing:
        raise DataContractError(f"candidates table lacks column(s) {missing}")
    cands = candidates_df.copy().reset_index(drop=True)
    cands["recording_id"] = cands["recording_id"].astype(str)
    cands["motion"] = cands["motion"].astype(str)
    eligible, _pool = candidate_pools(cands)
    cands["eligible_"] = eligible.to_numpy()
    raw: dict[str, pd.DataFrame] = {}
    for rid in cands.loc[cands["eligible_"], "recording_id"]:
        angles = _lookup(angles_by_recording, rid)
        if angles is None:
            raise DataContractError(f"candidate {rid} has no angles in angles_by_recording")
        raw[rid] = angles.reset_index(drop=True)
    return cands, raw


def _with_typicality(
    cands: pd.DataFrame, raw: Mapping[str, pd.DataFrame], lib: LibrarySettings
) -> pd.DataFrame:
    """Typicality: DTW to the class medoid among the motion's competing candidates."""
    joints = dtw_joints(lib)
    typ_rows = [
        class_typicality({r: raw[r] for r in group["recording_id"]}, joints, lib.dtw_band)
        for _motion, group in cands[cands["eligible_"]].groupby("motion", sort=True)
    ]
    typ = (
        pd.concat(typ_rows)
        if typ_rows
        else pd.DataFrame(columns=["typicality", "dtw_to_medoid_rad", "is_medoid"])
    )
    given = (
        cands["typicality"]
        if "typicality" in cands.columns
        else pd.Series(np.nan, index=cands.index)
    )
    computed = cands["recording_id"].map(typ["typicality"])
    cands["typicality"] = given.where(given.notna(), computed)
    cands["dtw_to_medoid_rad"] = cands["recording_id"].map(typ["dtw_to_medoid_rad"])
    cands["is_medoid"] = cands["recording_id"].map(typ["is_medoid"]).fillna(False).astype(bool)
    return cands


def _balance_all(
    raw: Mapping[str, pd.DataFrame],
    balance_fn: BalanceFn | None,
    balanced_by_recording: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]] | None,
    settings: Settings,
) -> tuple[dict[str, pd.DataFrame], dict[str, dict[str, Any]]]:
    """Balance every competing candidate (re-using precomputed results); stability figures."""
    balance = balance_fn
    balanced: dict[str, pd.DataFrame] = {}
    figures: dict[str, dict[str, Any]] = {}
    for rid, angles in raw.items():
        pre = _lookup(balanced_by_recording, rid)
        if pre is None:
            if balance is None:
                balance = default_balance_fn(settings)
            pre = balance(angles)
        bal_df, report = pre
        if len(bal_df) != len(angles):
            raise DataContractError(
                f"candidate {rid}: balanced trajectory has {len(bal_df)} frames, raw {len(angles)}"
            )
        balanced[rid] = bal_df.reset_index(drop=True)
        t = angles["time_s"].to_numpy(dtype=np.float64) if "time_s" in angles.columns else None
        figures[rid] = {
            **stability_figures(report),
            "n_frames": len(angles),
            "duration_s": float(t[-1] - t[0]) if t is not None and t.size else float("nan"),
            "n_flight_frames": int(report["flight"].astype(bool).sum()) if "flight" in report else 0,
        }
    return balanced, figures


def _choose(
    scored: pd.DataFrame, exports: _Exports, physics_fn: PhysicsFn | None, settings: Settings
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(scored table, chosen rows, unavailable motions): physics-gated unless switched off."""
    if physics_fn is None and not settings.physics.gate_library:
        return scored, exemplars_from_scores(scored), pd.DataFrame(columns=["motion", "reason"])
    check = physics_fn or default_physics_fn(settings)
    gated = gate_candidates(
        scored,
        lambda rid: verdict_row(check(exports.trajectory(rid))),
        settings.physics.max_checks_per_motion,
    )
    chosen, unavailable = exemplars_after_gate(gated)
    return gated, chosen, unavailable


class _Exports:
    """The exported trajectory of each candidate, built once (retiming is not free)."""

    def __init__(self, raw: Mapping[str, pd.DataFrame], balanced: Mapping[str, pd.DataFrame],
                 trajectory_fn: TrajectoryFn) -> None:  # fmt: skip
        self._raw, self._balanced, self._fn = raw, balanced, trajectory_fn
        self._cache: dict[str, tuple[pd.DataFrame, Any]] = {}

    def balanced(self, rid: str) -> pd.DataFrame:
        bal, raw = self._balanced[rid], self._raw[rid]
        if "time_s" not in bal.columns and "time_s" in raw.columns:
            bal = bal.assign(time_s=raw["time_s"].to_numpy())
        return bal

    def get(self, rid: str) -> tuple[pd.DataFrame, Any]:
        if rid not in self._cache:
            self._cache[rid] = self._fn(self.balanced(rid))
        return self._cache[rid]

    def trajectory(self, rid: str) -> pd.DataFrame:
        return self.get(rid)[0]


def _export_row(row: pd.Series, exports: _Exports, figures: Mapping[str, Any], out: Path,
                slug: str, dataset: str, lead_in_s: float, positions: Any,
                similarity_fn: SimilarityFn | None) -> dict[str, Any]:  # fmt: skip
    """Export one chosen candidate and describe it as a library.json entry."""
    rid, motion = row["recording_id"], row["motion"]
    traj, info = exports.get(rid)
    traj = library_trajectory(traj)
    # Fidelity of the balance itself: raw mapped vs balanced angles (before the one-motor tie).
    fidelity = imitation_fidelity(
        positions, exports._raw[rid], exports.balanced(rid), similarity_fn
    )
    files = export_entry(
        traj, out, slug, lead_in_s=lead_in_s,
        metadata={"motion": motion, "recording_id": rid, "dataset": dataset},
    )  # fmt: skip
    subject = row["subject"] if "subject" in row.index else None
    physics = {k: row[k] for k in row.index if str(k).startswith("physics_")}
    return {
        "motion": motion,
        "recording_id": rid,
        "subject": None if subject is None or pd.isna(subject) else str(subject),
        "n_frames": int(len(traj)),
        "duration_s": float(traj["time_s"].iloc[-1] - traj["time_s"].iloc[0]),
        "score": {
            "total": row["score_total"],
            "confidence": row["score_confidence"],
            "typicality": row["score_typicality"],
            "stability": row["score_stability"],
        },
        "reason": row["reason"] + _flight_note(figures[rid].get("n_flight_frames", 0)),
        "flight_frames": int(figures[rid].get("n_flight_frames", 0)),
        "stability": {k: figures[rid][k] for k in STABILITY_KEYS},
        "physics": {k: (None if v is pd.NA else v) for k, v in physics.items()} or None,
        "timing": _info_dict(info),
        "fidelity": fidelity,
        "files": files,
    }


def _flight_note(n_flight: int) -> str:
    """Return the library's note on a jump in the source recording ("" when there is none)."""
    if not n_flight:
        return ""
    return (f"; the person leaves the floor in {n_flight} frames (a jump): NAO cannot jump, "
            "so both feet stay on the floor there")
