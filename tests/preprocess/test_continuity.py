"""Continuity of the mapped angles at the mapping's singular poses (docs/PREPROCESS.md)."""

from __future__ import annotations

import numpy as np

from pipeline.joints import NAO_JOINTS
from pipeline.preprocess.holds import blend_towards_held
from pipeline.preprocess.mapping import branch_into_limits, conditioning_weight


def test_blend_holds_below_and_follows_above() -> None:
    x = np.array([0.0, 0.1, 3.0, -3.0, 0.5, 0.6])
    w = np.array([1.0, 1.0, 0.0, 0.0, 0.5, 1.0])
    out = blend_towards_held(x, w)
    assert out[:2].tolist() == [0.0, 0.1]
    assert out[2] == out[3] == 0.1  # ill-conditioned: the last good value
    assert out[4] == 0.5 * 0.5 + 0.5 * 0.1 and out[5] == 0.6
    assert blend_towards_held(x, np.zeros_like(x)).tolist() == x.tolist()  # no good frame


def test_weight_is_a_smoothstep() -> None:
    w = conditioning_weight(np.array([0.0, 0.25, 0.425, 0.6, 1.0, np.nan]), 0.25, 0.6)
    assert w.tolist()[:2] == [0.0, 0.0] and w[3] == 1.0 and w[5] == 1.0
    assert abs(w[2] - 0.5) < 1e-12


def test_branch_puts_unwrapped_angles_into_the_joint_range() -> None:
    a = np.zeros((5, 24))
    j = NAO_JOINTS.index("LElbowYaw")
    a[:, j] = np.linspace(-1.0, -0.5, 5) + 2 * np.pi  # an unwrapped series one turn up
    circ = np.zeros(24, bool)
    circ[j] = True
    out = branch_into_limits(a, circ)
    assert np.allclose(out[:, j], np.linspace(-1.0, -0.5, 5))


def test_arms_along_the_shoulder_axis_keep_shoulder_pitch_steady() -> None:
    """Arms raised sideways (ShoulderPitch singular): the held/blended pitch has no jumps."""
    from pipeline.config import PreprocessSettings
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.synth.generate import simulate_recording

    rec = simulate_recording(1, 1, "arms_side_raise", 1, clean=True).recording
    on, _ = preprocess_recording(rec, PreprocessSettings(continuity=True))
    off, _ = preprocess_recording(rec, PreprocessSettings(continuity=False))
    for side in "LR":
        step_on = np.abs(np.diff(on[f"{side}ShoulderPitch"].to_numpy(np.float64))).max()
        step_off = np.abs(np.diff(off[f"{side}ShoulderPitch"].to_numpy(np.float64))).max()
        assert step_on < 8.26797 / 30 and step_on < 0.5 * step_off, (side, step_on, step_off)


def test_unwrap_only_between_well_conditioned_frames() -> None:
    from pipeline.preprocess.run import unwrap_where

    x = np.array([[3.0], [-3.1], [1.7], [-1.5]])  # a true wrap, then a singular flip
    well = np.array([[True], [True], [True], [False]])
    out = unwrap_where(x, well)
    assert np.isclose(out[1, 0], -3.1 + 2 * np.pi)  # wrap corrected
    assert np.isclose(out[3, 0] - out[2, 0], -1.5 - 1.7)  # flip kept (bridged later)
    assert np.allclose(unwrap_where(x), np.unwrap(x, axis=0))
