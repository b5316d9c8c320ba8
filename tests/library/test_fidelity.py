"""Before/after imitation fidelity (pipeline.library.fidelity)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.errors import DataContractError
from pipeline.library.fidelity import imitation_fidelity, mean_abs_change_rad, mean_similarity


def test_mean_abs_change_by_hand():
    before = pd.DataFrame({"LAnklePitch": [0.0, 0.1], "HeadYaw": [0.2, 0.2], "other": [9, 9]})
    after = pd.DataFrame({"LAnklePitch": [0.05, -0.1], "HeadYaw": [0.2, 0.3], "other": [0, 0]})
    assert mean_abs_change_rad(before, after) == pytest.approx((0.05 + 0.2 + 0 + 0.1) / 4)
    with pytest.raises(DataContractError):
        mean_abs_change_rad(before, after.iloc[:1])


def test_mean_similarity_accepts_common_shapes():
    assert mean_similarity({"wbf": [0.9, 1.0], "llf": [[1.0, 0.8], [0.6, 1.0]]}) == pytest.approx(
        (0.95, 0.85)
    )
    frame = pd.DataFrame({"WBF": [0.5, np.nan, 0.7], "LLF": [1.0, 1.0, 1.0]})
    assert mean_similarity(frame) == pytest.approx((0.6, 1.0))
    assert mean_similarity((0.4, 0.6)) == pytest.approx((0.4, 0.6))
    wbf, llf = mean_similarity({"unrelated": 1})
    assert np.isnan(wbf) and np.isnan(llf)


def test_imitation_fidelity_scores_raw_and_balanced():
    raw = pd.DataFrame({"LAnklePitch": [0.0, 0.0, 0.0]})
    bal = pd.DataFrame({"LAnklePitch": [0.1, 0.1, 0.1]})
    positions = np.zeros((3, 25, 3))
    calls = []

    def fake_similarity(pos, angles):
        calls.append(angles)
        score = 1.0 - float(np.abs(angles["LAnklePitch"]).mean())  # 1 for raw, 0.9 balanced
        return {"wbf": np.full(len(angles), score), "llf": np.full(len(angles), score / 2)}

    out = imitation_fidelity(positions, raw, bal, fake_similarity)
    assert out == pytest.approx(
        {
            "wbf_before": 1.0,
            "wbf_after": 0.9,
            "llf_before": 0.5,
            "llf_after": 0.45,
            "mean_abs_change_rad": 0.1,
        }  # fmt: skip
    )
    assert len(calls) == 2
    no_pos = imitation_fidelity(None, raw, bal, fake_similarity)
    assert np.isnan(no_pos["wbf_before"]) and no_pos["mean_abs_change_rad"] == pytest.approx(0.1)
    with pytest.raises(DataContractError, match="frames"):
        imitation_fidelity(np.zeros((2, 25, 3)), raw, bal, fake_similarity)
