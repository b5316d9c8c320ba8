"""The source-format registry (ADAPTERS) and the dataset name of a raw folder."""

from __future__ import annotations

from pathlib import Path
from typing import get_args

import pytest

from pipeline.ingest.sources import ADAPTERS, SOURCES, dataset_name, detect_format
from pipeline.options import SourceFormat


def test_one_adapter_per_source_format() -> None:
    assert set(ADAPTERS) == set(SOURCES) == set(get_args(SourceFormat))
    for name, adapter in ADAPTERS.items():
        assert adapter.name == name and adapter.kinect_version in (1, 2)


def test_utkinect_first_line_is_detected(tmp_path: Path) -> None:
    path = tmp_path / "joints_s01_e01.txt"
    path.write_text(" ".join(["1"] + ["0.5"] * 60) + "\n")
    assert detect_format(path) == "utkinect"
    assert not ADAPTERS["utkinect"].looks_like("1 2 three")


def _manifest(folder: Path, datasets: list[str]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    rows = "".join(f"r{i},r{i}.csv,{d},s1,wave,1,canonical\n" for i, d in enumerate(datasets))
    (folder / "manifest.csv").write_text("recording_id,path,dataset,subject,motion,repetition,source\n" + rows)


@pytest.mark.parametrize(
    ("folder", "datasets", "expected"),
    [
        ("raw", ["poses"], "poses"),  # was labelled "synthetic" on the console before
        ("synthetic", ["synthetic"], "synthetic"),
        ("mixed", ["a", "b"], "mixed"),
        ("raw", ["a", "b"], "raw"),
    ],
)
def test_canonical_dataset_name_comes_from_the_manifest(tmp_path, folder, datasets, expected) -> None:
    _manifest(tmp_path / folder, datasets)
    assert dataset_name("canonical", tmp_path / folder, None) == expected


def test_label_set_and_source_names(tmp_path) -> None:
    assert dataset_name("kinder-gator", tmp_path, "kg10") == "kg10"
    assert dataset_name("utkinect", tmp_path, None) == "utkinect"
