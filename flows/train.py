"""Prefect flow: train and evaluate the 1D-CNN, HMM and MLP on one dataset's tensors.

Every method gets identical splits (``training.splits`` × ``training.seeds``). Metric
files go to ``reports/metrics/by_dataset/<dataset>/`` and are merged into the
cross-dataset tables in ``reports/metrics/`` that the report reads. The final models
(with JSON sidecars) go to ``models/<dataset>/<method>/``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, task

from flows.common import Progress, log_only, say, task_runner_for
from pipeline import layout
from pipeline.config import Settings, write_effective_config
from pipeline.errors import DataContractError
from pipeline.metric_tables import merge_metric_tables
from pipeline.recognition.evaluation import save_best_choice

METRIC_TABLES = layout.METRIC_TABLE_FILES


def _load_tensors(processed_dir: str) -> Any:
    from pipeline.preprocess.tensors import load_tensors

    path = layout.ProcessedLayout(Path(processed_dir)).tensors
    if not path.is_file():
        raise DataContractError(f"{path} not found: run the preprocess flow first")
    return load_tensors(path)


def evaluate_grid(processed_dir: str, settings: Settings, out_dir: str, dataset: str) -> dict:
    """Repeated evaluation of every method, each fit its own task (:func:`run_fit_jobs`).

    Called in the flow, so the fits spread over the flow's task runner (threads, or
    Dask workers with ``flows.task_runner = "dask"``); the console shows one progress
    line over the fits, the per-fit and epoch lines go to the run log.
    """
    from pipeline.recognition.evaluation import evaluate_methods, recognition_inputs

    ds, populations = recognition_inputs(processed_dir, settings)
    return evaluate_methods(ds, settings, out_dir, dataset, progress=log_only, populations=populations,
                            run_jobs=lambda jobs: run_fit_jobs(jobs, stage=f"train {dataset}"))  # fmt: skip


@task(name="fit-job")
def fit_job_task(job: Any) -> list[dict]:
    """One cell of the evaluation grid (``pipeline.recognition.grid.FitJob``): its metric rows."""
    from pipeline.recognition.grid import run_fit_job

    return run_fit_job(job)


def run_fit_jobs(jobs: list, stage: str = "train") -> list[dict]:
    """Submit every grid job as a task of the running flow; one overall progress line.

    The jobs are independent (contract C4): with ``flows.task_runner = "dask"`` they
    run in parallel on the Dask workers (one process each, so torch's global RNG is
    per fit); with the thread runner one after the other (still one task each). Rows
    come back in job order, so the metric files are identical across runners. Per-fit
    lines go to the run log (``FitJob.progress``).

    Parameters
    ----------
    jobs : list of FitJob
    stage : str
        The progress line's label.

    Returns
    -------
    list of dict
        The metric rows of every job (``run_fit_job``), in job order.
    """
    progress = Progress(stage, total=len(jobs), unit="fits")
    rows: list[dict] = []
    if not _runs_in_processes():
        # threads share torch's global RNG (dropout, weight init): concurrent fits would
        # interleave its draws and stop being reproducible, so one fit at a time here
        for job in jobs:
            rows.extend(fit_job_task(job))
            progress.step()
        return rows
    futures = [fit_job_task.submit(job) for job in jobs]
    for fut in futures:
        rows.extend(fut.result())
        progress.step()
    return rows


def _runs_in_processes() -> bool:
    """Whether the running flow's task runner executes tasks in separate processes (Dask)."""
    from prefect.context import FlowRunContext

    ctx = FlowRunContext.get()
    runner = getattr(ctx, "task_runner", None)
    return runner is not None and "Dask" in type(runner).__name__


@task(name="train-final-models")
def final_models_task(processed_dir: str, settings: Settings, models_dir: str, dataset: str) -> dict:
    """Train the deployable models on one split and save them with sidecars."""
    from pipeline.recognition.evaluation import recognition_inputs, train_final_models

    ds, _ = recognition_inputs(processed_dir, settings)
    result = train_final_models(ds, settings, models_dir, dataset, progress=say)
    # keep the task result small: the predictions table is on disk (predictions_path)
    return {k: v for k, v in result.items() if k != "predictions"}


@task(name="experiments")
def experiments_task(processed_dir: str, settings: Settings, out_dir: str, dataset: str) -> str:
    """Run the paper's Fig. 10 / Table VI experiments; return the experiments.csv path."""
    from pipeline.recognition.experiments import run_experiments

    ds = _load_tensors(processed_dir)
    return str(run_experiments(ds, settings, out_dir, dataset, progress=say)["path"])


@flow(name="train", log_prints=False, validate_parameters=False)
def train_flow(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Evaluate CNN / HMM / MLP, train the final models and (optionally) run the experiments."""
    processed = processed_dir or str(layout.processed(settings, dataset).root)
    metrics = layout.reports(settings).metrics
    metrics_dir, out_dir = metrics.root, metrics.by_dataset(dataset).root
    out_dir.mkdir(parents=True, exist_ok=True)
    write_effective_config(settings, out_dir)
    models_dir = layout.models_dir(settings, dataset)
    say(f"[train] {dataset}: evaluating {', '.join(settings.training.methods)} on splits {settings.training.splits} × seeds {settings.training.seeds}")
    evaluation = evaluate_grid(processed, settings, str(out_dir), dataset)
    say(f"[train] {dataset}: training the final models → {models_dir}")
    final = final_models_task(processed, settings, str(models_dir), dataset)
    save_best_choice(models_dir, evaluation["summary"], settings)
    result: dict[str, Any] = {"dataset": dataset, "evaluation": evaluation, "final": final}
    if settings.training.experiments:
        say(f"[train] {dataset}: experiments (kernel, pool, learning rate, optimiser)")
        result["experiments"] = experiments_task(processed, settings, str(out_dir), dataset)
    merge_metric_tables(metrics_dir)
    return result


def run_train(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Run :func:`train_flow` with the configured task runner."""
    return train_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset, processed_dir)
