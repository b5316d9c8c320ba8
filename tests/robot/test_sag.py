"""Static joint torques and the servo-sag compensation (pipeline.robot.sag).

The torques by virtual work are checked against MuJoCo's actuator forces in a settled
single-stance hold (an independent rigid-body solver on the same mass table), and the
compensation against its purpose: a knee raise that tips over at 40 N·m/rad uncompensated
stays up compensated.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.config import Settings
from pipeline.joints import NAO_JOINTS
from pipeline.robot.model import robot_model
from pipeline.robot.posture import stand_init_vector
from pipeline.robot.sag import sag_compensated, static_torques, support_weights

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def knee_raise() -> tuple[np.ndarray, np.ndarray]:
    """The planned-balance frames of a synthetic left knee raise (time_s, q (n, 24))."""
    from pipeline.preprocess.run import preprocess_outputs
    from pipeline.robot import balance_trajectory
    from pipeline.synth.generate import simulate_recording

    rec = simulate_recording(0, 1, "left_knee_raise", 1).recording
    angles = preprocess_outputs(rec).angles.assign(recording_id="x")
    bal = balance_trajectory(angles, Settings().balance)[0]
    return angles["time_s"].to_numpy(), bal[list(NAO_JOINTS)].to_numpy(np.float64)


def _settled_hold(q0: np.ndarray, stiffness: float) -> tuple[np.ndarray, np.ndarray]:
    """Hold ``q0`` 2 s in MuJoCo: the settled angles (24,) and actuator torques (24,)."""
    from pipeline.physics.model import compiled_model, joint_qpos_index
    from pipeline.physics.params import physics_params
    from pipeline.physics.playback import _actuator_columns, _initial_state

    model = robot_model()
    m = compiled_model(stiffness, physics_params(None), None, None, model.version, 1.0)
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, _initial_state(m, q0, model), mujoco.mjtState.mjSTATE_FULLPHYSICS)
    cols = _actuator_columns(m)
    d.ctrl[:] = q0[cols]
    for _ in range(1000):
        mujoco.mj_step(m, d)
    q = q0.copy()
    for j, adr in joint_qpos_index(m).items():
        q[NAO_JOINTS.index(j)] = d.qpos[adr]
    hyp = NAO_JOINTS.index("LHipYawPitch"), NAO_JOINTS.index("RHipYawPitch")
    q[hyp[1]] = q[hyp[0]]
    tau = np.full(len(NAO_JOINTS), np.nan)
    tau[cols] = d.actuator_force
    assert np.abs(d.qvel).max() < 1e-2  # settled
    return q, tau


def test_static_torques_match_mujoco_on_one_leg(knee_raise) -> None:
    _, q = knee_raise
    w = support_weights(q)
    single = np.flatnonzero(w[:, 0] < 1e-9)  # the left foot lifted: all weight on the right
    assert single.size >= 10
    q_hold, tau_sim = _settled_hold(q[single[len(single) // 2]], 300.0)
    w_hold = support_weights(q_hold[None])
    assert w_hold[0].tolist() == [0.0, 1.0]
    tau = static_torques(q_hold[None], w_hold)[0]
    known = np.isfinite(tau_sim)
    assert np.abs(tau_sim[known]).max() > 1.0  # the stance hip roll carries > 1 N·m
    np.testing.assert_allclose(tau[known], tau_sim[known], atol=0.03)  # frictionloss 0.02


def test_compensation_in_a_centred_stance_and_off() -> None:
    stand = stand_init_vector()[None]
    moved = sag_compensated(stand, 100.0) - stand
    chain = [NAO_JOINTS.index(j) for j in NAO_JOINTS if j.endswith(("HipRoll", "AnkleRoll", "HipYawPitch"))]
    assert np.abs(moved[0, chain]).max() < 1e-4  # the closed chain carries a centred stance
    tau = static_torques(stand, support_weights(stand))
    np.testing.assert_allclose(moved, np.where(np.isin(np.arange(24), chain), 0.0, tau / 100.0), atol=1e-9)
    assert 0 < np.abs(moved).max() < np.radians(1.0)  # the pitch joints: under a degree
    q = np.repeat(stand, 3, axis=0)
    assert np.array_equal(sag_compensated(q, 0.0), q)


def test_compensation_keeps_a_knee_raise_up_at_40(knee_raise) -> None:
    from pipeline.library.retime import playable_trajectory
    from pipeline.physics.playback import simulate_playback

    t, q = knee_raise
    bal = pd.DataFrame(q, columns=list(NAO_JOINTS)).assign(time_s=t)
    s = Settings()
    off = s.model_copy(update={"retime": s.retime.model_copy(update={"sag_stiffness_nm_per_rad": 0.0})})
    on_traj = playable_trajectory(bal, s)[0]
    off_traj = playable_trajectory(bal, off)[0]
    moved = np.abs(sag_compensated(q, 100.0) - q).max(axis=0)
    assert 0.02 < moved[NAO_JOINTS.index("RHipRoll")] < 0.1  # radians: the stance hip roll
    assert moved.max() < 0.1
    assert simulate_playback(off_traj, 40.0).fell
    assert not simulate_playback(on_traj, 40.0).fell
