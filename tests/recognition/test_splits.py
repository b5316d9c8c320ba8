"""Splits: deterministic per seed, disjoint, the right proportions, no shared subject."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import DataContractError
from pipeline.recognition.splits import (
    grouped_kfold,
    leave_one_subject_out,
    random_split,
    subject_split,
)

RNG = np.random.default_rng(0)
Y = np.repeat(np.arange(5), 20)  # 5 classes × 20
GROUPS = np.array([f"S{i % 10}" for i in range(100)])


def _disjoint_cover(split, n: int) -> None:
    parts = [set(split.train), set(split.val), set(split.test)]
    assert not (parts[0] & parts[1]) and not (parts[0] & parts[2]) and not (parts[1] & parts[2])
    assert parts[0] | parts[1] | parts[2] == set(range(n))


def test_random_split_is_stratified_60_20_20() -> None:
    s = random_split(Y, seed=3)
    _disjoint_cover(s, len(Y))
    for part, n in ((s.train, 12), (s.val, 4), (s.test, 4)):
        np.testing.assert_array_equal(np.bincount(Y[part]), [n] * 5)


def test_random_split_deterministic_per_seed() -> None:
    a, b, c = random_split(Y, 1), random_split(Y, 1), random_split(Y, 2)
    np.testing.assert_array_equal(a.test, b.test)
    np.testing.assert_array_equal(a.val, b.val)
    assert not np.array_equal(a.test, c.test)


def test_random_split_tiny_classes() -> None:
    y = np.array([0, 0, 1, 1, 1, 2])
    s = random_split(y, 0)
    _disjoint_cover(s, len(y))
    assert set(y[s.train]) == {0, 1, 2}


def test_subject_split_shares_no_subject() -> None:
    s = subject_split(GROUPS, Y, seed=0)
    _disjoint_cover(s, len(Y))
    subj = [set(GROUPS[p]) for p in (s.train, s.val, s.test)]
    assert [len(x) for x in subj] == [6, 2, 2]
    assert not (subj[0] & subj[1]) and not (subj[0] & subj[2]) and not (subj[1] & subj[2])
    s2 = subject_split(GROUPS, Y, seed=0)
    np.testing.assert_array_equal(s.test, s2.test)
    assert any(not np.array_equal(s.test, subject_split(GROUPS, Y, seed=k).test) for k in (1, 2, 3))


def test_subject_split_prefers_class_coverage() -> None:
    # Class 1 is performed by subject S0 only: it must land in training.
    groups = np.array(["S0", "S0", "S1", "S2", "S3", "S4", "S1", "S2", "S3", "S4"])
    y = np.array([1, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    for seed in range(5):
        s = subject_split(groups, y, seed)
        assert 1 in set(y[s.train])


def test_subject_split_needs_three_subjects() -> None:
    with pytest.raises(DataContractError, match="3 subjects"):
        subject_split(np.array(["a", "b", "a"]), np.array([0, 1, 0]), 0)


def test_grouped_kfold_tests_every_subject_once() -> None:
    folds = grouped_kfold(GROUPS, n_splits=5, seed=0)
    tested = np.concatenate([f.test for f in folds])
    assert sorted(tested) == list(range(100))
    for f in folds:
        _disjoint_cover(f, 100)
        assert not set(GROUPS[f.test]) & set(GROUPS[f.train])
        assert not set(GROUPS[f.val]) & set(GROUPS[f.train])


def test_leave_one_subject_out() -> None:
    folds = leave_one_subject_out(GROUPS, seed=0)
    assert len(folds) == 10
    for f in folds:
        _disjoint_cover(f, 100)
        assert len(set(GROUPS[f.test])) == 1
        assert len(set(GROUPS[f.val])) == 2  # 20 % of the 9 others, rounded
        assert not set(GROUPS[f.test]) & set(GROUPS[f.train])
