"""Cutting the valid frames out of padded tensors."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import DataContractError
from pipeline.recognition.sequences import infer_lengths, pad_offsets, unpad_sequences
from tests.recognition.synthetic import make_motion_tensors


@pytest.mark.parametrize("mode", ["post", "pre", "centre"])
def test_unpad_recovers_the_sequences(mode: str) -> None:
    d = make_motion_tensors(n_per_class=4, pad_mode=mode)
    got = unpad_sequences(d.X, d.lengths, mode)
    for a, b in zip(got, d.sequences, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(infer_lengths(d.X, mode), d.lengths)


def test_offsets() -> None:
    np.testing.assert_array_equal(pad_offsets(np.array([10, 7]), 12, "post"), [0, 0])
    np.testing.assert_array_equal(pad_offsets(np.array([10, 7]), 12, "pre"), [2, 5])
    np.testing.assert_array_equal(pad_offsets(np.array([10, 7]), 12, "centre"), [1, 2])


def test_inner_zero_frames_are_kept() -> None:
    X = np.zeros((1, 8, 2), dtype=np.float32)
    X[0, [0, 4]] = 1.0  # frames 1-3 are an exact zero pose inside the motion
    assert infer_lengths(X, "post")[0] == 5


def test_bad_lengths_and_lists() -> None:
    X = np.zeros((2, 5, 3), dtype=np.float32)
    with pytest.raises(DataContractError, match="lengths"):
        unpad_sequences(X, np.array([3, 6]))
    with pytest.raises(DataContractError, match="lengths"):
        unpad_sequences(X, np.array([3]))
    seqs = unpad_sequences([np.ones((4, 3)), np.ones((2, 3))])
    assert [len(s) for s in seqs] == [4, 2]
    with pytest.raises(DataContractError, match="unknown pad mode"):
        pad_offsets(np.array([1]), 5, "middle")
