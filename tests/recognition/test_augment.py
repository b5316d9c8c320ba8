"""Augmentation keeps labels right: the left/right mirror, warps and rotations."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from pipeline.joints import FEATURE_SETS
from pipeline.preprocess.features import channel_names
from pipeline.recognition.augment import (
    Augmentation,
    Augmenter,
    mirror_channels,
    mirror_twins,
    time_warp_crop,
)

PAPER14 = list(FEATURE_SETS["paper14"])


def test_mirror_twins_of_synthetic_and_kg10_classes() -> None:
    synth = ["left_leg_side", "right_leg_side", "right_hand_wave", "arms_side_raise", "bow"]
    assert mirror_twins(synth).tolist() == [1, 0, -1, 3, 4]
    kg10 = ["arm_side_raise", "leg_side_lift", "knee_raise", "hand_raise", "bow"]
    assert mirror_twins(kg10).tolist() == [0, 1, 2, 3, 4]  # merged sides: their own mirror
    assert mirror_twins(["waveLeft", "waveRight", "sitDown"]).tolist() == [1, 0, 2]


def test_mirror_of_angles_follows_nao_signs() -> None:
    perm, sign = mirror_channels(PAPER14)
    names = [PAPER14[i] for i in perm]
    assert names[PAPER14.index("LShoulderRoll")] == "RShoulderRoll"
    assert sign[PAPER14.index("LShoulderRoll")] == -1 and sign[PAPER14.index("LHipPitch")] == 1
    assert sign[PAPER14.index("RElbowYaw")] == -1 and names[PAPER14.index("RKneePitch")] == "LKneePitch"
    perm24, sign24 = mirror_channels(["LHipYawPitch", "RHipYawPitch", "HeadYaw"])
    assert perm24.tolist() == [1, 0, 2] and sign24.tolist() == [1, 1, -1]


def test_mirror_of_positions_and_velocities() -> None:
    names = channel_names("positions+vel")
    perm, sign = mirror_channels(names)
    i = names.index("d_HandLeft_x")
    assert names[perm[i]] == "d_HandRight_x" and sign[i] == -1
    j = names.index("Head_y")
    assert perm[j] == j and sign[j] == 1
    assert sorted(perm.tolist()) == list(range(len(names)))  # a permutation


def test_mirror_swaps_labels_and_is_an_involution() -> None:
    classes = ["left_leg_side", "right_leg_side", "right_hand_wave"]
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 10, len(PAPER14))).astype(np.float32)
    y = np.repeat([0, 1, 2], 100)
    aug = Augmenter(PAPER14, classes, Augmentation(True, 0, 0, 0, 1.0), seed=0)
    Xa, ya, _ = aug(X, y, np.full(300, 10))
    flipped = np.any(Xa != X, axis=(1, 2))
    assert 0.3 < flipped[:200].mean() < 0.7 and not flipped[200:].any()  # no twin: never mirrored
    assert (ya[flipped] == 1 - y[flipped]).all() and (ya[~flipped] == y[~flipped]).all()
    perm, sign = mirror_channels(PAPER14)
    assert_allclose(Xa[flipped][:, :, perm] * sign, X[flipped])


def test_time_warp_crop_keeps_padding_and_range() -> None:
    rng = np.random.default_rng(1)
    X = np.zeros((4, 30, 2), np.float32)
    lengths = np.array([30, 20, 10, 5])
    for i, n in enumerate(lengths):
        X[i, :n] = np.linspace(1, 2, n)[:, None]
    Xw, lw = time_warp_crop(X, lengths, "post", Augmentation(), rng)
    for i, n in enumerate(lw):
        assert (Xw[i, n:] == 0).all() and (Xw[i, :n] >= 1 - 1e-6).all() and (Xw[i, :n] <= 2 + 1e-6).all()
        assert np.all(np.diff(Xw[i, :n, 0]) >= -1e-6)  # monotone warp of a ramp stays a ramp
    Xp, lp = time_warp_crop(np.flip(X, 1).copy(), lengths, "pre", Augmentation(), rng)
    assert all((Xp[i, : 30 - n] == 0).all() for i, n in enumerate(lp))


def test_rotation_preserves_horizontal_distances() -> None:
    names = channel_names("positions")
    rng = np.random.default_rng(2)
    X = rng.normal(size=(8, 6, len(names))).astype(np.float32)
    aug = Augmenter(names, ["a"], Augmentation(False, 30.0, 0.0, 0.0, 1.0), seed=3)
    Xa, _, _ = aug(X, np.zeros(8, int), np.full(8, 6))
    xi, zi = names.index("HandLeft_x"), names.index("HandLeft_z")
    assert_allclose(np.hypot(Xa[..., xi], Xa[..., zi]), np.hypot(X[..., xi], X[..., zi]), rtol=1e-5)
    yi = names.index("HandLeft_y")
    assert_allclose(Xa[..., yi], X[..., yi])
