"""The physics table: sampling, the three versions of a recording, the summary and its report."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from pipeline.config import Settings
from pipeline.library.exports import library_trajectory
from pipeline.physics.versions import (
    VERSIONS,
    balance_settings_for,
    check_versions,
    sample_recordings,
    summarise_physics,
)
from tests.physics.conftest import stand_trajectory


def test_sample_is_seeded_and_bounded_per_motion():
    rec = pd.DataFrame(
        {"recording_id": [f"r{i}" for i in range(12)], "motion": ["a"] * 8 + ["b"] * 4}
    )
    one = sample_recordings(rec, 3, seed=0)
    assert one.groupby("motion").size().to_dict() == {"a": 3, "b": 3}
    assert one.equals(sample_recordings(rec, 3, seed=0))
    assert not one.equals(sample_recordings(rec, 3, seed=1))
    assert len(sample_recordings(rec, 0, seed=0)) == 12


def test_balance_settings_for_each_method():
    bs = Settings().balance
    for method in ("abtn", "planned"):
        assert balance_settings_for(bs, method).method == method
    assert bs.method == Settings().balance.method  # not modified


@pytest.fixture(scope="module")
def records():
    angles = stand_trajectory(45)
    angles.insert(0, "frame", np.arange(len(angles)))
    angles.insert(0, "recording_id", "syn_r1")
    rows = check_versions(
        angles, Settings(), lambda df: (library_trajectory(df), None),
        dataset="synthetic", motion="stand", recording_id="syn_r1",
    )  # fmt: skip
    return pd.DataFrame(rows)


def test_three_versions_of_a_standing_recording_pass(records):
    assert list(records["version"]) == list(VERSIONS)
    assert records["passed"].all() and (records["n_falls"] == 0).all()
    assert {"fell_k50", "fell_k100", "fell_robust", "ok_k50"} <= set(records.columns)
    assert (records["sim_s"] > 0).all() and (records["wall_s"] > 0).all()


def test_summary_rates_per_motion_and_overall(records):
    falling = records.assign(recording_id="syn_r2", passed=False, n_falls=1, fell_k50=True)
    summary = summarise_physics(pd.concat([records, falling], ignore_index=True))
    raw = summary[(summary["motion"] == "stand") & (summary["version"] == "raw")].iloc[0]
    assert raw["n_recordings"] == 2 and raw["fall_rate_k50"] == 0.5 and raw["fall_rate_k100"] == 0
    assert raw["pass_rate"] == 0.5 and raw["fall_rate_any"] == 0.5
    assert list(summary["motion"]) == ["stand"] * 3 + ["(all)"] * 3
    assert list(summary["version"][:3]) == list(VERSIONS)


def test_report_blocks_label_synthetic_data(tmp_path, records):
    from pipeline.report.physics import physics_blocks
    from pipeline.report.tables import Table

    (tmp_path / "physics").mkdir()
    summarise_physics(records).to_csv(tmp_path / "physics" / "physics_summary.csv", index=False)
    data = SimpleNamespace(reports_dir=tmp_path, is_synthetic=lambda d: d == "synthetic")
    blocks = physics_blocks(data, tmp_path / "figures")
    tables = [b for b in blocks if isinstance(b, Table)]
    assert len(tables) == 1 and "SYNTHETIC data" in tables[0].caption
    assert tables[0].columns[3:6] == [
        "fell at 50 N·m/rad",
        "fell at 100 N·m/rad",
        "fell, robust variant",
    ]
    assert (tmp_path / "figures" / "physics-synthetic.png").is_file()
    empty = SimpleNamespace(reports_dir=tmp_path / "none", is_synthetic=lambda d: False)
    assert physics_blocks(empty, tmp_path / "figures") == []


def test_physics_flow_uses_the_label_sets_classes():
    from pipeline.physics.versions import labelled_recordings

    ledger = pd.DataFrame({
        "recording_id": ["a", "b", "c", "d"],
        "motion": ["Bow", "Touch-your-toes", "Jump", "Bow"],
        "label": ["bow", "touch_toes", "", "bow"],
        "status": ["processed", "processed", "processed", "quarantined"],
    })  # fmt: skip
    out = labelled_recordings(ledger)
    assert out.to_dict("list") == {"recording_id": ["a", "b"], "motion": ["bow", "touch_toes"]}
    plain = ledger.drop(columns="label")
    assert list(labelled_recordings(plain)["motion"]) == ["Bow", "Touch-your-toes", "Jump"]
