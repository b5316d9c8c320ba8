"""Prefect flow: the physics table (raw / ABTN / planned balance, simulated per motion).

For a seeded sample of ``physics.sample_per_motion`` recordings of every motion (0 = all),
each of the three versions (:mod:`pipeline.physics.versions`) is exported the library's
way and played on the MuJoCo NAO at every ``physics.stiffnesses`` value plus the robust
variant. Writes ``reports/physics/physics_recordings.csv`` (one row per recording and
version) and ``reports/physics/physics_summary.csv`` (per dataset, motion and version:
fall rates per stiffness, pass rate, slip, lift); rows of other datasets are kept.
Regenerable on its own: ``run_physics(settings, dataset)``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pandas as pd
from prefect import flow, task

from flows.common import say, task_runner_for
from pipeline import layout
from pipeline.atomic import write_with_atomic
from pipeline.config import Settings


@task(name="physics-motion")
def physics_motion_task(
    processed_dir: str, recording_ids: list[str], settings: Settings, dataset: str, motion: str
) -> list[dict[str, Any]]:
    """Simulate the three versions of one motion's sampled recordings."""
    from pipeline.physics.versions import check_stored_recordings

    return check_stored_recordings(processed_dir, recording_ids, settings, dataset=dataset, motion=motion)


def _merge_write(path: Path, table: pd.DataFrame, dataset: str) -> pd.DataFrame:
    """Replace ``dataset``'s rows of the CSV at ``path`` with ``table``; write atomically."""
    if path.is_file():
        previous = pd.read_csv(path)
        table = pd.concat([previous[previous["dataset"] != dataset], table], ignore_index=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_with_atomic(path, lambda tmp: table.to_csv(tmp, index=False), suffix=".csv")
    return table


@flow(name="physics", log_prints=False, validate_parameters=False)
def physics_flow(
    settings: Settings, dataset: str, processed_dir: str | None = None
) -> dict[str, Any]:
    """Simulate raw / ABTN / planned versions of ``dataset``'s recordings; write the tables."""
    from pipeline.ingest.ledger import read_ledger
    from pipeline.physics.versions import (
        RECORDING_COLUMNS,
        labelled_recordings,
        sample_recordings,
        summarise_physics,
    )

    processed = Path(processed_dir or Path(settings.paths.processed_dir) / dataset)
    ledger = read_ledger(layout.ProcessedLayout(processed).ledger)
    p = settings.physics
    sample = sample_recordings(labelled_recordings(ledger), p.sample_per_motion, p.sample_seed)
    by_motion = {m: list(g["recording_id"]) for m, g in sample.groupby("motion", sort=True)}
    which = "all" if p.sample_per_motion == 0 else f"≤ {p.sample_per_motion} per motion"
    say(
        f"[physics] {dataset}: raw / abtn / planned of {len(sample)} recordings ({which}) at "
        f"{', '.join(f'{k:g}' for k in p.stiffnesses)} N·m/rad"
        + (" + robust variant" if p.robust_variant else "")
    )
    start = time.perf_counter()
    futures = {
        m: physics_motion_task.submit(str(processed), ids, settings, dataset, m)
        for m, ids in by_motion.items()
    }
    rows = [row for f in futures.values() for row in f.result()]
    records = pd.DataFrame(rows)
    records = records[
        [c for c in RECORDING_COLUMNS if c in records]
        + [c for c in records if c not in RECORDING_COLUMNS]
    ]
    summary = summarise_physics(records)
    where = layout.reports(settings)
    _merge_write(where.physics_recordings, records, dataset)
    _merge_write(where.physics_summary, summary, dataset)
    wall = time.perf_counter() - start
    sim = float(pd.to_numeric(records.get("sim_s"), errors="coerce").sum())
    steps = float(pd.to_numeric(records.get("wall_s"), errors="coerce").sum())
    for _, r in summary[summary["motion"] == "(all)"].iterrows():
        say(
            f"[physics]   {r['version']:<8} pass {r['pass_rate']:.0%}, fell (any run) {r['fall_rate_any']:.0%}"
            f" of {int(r['n_recordings'])} recordings"
        )
    say(
        f"[physics] {dataset}: {sim:.0f} simulated s in {steps:.0f} s of simulation "
        f"({sim / max(steps, 1e-9):.0f}× real time per core), flow {wall:.0f} s"
    )
    return {"dataset": dataset, "summary": str(where.physics_summary), "records": str(where.physics_recordings),
            "n_recordings": len(sample), "sim_s": sim, "sim_wall_s": steps, "wall_s": wall}  # fmt: skip


def run_physics(
    settings: Settings, dataset: str, processed_dir: str | None = None
) -> dict[str, Any]:
    """Run :func:`physics_flow` with the configured task runner."""
    return physics_flow.with_options(task_runner=task_runner_for(settings))(
        settings, dataset, processed_dir
    )
