"""WBF / LLF (reference/mapping.md §4) and test T12."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from pipeline.joints import NAO_JOINTS
from pipeline.preprocess.mapping import nao_angles_from_positions
from pipeline.preprocess.similarity import (
    SIMILARITY_LINKS,
    imitation_scores,
    mean_abs_angle_error,
    robot_link_vectors,
    wbf_score,
)
from tests.preprocess.skeletons import skeleton_b, to_kinect
from tests.preprocess.test_mapping_acceptance import MAPPING_MD_LIMITS
from tests.preprocess.test_mapping_roundtrip import chain, random_arm_angles

T_POSE = {"upper_arm_L": (0, 1, 0), "forearm_L": (0, 1, 0),
          "upper_arm_R": (0, -1, 0), "forearm_R": (0, -1, 0)}  # fmt: skip


def test_t12_clamped_t_pose() -> None:
    k = to_kinect(skeleton_b(**T_POSE), 0.3)
    angles = nao_angles_from_positions(k, limits=MAPPING_MD_LIMITS)
    scores = imitation_scores(k, angles)
    assert scores["wbf"][0] == pytest.approx(0.96296, abs=5e-6)
    assert scores["llf"][0] == pytest.approx(0.99753, abs=5e-6)
    errors = np.rad2deg(scores["link_errors_rad"].iloc[0])
    assert_allclose(errors[["upper_arm_L", "upper_arm_R"]], 14.0, atol=1e-3)
    assert_allclose(errors[["forearm_L", "forearm_R"]], 16.0, atol=1e-3)
    links = scores["llf_links"].iloc[0]
    assert_allclose(links[["upper_arm_L", "upper_arm_R"]], 1.0, atol=1e-9)
    assert_allclose(links[["forearm_L", "forearm_R"]], 1 - 2 / 180, atol=1e-6)  # 0.98889
    assert_allclose(links[["head", "thigh_L", "shank_L", "thigh_R", "shank_R"]], 1.0, atol=1e-9)
    # The project's limits (NAO_V5_LIMITS, 4-decimal rounding) give nearly the same scores.
    default = imitation_scores(k, nao_angles_from_positions(k))
    assert default["wbf"][0] == pytest.approx(0.96296, abs=2e-5)


def test_mapped_posture_scored_against_itself_is_one() -> None:
    rng = np.random.default_rng(3)
    n = 50
    a = random_arm_angles(rng, n)
    dirs = {}
    for s in "LR":
        sp, sr, ey, er = (
            a[f"{s}{j}"] for j in ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")
        )
        dirs[f"upper_arm_{s}"] = chain("yz", np.c_[sp, sr]).apply([1.0, 0, 0])
        dirs[f"forearm_{s}"] = chain("yzxz", np.c_[sp, sr, ey, er]).apply([1.0, 0, 0])
    thigh = chain("xy", np.c_[rng.uniform(-0.2, 0.3, n), rng.uniform(-1.2, 0.3, n)]).apply(
        [0, 0, -1.0]
    )
    pose = skeleton_b(
        n,
        thigh_L=thigh,
        shank_L=thigh,
        **dirs,
        head=np.c_[rng.uniform(-0.3, 0.3, n), np.zeros(n), np.ones(n)],
    )
    k = to_kinect(pose, rng.uniform(-1, 1, n))
    angles = nao_angles_from_positions(k, clamp=False)
    scores = imitation_scores(k, angles, reference_angles=angles)
    assert_allclose(scores["wbf"], 1.0, atol=1e-7)
    assert_allclose(scores["llf"], 1.0, atol=1e-7)
    assert scores["wbf_mean"] == pytest.approx(1.0, abs=1e-7)
    assert scores["angle_mae_mean_rad"] == 0.0
    assert set(scores["llf_link_mean"]) == set(SIMILARITY_LINKS)


def test_robot_link_vectors_match_independent_forward_kinematics() -> None:
    rng = np.random.default_rng(4)
    n = 40
    df = pd.DataFrame(rng.uniform(-1.2, 1.2, (n, len(NAO_JOINTS))), columns=list(NAO_JOINTS))
    v = robot_link_vectors(df)
    assert v.shape == (n, 9, 3)
    ex, ez = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    c = df.to_numpy().T
    col = {j: c[i] for i, j in enumerate(NAO_JOINTS)}
    assert_allclose(
        v[:, 0], chain("zy", np.c_[col["HeadYaw"], col["HeadPitch"]]).apply(ez), atol=1e-12
    )
    fore_r = chain("yzxz", np.c_[col["RShoulderPitch"], col["RShoulderRoll"], col["RElbowYaw"],
                                 col["RElbowRoll"]]).apply(ex)  # fmt: skip
    assert_allclose(v[:, 4], fore_r, atol=1e-12)
    n_l = np.array([0, 1, -1]) / np.sqrt(2)
    r_n = Rotation.from_rotvec(col["LHipYawPitch"][:, None] * n_l)
    shank = (r_n * chain("xy", np.c_[col["LHipRoll"], col["LHipPitch"] + col["LKneePitch"]])).apply(
        -ez
    )
    assert_allclose(v[:, 6], shank, atol=1e-12)
    assert_allclose(np.linalg.norm(v, axis=2), 1.0, atol=1e-12)


def test_wbf_of_one_link_error_and_weights() -> None:
    human = np.tile(np.array([0, 0, 1.0]), (1, 9, 1))
    robot = human.copy()
    robot[0, 3] = [np.sin(0.5), 0, np.cos(0.5)]  # one link 0.5 rad off
    assert wbf_score(human, robot)[0] == pytest.approx(1 - 0.5 / np.pi / 9)
    w = np.r_[np.zeros(3), 1.0, np.zeros(5)]
    assert wbf_score(human, robot, w)[0] == pytest.approx(1 - 0.5 / np.pi)


def test_mean_abs_angle_error() -> None:
    a = pd.DataFrame({"LKneePitch": [0.0, 1.0, np.nan], "HeadPitch": [0.1, 0.2, 0.3]})
    b = pd.DataFrame({"LKneePitch": [0.5, 0.5, 0.0], "HeadPitch": [0.1, 0.2, 0.0]})
    got = mean_abs_angle_error(a, b)
    assert got["LKneePitch"] == pytest.approx(0.5)
    assert got["HeadPitch"] == pytest.approx(0.1)


def test_length_mismatch_is_rejected() -> None:
    k = to_kinect(skeleton_b(2))
    with pytest.raises(ValueError, match="frames"):
        imitation_scores(k, nao_angles_from_positions(k).iloc[:1])
