"""The MuJoCo NAO built from the project's tables matches the tables, nao.md and the URDF."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.physics import build_nao_mjcf
from pipeline.physics.model import joint_qpos_index
from pipeline.robot.kinematics import com_matrix, link_transforms
from pipeline.robot.model import robot_model

LO = np.array([NAO_V5_LIMITS[j][0] for j in NAO_JOINTS])
HI = np.array([NAO_V5_LIMITS[j][1] for j in NAO_JOINTS])
#: nao.md "Independent whole-body CoM values" (torso frame, metres).
NAO_MD_COM = {
    "zero": np.array([0.021179, 0.0, -0.035551]),
    "crouch": np.array([0.026898, 0.0, -0.030882]),
}


@pytest.fixture(scope="module")
def ours():
    return mujoco.MjModel.from_xml_string(build_nao_mjcf(robot_model(), 50.0))


def _pose(mj_model, q: np.ndarray, free: bool = True):
    data = mujoco.MjData(mj_model)
    if free:
        data.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]  # torso at the origin, upright
    for j, adr in joint_qpos_index(mj_model).items():
        if j in NAO_JOINTS:
            data.qpos[adr] = q[NAO_JOINTS.index(j)]
    mujoco.mj_kinematics(mj_model, data)
    mujoco.mj_comPos(mj_model, data)
    return data


def _body(mj_model, data, name: str) -> np.ndarray:
    return data.xpos[mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, name)].copy()


def _com(mj_model, data, root: str) -> np.ndarray:
    return data.subtree_com[mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, root)].copy()


def test_structure_and_mass(ours):
    model = robot_model()
    assert ours.nu == 23 and ours.njnt == 25  # one HipYawPitch motor, free joint + 24 hinges
    assert np.sum(ours.body_mass) == pytest.approx(model.total_mass, abs=1e-9)
    for link in model.links:
        b = mujoco.mj_name2id(ours, mujoco.mjtObj.mjOBJ_BODY, link.name)
        assert ours.body_mass[b] == pytest.approx(link.mass_kg)
        np.testing.assert_allclose(ours.body_ipos[b], link.com_m, atol=1e-12)
    for j in NAO_JOINTS:
        jid = mujoco.mj_name2id(ours, mujoco.mjtObj.mjOBJ_JOINT, j)
        np.testing.assert_allclose(ours.jnt_range[jid], NAO_V5_LIMITS[j], atol=1e-9)
    axis = ours.jnt_axis[mujoco.mj_name2id(ours, mujoco.mjtObj.mjOBJ_JOINT, "LHipYawPitch")]
    np.testing.assert_allclose(axis, [0, 2**-0.5, -(2**-0.5)], atol=1e-9)
    axis = ours.jnt_axis[mujoco.mj_name2id(ours, mujoco.mjtObj.mjOBJ_JOINT, "RHipYawPitch")]
    np.testing.assert_allclose(axis, [0, 2**-0.5, 2**-0.5], atol=1e-9)


@pytest.mark.parametrize("pose", ["zero", "crouch"])
def test_com_matches_tables_and_nao_md(ours, pose):
    q = np.zeros(24)
    if pose == "crouch":
        for s in "LR":
            q[NAO_JOINTS.index(f"{s}HipPitch")] = -0.45
            q[NAO_JOINTS.index(f"{s}KneePitch")] = 0.9
            q[NAO_JOINTS.index(f"{s}AnklePitch")] = -0.45
    com = _com(ours, _pose(ours, q), "torso")
    np.testing.assert_allclose(com, com_matrix(q[None], robot_model())[0], atol=1e-6)
    np.testing.assert_allclose(com, NAO_MD_COM[pose], atol=1e-3)


def test_random_poses_match_forward_kinematics_and_urdf(ours, urdf_mujoco):
    rng = np.random.default_rng(0)
    q = rng.uniform(LO, HI, size=(20, 24))
    q[:, NAO_JOINTS.index("RHipYawPitch")] = q[:, NAO_JOINTS.index("LHipYawPitch")]
    fk = link_transforms(q, robot_model())
    links = ("Head", "LBicep", "r_wrist", "LTibia", "RTibia", "l_ankle", "r_ankle")
    for i in range(len(q)):
        a, b = _pose(ours, q[i]), _pose(urdf_mujoco, q[i], free=False)
        torso_b = _body(urdf_mujoco, b, "torso")
        for link in links:
            np.testing.assert_allclose(_body(ours, a, link), fk[link][i, :3, 3], atol=1e-9)
            np.testing.assert_allclose(
                _body(ours, a, link), _body(urdf_mujoco, b, link) - torso_b, atol=2e-4
            )
        sole = a.site_xpos[mujoco.mj_name2id(ours, mujoco.mjtObj.mjOBJ_SITE, "l_sole")]
        np.testing.assert_allclose(sole, fk["l_sole"][i, :3, 3], atol=1e-9)
        np.testing.assert_allclose(
            _com(ours, a, "torso"), _com(urdf_mujoco, b, "torso") - torso_b, atol=1e-3
        )


def test_urdf_zero_pose_com_agrees(urdf_mujoco):
    data = _pose(urdf_mujoco, np.zeros(24), free=False)
    torso = _body(urdf_mujoco, data, "torso")
    root = mujoco.mj_name2id(urdf_mujoco, mujoco.mjtObj.mjOBJ_BODY, "world")
    com = data.subtree_com[root] - torso
    np.testing.assert_allclose(com, NAO_MD_COM["zero"], atol=1e-3)
