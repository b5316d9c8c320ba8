"""Prefect flow: the motion library of the best balanced exemplar of each motion.

Candidates are a motion's recordings that the saved CNN (``models/<dataset>/cnn``)
recognises correctly; each is scored by recogniser confidence, typicality (DTW to
the class medoid) and stability after balancing (docs/LIBRARY.md). In rank order the
first that passes the physics check (docs/PHYSICS.md) is exported for NAOqi, Webots and
ROS into ``models/motion_library/<dataset>/``; a motion with none is listed as
unavailable instead.
Regenerable on its own: ``kinect-nao library``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, task

from flows.common import say
from pipeline import layout
from pipeline.config import Settings
from pipeline.library.build import build_library
from pipeline.library.inputs import LazyPositions, library_candidates, library_inputs

__all__ = ["LazyPositions", "build_library_task", "library_candidates", "library_dir_for", "library_flow"]


def library_dir_for(settings: Settings, dataset: str) -> Path:
    """Where a dataset's motion library lives."""
    return layout.library_dir(settings, dataset)


@task(name="build-library")
def build_library_task(settings: Settings, dataset: str, processed_dir: str, models_dir: str, out_dir: str) -> dict[str, Any]:
    """Select, balance (re-using the balance flow's results) and export the library."""
    inputs = library_inputs(settings, processed_dir, models_dir)
    return build_library(
        inputs.angles,
        inputs.candidates,
        out_dir,
        dataset=dataset,
        synthetic=inputs.synthetic,
        positions_by_recording=inputs.positions_by_recording,
        settings=settings,
        balanced_by_recording=inputs.balanced_by_recording,
    )


@flow(name="library", log_prints=False, validate_parameters=False)
def library_flow(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Build ``models/motion_library/<dataset>/`` from processed data and the trained CNN."""
    processed = processed_dir or str(Path(settings.paths.processed_dir) / dataset)
    models_dir = str(Path(settings.paths.models_dir) / dataset)
    out_dir = library_dir_for(settings, dataset)
    gate = " that passes the physics check" if settings.physics.gate_library else ""
    say(f"[library] {dataset}: selecting the best balanced exemplar of each motion{gate} → {out_dir}")
    lib = build_library_task(settings, dataset, processed, models_dir, str(out_dir))
    for entry in lib["entries"]:
        st = entry["stability"]
        say(f"[library]   {entry['motion']:<24} {entry['recording_id']:<28} score {entry['score']['total']:.2f}"
            f"  min margin {1000 * (st['min_margin_after_m'] or float('nan')):.1f} mm")
    unavailable = lib.get("unavailable", [])
    for u in unavailable:
        say(f"[library]   {u['motion']:<24} NOT EXPORTED: {u['reason']}")
    return {"library_dir": str(out_dir), "n_entries": len(lib["entries"]),
            "n_unavailable": len(unavailable), "unavailable": [u["motion"] for u in unavailable]}  # fmt: skip
