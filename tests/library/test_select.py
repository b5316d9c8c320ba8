"""The scoring rule (pipeline.library.select)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.config import LibrarySettings
from pipeline.errors import DataContractError
from pipeline.library.select import (
    score_candidates,
    select_exemplars,
    selection_weights,
    stability_score,
)

EQUAL = {"confidence": 1.0, "typicality": 1.0, "stability": 1.0}


def table(rows: list[tuple]) -> pd.DataFrame:
    cols = ["recording_id", "motion", "confidence", "typicality", "min_margin_after_m",
            "n_infeasible", "n_frames", "correct"]  # fmt: skip
    return pd.DataFrame(rows, columns=cols)


def test_stability_score_rule():
    s = stability_score(
        np.array([0.015, 0.03, 0.0, -0.01, np.nan, 0.05]), np.array([0, 0, 0, 0, 0, 2]), 0.015
    )
    assert_allclose(s, [1 - np.exp(-1), 1 - np.exp(-2), 0, 0, 0, 0])


def test_total_is_the_documented_weighted_mean():
    df = table([("a", "wave", 0.9, 0.5, 0.015, 0, 40, True)])
    w = {"confidence": 0.4, "typicality": 0.3, "stability": 0.3}
    row = score_candidates(df, w).iloc[0]
    expected = (0.4 * 0.9 + 0.3 * 0.5 + 0.3 * (1 - np.exp(-1))) / 1.0
    assert row["score_total"] == pytest.approx(expected)
    # Weights need not sum to 1: they are normalised.
    row2 = score_candidates(df, {k: 10 * v for k, v in w.items()}).iloc[0]
    assert row2["score_total"] == pytest.approx(expected)


def test_best_per_motion_and_weights_matter():
    df = table([
        ("conf", "wave", 0.99, 0.5, 0.001, 0, 40, True),
        ("stab", "wave", 0.60, 0.5, 0.060, 0, 40, True),
        ("k1", "kick", 0.70, 0.9, 0.020, 0, 40, True),
        ("k2", "kick", 0.70, 0.2, 0.020, 0, 40, True),
    ])  # fmt: skip
    only_conf = select_exemplars(df, {"confidence": 1, "typicality": 0, "stability": 0})
    only_stab = select_exemplars(df, {"confidence": 0, "typicality": 0, "stability": 1})
    assert list(only_conf["motion"]) == ["kick", "wave"]
    assert only_conf.set_index("motion").loc["wave", "recording_id"] == "conf"
    assert only_stab.set_index("motion").loc["wave", "recording_id"] == "stab"
    assert only_conf.set_index("motion").loc["kick", "n_candidates"] == 2


def test_infeasible_candidate_loses_its_stability():
    df = table([
        ("bad", "wave", 0.95, 0.9, 0.05, 1, 40, True),
        ("good", "wave", 0.90, 0.9, 0.05, 0, 40, True),
    ])  # fmt: skip
    best = select_exemplars(df, EQUAL).iloc[0]
    assert best["recording_id"] == "good"
    scored = score_candidates(df, EQUAL).set_index("recording_id")
    assert scored.loc["bad", "score_stability"] == 0.0


def test_only_correctly_recognised_candidates_compete():
    df = table([
        ("wrong", "wave", 0.99, 1.0, 0.05, 0, 40, False),
        ("right", "wave", 0.60, 0.3, 0.01, 0, 40, True),
    ])  # fmt: skip
    best = select_exemplars(df, EQUAL).iloc[0]
    assert best["recording_id"] == "right"
    assert "among 1 correctly recognised candidate" in best["reason"]
    scored = score_candidates(df, EQUAL).set_index("recording_id")
    assert not scored.loc["wrong", "eligible"] and scored.loc["wrong", "rank"] == 0


def test_fallback_to_all_candidates_when_none_is_correct():
    df = table([
        ("w1", "wave", 0.30, 0.5, 0.02, 0, 40, False),
        ("w2", "wave", 0.45, 0.5, 0.02, 0, 40, False),
        ("k1", "kick", 0.90, 0.5, 0.02, 0, 40, True),
    ])  # fmt: skip
    out = select_exemplars(df, EQUAL).set_index("motion")
    assert out.loc["wave", "recording_id"] == "w2"
    assert out.loc["wave", "pool"] == "all_none_correct"
    assert "none was recognised correctly" in out.loc["wave", "reason"]
    assert out.loc["kick", "pool"] == "correct"


def test_ties_broken_deterministically():
    # Same total: a wins on stability (higher), b has the higher confidence.
    w = {"confidence": 1.0, "typicality": 0.0, "stability": 1.0}
    s_a, s_b = 1 - np.exp(-0.04 / 0.015), 1 - np.exp(-0.02 / 0.015)
    df = table([
        ("b", "wave", 0.5 + (s_a - s_b), 0.5, 0.02, 0, 40, True),
        ("a", "wave", 0.5, 0.5, 0.04, 0, 40, True),
    ])  # fmt: skip
    best = select_exemplars(df, w).iloc[0]
    assert best["recording_id"] == "a"
    assert "tie on score broken by stability" in best["reason"]
    # A complete tie goes to the smallest recording id, whatever the input order.
    same = table([(rid, "wave", 0.8, 0.5, 0.02, 0, 40, True) for rid in ("r3", "r1", "r2")])
    for seed in range(3):
        shuffled = same.sample(frac=1.0, random_state=seed)
        best = select_exemplars(shuffled, EQUAL).iloc[0]
        assert best["recording_id"] == "r1"
        assert "broken by recording id" in best["reason"]


def test_reason_states_the_numbers():
    rows = [("best", "wave", 0.99, 0.80, 0.021, 0, 40, True)]
    rows += [(f"o{i}", "wave", 0.5, 0.3, 0.01, 0, 40, True) for i in range(5)]
    best = select_exemplars(table(rows), LibrarySettings()).iloc[0]
    total = 0.4 * 0.99 + 0.3 * 0.80 + 0.3 * (1 - np.exp(-0.021 / 0.015))
    assert best["reason"].startswith(
        f"highest score {total:.2f}: confidence 0.99, typicality 0.80, stability 0.75 "
        "(min margin 21 mm, 0 infeasible frames), among 6 correctly recognised candidates; "
        "runner-up o0"
    )


def test_contract_errors():
    df = table([("a", "wave", 0.9, 0.5, 0.02, 0, 40, True)])
    with pytest.raises(DataContractError, match="typicality"):
        score_candidates(df.drop(columns=["typicality"]), EQUAL)
    with pytest.raises(DataContractError, match="confidence"):
        score_candidates(df.assign(confidence=1.2), EQUAL)
    with pytest.raises(DataContractError, match="repeated"):
        score_candidates(pd.concat([df, df]), EQUAL)


def test_weights_from_settings_and_validation():
    assert selection_weights(LibrarySettings()) == {
        "confidence": 0.4,
        "typicality": 0.3,
        "stability": 0.3,
    }
    with pytest.raises(ValueError):
        selection_weights({"confidence": -1, "typicality": 1, "stability": 1})
    with pytest.raises(ValueError):
        selection_weights({"confidence": 1})


def test_without_correct_column_all_rows_compete():
    df = table(
        [("a", "wave", 0.4, 0.5, 0.02, 0, 40, True), ("b", "wave", 0.9, 0.5, 0.02, 0, 40, True)]
    )
    best = select_exemplars(df.drop(columns=["correct"]), EQUAL).iloc[0]
    assert best["recording_id"] == "b" and best["pool"] == "all"


def test_gate_candidates_walks_the_ranking_until_a_pass():
    from pipeline.library.select import exemplars_after_gate, gate_candidates

    scored = pd.DataFrame({
        "motion": ["a", "a", "a", "b", "b"],
        "recording_id": ["a1", "a2", "a3", "b1", "b2"],
        "eligible": [True, True, True, True, False],
        "pool": "correct",
        "rank": [1, 2, 3, 1, 0],
        "selected": [True, False, False, True, False],
        "score_total": [0.9, 0.8, 0.7, 0.5, 0.4],
        "score_confidence": 0.9, "score_typicality": 0.8, "score_stability": 0.7,
        "min_margin_after_m": 0.02, "n_infeasible": 0,
    })  # fmt: skip
    calls = []

    def check(rid):
        calls.append(rid)
        return {"physics_passed": rid == "a2", "physics_reason": f"verdict {rid}"}

    gated = gate_candidates(scored, check, max_checks=0)
    assert calls == ["a1", "a2", "b1"]  # stops at a's first pass; b2 is not eligible
    assert gated.set_index("recording_id")["selected"].to_dict() == {
        "a1": False, "a2": True, "a3": False, "b1": False, "b2": False,
    }  # fmt: skip
    chosen, unavailable = exemplars_after_gate(gated)
    assert list(chosen["recording_id"]) == ["a2"]
    assert "rank 1 a1: verdict a1" in chosen["reason"].iloc[0]
    assert list(unavailable["motion"]) == ["b"]
    assert unavailable["reason"].iloc[0].startswith("no candidate passed the physics check (1 of 1")
    calls.clear()
    gate_candidates(scored, check, max_checks=1)
    assert calls == ["a1", "b1"]
