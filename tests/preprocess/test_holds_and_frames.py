"""Vectorised holds / fills, joint grouping and the body frames."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from pipeline.joints import JOINT_INDEX
from pipeline.preprocess.frames import link_vectors, pelvis_frame, torso_frame
from pipeline.preprocess.holds import fill_from_nearest, hold_previous
from pipeline.preprocess.interpolate import joints_by_mask
from tests.preprocess.skeletons import skeleton_b, to_kinect


def loop_hold(values: np.ndarray, hold: np.ndarray, initial: float = 0.0) -> np.ndarray:
    """Reference: the frame-by-frame loop the vectorised version replaces."""
    out = np.empty_like(values)
    prev = np.full(values.shape[1:], initial)
    for i in range(values.shape[0]):
        prev = np.where(hold[i], prev, values[i])
        out[i] = prev
    return out


def test_hold_previous_matches_the_loop() -> None:
    rng = np.random.default_rng(0)
    values = rng.normal(size=(200, 4))
    hold = rng.random((200, 4)) < 0.4
    hold[:5, 0] = True
    assert_allclose(hold_previous(values, hold), loop_hold(values, hold))
    assert_allclose(
        hold_previous(values[:, 1], hold[:, 1], 7.0),
        loop_hold(values[:, 1:2], hold[:, 1:2], 7.0)[:, 0],
    )
    assert (hold_previous(values, hold)[:5, 0] == 0.0).all()


def test_fill_from_nearest() -> None:
    x = np.array(
        [[np.nan, 1.0, np.nan], [2.0, np.nan, np.nan], [np.nan, np.nan, np.nan], [3.0, 4.0, np.nan]]
    )
    expected = np.array(
        [[2.0, 1.0, np.nan], [2.0, 1.0, np.nan], [2.0, 1.0, np.nan], [3.0, 4.0, np.nan]]
    )
    assert_allclose(fill_from_nearest(x), expected)
    assert_allclose(fill_from_nearest(x[:, 0]), expected[:, 0])


def test_joints_by_mask_groups_identical_masks() -> None:
    knots = np.ones((20, 5), dtype=bool)
    knots[3, [1, 3]] = False
    knots[7, 4] = False
    groups = joints_by_mask(knots, np.array([0, 1, 2, 3, 4]))
    assert [g.tolist() for g in groups] == [[0, 2], [1, 3], [4]]


def test_body_frames_are_the_rotated_body_axes() -> None:
    rng = np.random.default_rng(1)
    n = 20
    psi = rng.uniform(-np.pi, np.pi, n)
    k = to_kinect(skeleton_b(n), psi)
    rows, ok = torso_frame(k)
    assert ok.all()
    assert_allclose(
        rows @ rows.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (n, 3, 3)), atol=1e-12
    )
    assert_allclose(np.linalg.det(rows), 1.0, atol=1e-12)
    # B axes in K: x_B → (−sin ψ, 0, −cos ψ), y_B → (−cos ψ, 0, sin ψ), z_B → (0, 1, 0)
    expected = np.stack([np.c_[-np.sin(psi), np.zeros(n), -np.cos(psi)],
                         np.c_[-np.cos(psi), np.zeros(n), np.sin(psi)],
                         np.tile([0, 1.0, 0], (n, 1))], axis=1)  # fmt: skip
    assert_allclose(rows, expected, atol=1e-12)
    p_rows, p_ok = pelvis_frame(k, pelvis_up="SpineShoulder")
    assert p_ok.all() and np.allclose(p_rows, expected, atol=1e-12)


def test_link_vectors_in_a_pitched_trunk_frame() -> None:
    pitch = Rotation.from_euler("y", 0.4).as_matrix()
    p = skeleton_b(1, trunk_rotation=pitch, upper_arm_L=(1, 0, 0))
    links = link_vectors(to_kinect(p, 0.7))
    assert_allclose(links["upper_arm_L"].vector[0], pitch.T @ np.array([1.0, 0, 0]), atol=1e-12)
    valid = np.ones((1, 25), dtype=bool)
    valid[0, JOINT_INDEX["SpineMid"]] = False
    lost = link_vectors(to_kinect(p), valid)
    assert not lost["upper_arm_L"].ok[0] and np.isnan(lost["thigh_R"].vector).all()
