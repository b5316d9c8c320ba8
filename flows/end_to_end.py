"""The end-to-end flow behind ``make run`` / ``kinect-nao run``.

synthetic corpus (if ``data/raw`` holds no recordings) → ingest + preprocess →
train and evaluate (CNN, HMM, MLP) → ABTN balance → motion library (physics-gated) →
physics table (raw / ABTN / planned in simulation) → report.
Each stage is a subflow; every stage can also be run on its own from the CLI.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow

from flows.balance import balance_flow
from flows.common import dataset_name_for, say, task_runner_for
from flows.library import library_flow
from flows.physics import physics_flow
from flows.preprocess import preprocess_flow
from flows.report import report_flow
from flows.train import train_flow
from pipeline import layout
from pipeline.config import Settings


def raw_dir_is_empty(raw_dir: str | Path) -> bool:
    """True when ``raw_dir`` holds no recording files (a README alone does not count)."""
    raw = Path(raw_dir)
    if not raw.is_dir():
        return True
    return not any(p.suffix.lower() in (".csv", ".txt") for p in raw.rglob("*") if p.is_file())


def ensure_default_corpus(settings: Settings) -> str:
    """Generate the synthetic corpus when the raw folder is empty; return the raw dir to use."""
    raw = Path(settings.paths.raw_dir)
    synth_dir = Path(settings.synth.out_dir)
    if (synth_dir / layout.MANIFEST_FILE).is_file():
        return str(synth_dir)
    if raw_dir_is_empty(raw):
        from pipeline.synth import write_corpus_from_settings

        s = settings.synth
        say(f"[synth] data/raw is empty: generating the SYNTHETIC default corpus "
            f"({s.subjects} subjects × {s.repetitions} repetitions × 10 motions) → {synth_dir}")
        write_corpus_from_settings(settings.synth, synth_dir)
        return str(synth_dir)
    return str(raw)


@flow(name="end-to-end", log_prints=False, validate_parameters=False)
def end_to_end_flow(
    settings: Settings,
    raw_dir: str | None = None,
    source: str = "canonical",
    label_set: str | None = None,
) -> dict[str, Any]:
    """Run every stage on one dataset; returns where the report and the library are."""
    if raw_dir is None:
        raw_dir = ensure_default_corpus(settings)
    dataset = dataset_name_for(source, raw_dir, label_set)
    runner = task_runner_for(settings)
    pre = preprocess_flow.with_options(task_runner=runner)(settings, raw_dir, source, label_set)
    train = train_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset)
    balance = balance_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset)
    library = library_flow(settings, dataset)
    physics = physics_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset)
    report = report_flow(settings, primary_dataset=dataset)
    return {
        "dataset": dataset,
        "preprocess": pre,
        "train": train,
        "balance": balance,
        "library": library,
        "physics": physics,
        "report": report,
    }


def run_end_to_end(
    settings: Settings, raw_dir: str | None = None, source: str = "canonical", label_set: str | None = None
) -> dict[str, Any]:
    """Run :func:`end_to_end_flow` (the entry point of ``kinect-nao run``)."""
    return end_to_end_flow(settings, raw_dir, source, label_set)
