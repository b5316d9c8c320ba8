"""The end-to-end flow behind ``make run`` / ``kinect-nao run``.

synthetic corpus (if ``data/raw`` holds no recordings) → ingest + preprocess →
train and evaluate (CNN, HMM, MLP) → ABTN balance → motion library (physics-gated) →
physics table (raw / ABTN / planned in simulation) → report.
Each stage is a subflow; every stage can also be run on its own from the CLI.
"""

from __future__ import annotations

from typing import Any

from prefect import flow

from flows.balance import balance_flow
from flows.common import dataset_name_for, say, task_runner_for
from flows.library import library_flow
from flows.physics import physics_flow
from flows.preprocess import preprocess_flow
from flows.report import report_flow
from flows.train import train_flow
from pipeline.config import Settings


def ensure_default_corpus(settings: Settings) -> str:
    """Return the raw folder to use, the synthetic corpus generated first when ``data/raw`` is empty.

    Parameters
    ----------
    settings : Settings

    Returns
    -------
    str
        See :func:`pipeline.synth.default_corpus.ensure_default_corpus`.
    """
    from pipeline.synth.default_corpus import ensure_default_corpus as default_corpus

    return default_corpus(settings, say)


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
