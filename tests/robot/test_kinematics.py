"""Forward kinematics and whole-body CoM against Pinocchio on the V5.0 URDF and nao.md."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS
from pipeline.robot import (
    com_ground_projection,
    com_in_sole_frame,
    link_transforms,
    robot_model,
    sole_transforms,
    whole_body_com,
)
from pipeline.robot.kinematics import dh_transform, link_rotations_fixed
from tests.robot.conftest import random_angles

# reference/nao.md, "Independent whole-body CoM values" (Pinocchio, MuJoCo, PyBullet)
ZERO_POSE_COM = (0.021179, 0.0, -0.035551)
CROUCH_COM = (0.026898, 0.0, -0.030882)


def test_com_matches_pinocchio_on_random_configurations(pinocchio_nao) -> None:
    q = random_angles(np.random.default_rng(0), 200)
    mine = whole_body_com(q)
    ref = pinocchio_nao.com(q)
    assert mine.shape == (200, 3) and mine.dtype == np.float64
    assert np.abs(mine - ref).max() <= 1e-4  # 0.1 mm
    # the URDF's extra 2 mg sensor/finger bodies are the whole difference
    assert np.abs(mine - ref).max() < 5e-6


def test_every_link_frame_and_both_soles_match_the_urdf(pinocchio_nao) -> None:
    q = random_angles(np.random.default_rng(1), 25)
    model = robot_model().with_dims(foot_height=0.04511)  # the URDF's foot height
    frames = link_transforms(q, model)
    names = [link.name for link in model.links] + ["l_sole", "r_sole", "l_hand"]
    for name in names:
        urdf = "l_gripper" if name == "l_hand" else name
        ref = np.stack([pinocchio_nao.frame(a, urdf) for a in q])
        assert_allclose(frames[name], ref, atol=1e-12, err_msg=name)
    # the URDF's right hand offset is 12.13 mm (left: 12.31 mm): a URDF asymmetry
    ref = np.stack([pinocchio_nao.frame(a, "r_gripper") for a in q])
    assert np.abs(frames["r_hand"][:, :3, 3] - ref[:, :3, 3]).max() == pytest.approx(
        0.00018, abs=1e-5
    )


def test_reference_com_values_of_nao_md() -> None:
    assert_allclose(whole_body_com(np.zeros(24)), [ZERO_POSE_COM], atol=1e-5)
    crouch = {f"{s}{j}": [v] for s in "LR" for j, v in
              (("HipPitch", -0.45), ("KneePitch", 0.9), ("AnklePitch", -0.45))}  # fmt: skip
    assert_allclose(whole_body_com(crouch), [CROUCH_COM], atol=1e-5)


def test_verbatim_table_ii_would_move_the_com() -> None:
    """The two typos move the CoM ~13 mm sideways and ~22 mm forward (nao.md)."""
    from dataclasses import replace

    from pipeline.robot.model import PAPER_TABLE_II

    model = robot_model()
    verbatim = tuple(
        replace(link, mass_kg=row[1], com_m=row[2:])
        for link, row in zip(model.links, PAPER_TABLE_II, strict=True)
    )
    bad = replace(model, links=verbatim)
    shift = whole_body_com(np.zeros(24), bad)[0] - whole_body_com(np.zeros(24), model)[0]
    assert abs(shift[1]) == pytest.approx(0.013, abs=0.002)
    assert shift[0] == pytest.approx(0.022, abs=0.003)


def test_dh_transform_is_the_papers_matrix() -> None:
    rng = np.random.default_rng(0)
    a, alpha, d = 0.03, -0.7, 0.05
    theta = rng.uniform(-3, 3, 5)

    def rot_x(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rot_z(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def trans(x, y, z):
        T = np.eye(4)
        T[:3, 3] = (x, y, z)
        return T

    expected = np.stack([rot_x(alpha) @ trans(a, 0, 0) @ rot_z(t) @ trans(0, 0, d) for t in theta])
    assert_allclose(dh_transform(a, alpha, d, theta), expected, atol=1e-15)


def test_fixed_rotation_of_the_left_thigh_is_the_one_in_nao_md() -> None:
    fix = link_rotations_fixed(robot_model())["LThigh"]
    # nao.md: at the zero pose R_DHᵀ·R_link = [[0,0,1],[1,0,0],[0,1,0]] for the left thigh
    assert_allclose(fix, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-12)


def test_zero_pose_geometry() -> None:
    soles = sole_transforms(np.zeros(24))[0]
    leg = 0.085 + 0.1 + 0.1029 + 0.04519
    assert_allclose(soles[0, :3, 3], [0, 0.05, -leg], atol=1e-12)
    assert_allclose(soles[1, :3, 3], [0, -0.05, -leg], atol=1e-12)
    assert_allclose(soles[:, :3, :3], np.stack([np.eye(3)] * 2), atol=1e-12)
    c = com_in_sole_frame(np.zeros(24), "left")
    assert_allclose(c, [[ZERO_POSE_COM[0], -0.05, leg + ZERO_POSE_COM[2]]], atol=1e-5)
    assert_allclose(
        com_ground_projection(np.zeros(24), "right"), [[ZERO_POSE_COM[0], 0.05]], atol=1e-5
    )


def test_angle_inputs_dataframe_mapping_array_agree() -> None:
    rng = np.random.default_rng(2)
    q = random_angles(rng, 7)
    df = pd.DataFrame(q, columns=list(NAO_JOINTS)).astype(np.float32)
    df.insert(0, "recording_id", "r")
    df.insert(1, "time_s", np.arange(7) / 30)
    q32 = q.astype(np.float32).astype(np.float64)
    assert_allclose(whole_body_com(df), whole_body_com(q32), atol=1e-12)
    assert_allclose(
        whole_body_com({n: q32[:, i] for i, n in enumerate(NAO_JOINTS)}), whole_body_com(q32)
    )
    # absent joints are 0
    only = {"LHipPitch": q[:, NAO_JOINTS.index("LHipPitch")]}
    full = np.zeros_like(q)
    full[:, NAO_JOINTS.index("LHipPitch")] = only["LHipPitch"]
    assert_allclose(whole_body_com(only), whole_body_com(full))
    assert_allclose(whole_body_com(pd.DataFrame(only)), whole_body_com(full))


@pytest.mark.parametrize(
    "bad",
    [
        {"LHipPich": [0.1]},
        {"LHipPitch": [0.1, 0.2], "RHipPitch": [0.1]},
        {"LHipPitch": [np.nan]},
        np.zeros((3, 23)),
    ],
)
def test_bad_angle_inputs_raise_a_data_contract_error(bad) -> None:
    with pytest.raises(DataContractError):
        whole_body_com(bad)


def test_non_numeric_column_is_rejected() -> None:
    with pytest.raises(DataContractError, match="LHipPitch"):
        whole_body_com(pd.DataFrame({"LHipPitch": ["a", "b"]}))


def test_long_inputs_are_chunked_consistently() -> None:
    q = random_angles(np.random.default_rng(3), 40_000)
    full = whole_body_com(q)
    assert_allclose(full[::997], whole_body_com(q[::997]), atol=1e-15)


def test_horner_com_equals_the_sum_over_link_frames() -> None:
    """Eq. (1) literally: Σ m_i · (link frame_i · local CoM_i) / M over link_transforms."""
    model = robot_model()
    q = random_angles(np.random.default_rng(4), 50)
    frames = link_transforms(q, model)
    total = np.zeros((50, 3))
    for link in model.links:
        T = frames[link.name]
        total += link.mass_kg * (T[:, :3, :3] @ np.asarray(link.com_m) + T[:, :3, 3])
    assert_allclose(whole_body_com(q, model), total / model.total_mass, atol=1e-15)
