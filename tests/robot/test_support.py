"""Sole outlines, support phases, support polygons and stability margins."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial import ConvexHull

from pipeline.joints import NAO_JOINTS
from pipeline.robot import DOUBLE, LEFT, RIGHT, sole_outline, stability_margin, support_phase
from pipeline.robot.kinematics import sole_transforms
from pipeline.robot.support import (
    convex_hull_batch,
    foot_lift_heights,
    polygon_centroid,
    signed_distance_to_polygon,
    support_phase_from_hip_roll,
)
from tests.robot.conftest import random_angles

J = {n: i for i, n in enumerate(NAO_JOINTS)}


def test_sole_outline_matches_nao_md() -> None:
    left = sole_outline("left")
    assert left[:, 0].max() == pytest.approx(0.114) and left[:, 0].min() == pytest.approx(-0.050)
    assert left[:, 1].min() == pytest.approx(-0.038) and left[:, 1].max() == pytest.approx(0.050)
    assert 0.158 <= np.ptp(left[:, 0]) <= 0.166 and np.ptp(left[:, 1]) == pytest.approx(0.088)
    for foot in ("left", "right"):
        pts = sole_outline(foot)
        hull = ConvexHull(pts)
        assert len(hull.vertices) == len(pts)  # convex, no redundant vertex
        assert (
            polygon_centroid(pts[None])[0] @ [0, 1] * (1 if foot == "left" else -1) > 0
        )  # outward
        area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
        assert area2 > 0  # counter-clockwise
    assert_allclose(sole_outline("right")[::-1] * [1, -1], left)


def test_convex_hull_batch_matches_scipy() -> None:
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(300, 20, 2))
    verts, count = convex_hull_batch(pts)
    for i in range(len(pts)):
        ref = ConvexHull(pts[i])
        assert count[i] == len(ref.vertices)
        got = {tuple(v) for v in np.round(verts[i, : count[i]], 12)}
        assert got == {tuple(v) for v in np.round(pts[i, ref.vertices], 12)}
        assert_allclose(
            polygon_centroid(verts[i : i + 1])[0], _scipy_centroid(pts[i], ref), atol=1e-12
        )


def _scipy_centroid(p: np.ndarray, hull: ConvexHull) -> np.ndarray:
    v = p[hull.vertices]
    c = v.mean(axis=0)
    e1, e2 = v - c, np.roll(v, -1, axis=0) - c
    tri_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    tri_centre = (v + np.roll(v, -1, axis=0) + c) / 3
    return (tri_area[:, None] * tri_centre).sum(axis=0) / tri_area.sum()


def test_signed_distance_to_a_square() -> None:
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    pts = np.array([[0.5, 0.5], [0.9, 0.5], [2.0, 0.5], [2.0, 2.0], [-1.0, 0.5], [0.5, -0.25]])
    d = signed_distance_to_polygon(pts, square)
    assert_allclose(d, [0.5, 0.1, -1.0, -np.sqrt(2), -1.0, -0.25])


def test_hip_roll_rule_of_algorithm_2() -> None:
    q = np.zeros((5, 24))
    th = np.radians(2.0)
    q[0, J["RHipRoll"]] = -0.3  # right leg moves sideways: the left balances
    q[1, J["LHipRoll"]] = 0.3  # left leg moves sideways: the right balances
    q[2, J["LHipRoll"]], q[2, J["RHipRoll"]] = 0.3, -0.3  # symmetric straddle
    q[3, J["LHipRoll"]] = th * 0.99
    q[4, J["RHipRoll"]] = -th * 1.01
    assert support_phase_from_hip_roll(q, th).tolist() == [LEFT, RIGHT, DOUBLE, DOUBLE, LEFT]


def test_foot_heights_detect_a_knee_raise() -> None:
    q = np.zeros((3, 24))
    q[1, J["LHipPitch"]], q[1, J["LKneePitch"]], q[1, J["LAnklePitch"]] = -1.0, 1.5, -0.5
    q[2, J["RHipPitch"]], q[2, J["RKneePitch"]], q[2, J["RAnklePitch"]] = -1.0, 1.5, -0.5
    h = foot_lift_heights(sole_transforms(q))
    # lifted foot: the leg's vertical extent shrinks from 202.9 mm to
    # 100 cos(1.0) + 102.9 cos(0.5) mm (flat foot)
    lift = 0.1 + 0.1029 - (0.1 * np.cos(1.0) + 0.1029 * np.cos(0.5))
    assert_allclose(h[0], [0, 0], atol=1e-12)
    assert_allclose(h[1, 0], lift, atol=1e-9)
    assert_allclose(h[2, 1], lift, atol=1e-9)
    assert support_phase(q).tolist() == [DOUBLE, RIGHT, LEFT]
    assert support_phase(q, rule="hip_roll").tolist() == [DOUBLE] * 3


def test_zero_pose_margin_is_the_distance_to_the_heel_edge() -> None:
    # double support, CoM 21.179 mm ahead of the ankles (nao.md): the nearest edge of
    # the hull of both soles is the heel line 50 mm behind the ankles
    assert_allclose(stability_margin(np.zeros(24)), [0.05 + 0.021179], atol=1e-5)
    # on one foot the CoM is 50 mm inside of the left ankle, the inner edge is 38 mm
    assert_allclose(stability_margin(np.zeros(24), phase=np.array([LEFT])), [-0.012], atol=1e-6)
    assert_allclose(stability_margin(np.zeros(24), phase=np.array([RIGHT])), [-0.012], atol=1e-6)


def test_margins_are_vectorised_and_finite_on_random_poses() -> None:
    q = random_angles(np.random.default_rng(0), 500)
    phase = support_phase(q)
    m = stability_margin(q, phase)
    assert m.shape == (500,) and np.isfinite(m).all()
    one = np.array([stability_margin(q[i : i + 1], phase[i : i + 1])[0] for i in range(0, 500, 50)])
    assert_allclose(m[::50], one, atol=1e-15)


def test_debounce_phases_removes_only_safe_flicker() -> None:
    from pipeline.robot.support import debounce_phases

    D, L, R = DOUBLE, LEFT, RIGHT
    phase = np.array(
        [D, L, D, D, L, L, L, D, L, L, L, R, R, D, D, L, L, L, D, L, L, L], dtype=np.int8
    )
    feet = np.full(22, D, dtype=np.int8)
    feet[4] = L
    groups = np.array([0] * 18 + [1] * 4)
    out = debounce_phases(phase, feet, groups, min_frames=3)
    # frame 1 and frames 11-12: short single support that only the hip-roll rule saw →
    # double; frame 7: a one-frame double gap between left stances → left; frames 11-14
    # (4 frames) and frame 18 (first frame of another recording) stay double
    expected = [D, D, D, D, L, L, L, L, L, L, L, D, D, D, D, L, L, L, D, L, L, L]
    assert out.tolist() == expected
    feet[1] = L  # confirmed by the foot heights: kept
    assert debounce_phases(phase, feet, groups, 3)[1] == L
    assert debounce_phases(phase, feet, groups, 1).tolist() == phase.tolist()
