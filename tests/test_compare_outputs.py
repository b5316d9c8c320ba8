"""scripts/compare_outputs.py: two output trees compared by content, run noise ignored."""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "compare_outputs", Path(__file__).resolve().parent.parent / "scripts" / "compare_outputs.py"
)
compare_outputs = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(compare_outputs)


def _tree(root: Path, *, stamp: str, compression: str, accuracy: float = 0.9) -> Path:
    processed, models, reports = root / "data" / "processed" / "synthetic", root / "models" / "synthetic", root / "reports"
    for d in (processed / "angles" / "dataset=synthetic" / "motion=bow", models / "cnn", reports / "metrics"):
        d.mkdir(parents=True)
    frame = pd.DataFrame({"recording_id": ["a", "b"], "frame": np.array([0, 1], np.int32), "x": [0.5, np.nan]})
    frame.to_parquet(processed / "angles" / "dataset=synthetic" / "motion=bow" / "p.parquet", compression=compression)
    pd.DataFrame({"method": ["cnn"], "accuracy": [accuracy], "fit_seconds": [time.perf_counter()]}).to_csv(
        reports / "metrics" / "runs.csv", index=False
    )
    (processed / "config.json").write_text(json.dumps({
        "created": stamp, "raw": str(root / "data" / "raw" / "r.csv"), "source": f"/elsewhere/{root.name}/r.csv",
        "seed": 0,
    }))  # fmt: skip
    (reports / "index.html").write_text(f"<p>Generated {stamp}.</p>\n<p>acc {accuracy}</p>\n")
    np.savez(models / "cnn" / "model.npz", w=np.arange(4.0))
    return root


def test_identical_runs_compare_equal_despite_timestamps_paths_and_encoding(tmp_path, capsys) -> None:
    a = _tree(tmp_path / "a", stamp="2026-12-16 05:00 UTC", compression="snappy")
    time.sleep(1.1)  # a later zip timestamp inside model.npz
    b = _tree(tmp_path / "b", stamp="2026-12-17 07:31 UTC", compression="gzip")
    assert (a / "data/processed/synthetic/angles/dataset=synthetic/motion=bow/p.parquet").read_bytes() != (
        b / "data/processed/synthetic/angles/dataset=synthetic/motion=bow/p.parquet"
    ).read_bytes()
    assert compare_outputs.compare_trees(a, b) == []
    assert compare_outputs.main([str(a), str(b)]) == 0
    assert "identical (5 files)" in capsys.readouterr().out


def test_a_changed_value_and_a_missing_file_are_reported(tmp_path, capsys) -> None:
    a = _tree(tmp_path / "a", stamp="t", compression="snappy")
    b = _tree(tmp_path / "b", stamp="t", compression="snappy", accuracy=0.8)
    (b / "reports" / "extra.md").write_text("new\n")
    lines = compare_outputs.compare_trees(a, b)
    assert "only in B: reports/extra.md" in lines
    assert any(line.startswith("differs: reports/metrics/runs.csv: column 'accuracy'") for line in lines)
    assert any(line.startswith("differs: reports/index.html: text differs first at line 2") for line in lines)
    assert compare_outputs.main([str(a), str(b)]) == 1
    assert "3 difference(s)" in capsys.readouterr().out


def test_parquet_value_change_is_found(tmp_path) -> None:
    a = _tree(tmp_path / "a", stamp="t", compression="snappy")
    b = _tree(tmp_path / "b", stamp="t", compression="snappy")
    part = b / "data/processed/synthetic/angles/dataset=synthetic/motion=bow/p.parquet"
    df = pd.read_parquet(part)
    df.loc[1, "x"] = 1.0
    df.to_parquet(part)
    (line,) = compare_outputs.compare_trees(a, b)
    assert "p.parquet: column 'x' differs first at row 1" in line


def test_bad_root_is_a_usage_error(tmp_path) -> None:
    assert compare_outputs.main([str(tmp_path / "nope"), str(tmp_path)]) == 2


@pytest.mark.parametrize("text", ["Generated 2026-12-16 05:00 UTC.", "at 2026-12-16T05:00:00Z", "id 123e4567-e89b-12d3-a456-426614174000", "sha256 2026" + "0" * 60])
def test_run_noise_is_normalised(text, tmp_path) -> None:
    assert "2026" not in compare_outputs.normalise_text(text, tmp_path) and "123e4567" not in compare_outputs.normalise_text(text, tmp_path)


def test_paths_in_table_cells_compare_by_file_name() -> None:
    a = pd.DataFrame({"source_path": ["/work/before/data/raw/x/r1.csv"], "v": [1.0]})
    b = pd.DataFrame({"source_path": ["/work/after/data/raw/x/r1.csv"], "v": [1.0]})
    c = pd.DataFrame({"source_path": ["/work/after/data/raw/x/r2.csv"], "v": [1.0]})
    assert compare_outputs._frames_differ(a, b) is None
    assert "source_path" in compare_outputs._frames_differ(a, c)
