"""Exports and their parsers: round trips and each format's rules."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.library.exports import (
    NAOQI_JOINTS,
    WEBOTS_MAX_LINE_CHARS,
    export_entry,
    library_trajectory,
    motion_slug,
    naoqi_payload,
    webots_motion_text,
    write_naoqi_json,
    write_ros_trajectory,
    write_trajectory_parquet,
    write_webots_motion,
)
from pipeline.library.parsers import (
    read_naoqi_json,
    read_ros_trajectory,
    read_trajectory_parquet,
    read_webots_motion,
)


def random_angles(n: int, seed: int = 0, t0: float = 0.0, rate: float = 30.0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    lo = np.array([NAO_V5_LIMITS[j][0] for j in NAO_JOINTS])
    hi = np.array([NAO_V5_LIMITS[j][1] for j in NAO_JOINTS])
    df = pd.DataFrame(rng.uniform(lo, hi, size=(n, len(NAO_JOINTS))), columns=list(NAO_JOINTS))
    df.insert(0, "time_s", t0 + np.arange(n) / rate)
    return df


@pytest.fixture
def traj() -> pd.DataFrame:
    return library_trajectory(random_angles(50))


def test_library_trajectory_layout_and_one_hip_motor():
    raw = random_angles(5)
    traj = library_trajectory(raw)
    assert list(traj.columns) == ["time_s", *NAO_JOINTS]
    assert traj["time_s"].dtype == np.float64
    assert all(traj[j].dtype == np.float32 for j in NAO_JOINTS)
    assert_array_equal(traj["RHipYawPitch"], traj["LHipYawPitch"])
    assert_allclose(traj["LHipYawPitch"], raw["LHipYawPitch"], atol=1e-7)
    assert_allclose(traj["HeadPitch"], raw["HeadPitch"], atol=1e-7)


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda d: d.drop(columns=["RAnkleRoll"]), "RAnkleRoll"),
        (lambda d: d.assign(HeadYaw=np.nan), "NaN"),
        (lambda d: d.assign(time_s=0.0), "strictly increasing"),
        (lambda d: d.drop(columns=["time_s"]), "time_s"),
    ],
)
def test_library_trajectory_rejects_bad_input(mutate, match):
    with pytest.raises(DataContractError, match=match):
        library_trajectory(mutate(random_angles(4)))


def test_parquet_round_trip_exact(tmp_path, traj):
    path = write_trajectory_parquet(tmp_path / "t.parquet", traj, {"motion": "wave"})
    back = read_trajectory_parquet(path)
    pd.testing.assert_frame_equal(back, traj)
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind


def test_naoqi_round_trip_and_rules(tmp_path, traj):
    """Times are the trajectory's own; the t = 0 keyframe (StandInit) is left out (NAOqi: > 0)."""
    path = write_naoqi_json(tmp_path / "naoqi.json", traj)
    raw = json.loads(path.read_text())
    assert set(raw) == {"names", "angleLists", "timeLists", "isAbsolute"}
    assert raw["isAbsolute"] is True
    assert raw["names"] == list(NAOQI_JOINTS) and "RHipYawPitch" not in raw["names"]
    assert len(raw["angleLists"]) == len(raw["timeLists"]) == len(NAOQI_JOINTS) == 23
    back = read_naoqi_json(path)
    times = back["time_s"].to_numpy()
    assert times[0] == pytest.approx(1 / 30, abs=1e-6) and np.all(np.diff(times) > 0)
    assert_allclose(times, traj["time_s"].iloc[1:], atol=1e-6)
    for j in NAOQI_JOINTS:
        assert_allclose(back[j], traj[j].iloc[1:], atol=1e-6)


def test_naoqi_offset_and_bad_offsets(traj):
    shifted = naoqi_payload(traj, lead_in_s=0.5)
    assert shifted["timeLists"][0][0] == pytest.approx(0.5)  # the t = 0 row kept, at 0.5 s
    assert len(shifted["timeLists"][0]) == len(traj)
    with pytest.raises(ValueError):
        naoqi_payload(traj, lead_in_s=-0.1)
    with pytest.raises(DataContractError, match="after t = 0"):
        naoqi_payload(traj.iloc[:1])


def test_webots_round_trip_and_rules(tmp_path, traj):
    path = write_webots_motion(tmp_path / "wave.motion", traj)
    lines = path.read_text().splitlines()
    assert lines[0] == "#WEBOTS_MOTION,V1.0," + ",".join(NAO_JOINTS)
    assert lines[1].startswith("00:00:000,Pose1,")
    assert lines[2].startswith("00:00:033,Pose2,")
    assert all(len(line) < 4096 for line in lines)
    back = read_webots_motion(path)
    assert list(back.columns) == ["time_s", "pose", *NAO_JOINTS]
    assert np.all(np.diff(back["time_s"]) > 0)
    assert_allclose(back["time_s"], np.round(traj["time_s"] * 1000) / 1000)
    for j in NAO_JOINTS:
        assert_allclose(back[j], traj[j], atol=1e-6)


def test_webots_drops_frames_that_collide_at_millisecond_resolution():
    base = random_angles(6)
    base["time_s"] = [0.0, 0.0004, 0.0011, 0.0014, 0.0016, 0.0031]  # ms: 0, 0, 1, 1, 2, 3
    traj = library_trajectory(base)
    lines = webots_motion_text(traj).splitlines()[1:]
    assert [line.split(",")[0] for line in lines] == [
        "00:00:000",
        "00:00:001",
        "00:00:002",
        "00:00:003",
    ]
    assert [line.split(",")[1] for line in lines] == ["Pose1", "Pose2", "Pose3", "Pose4"]
    # The first frame of each colliding group is the one kept.
    assert float(lines[1].split(",")[2]) == pytest.approx(float(traj["HeadYaw"].iloc[2]), abs=1e-6)


def test_webots_minutes_field(tmp_path):
    base = random_angles(3)
    base["time_s"] = [0.0, 65.25, 3600.0]
    path = write_webots_motion(tmp_path / "long.motion", library_trajectory(base))
    times = [line.split(",")[0] for line in path.read_text().splitlines()[1:]]
    assert times == ["00:00:000", "01:05:250", "60:00:000"]
    assert_allclose(read_webots_motion(path)["time_s"], [0.0, 65.25, 3600.0])


def test_webots_line_length_limit():
    names = tuple(f"Joint{k:04d}" for k in range(500))  # 10 characters per joint
    wide = pd.DataFrame(np.zeros((2, 500)), columns=list(names))
    wide.insert(0, "time_s", [0.0, 0.1])
    with pytest.raises(DataContractError, match="characters"):
        webots_motion_text(wide, joints=names)
    assert (
        len(webots_motion_text(wide, joints=names[:300]).splitlines()[0]) <= WEBOTS_MAX_LINE_CHARS
    )


@pytest.mark.parametrize(
    "text, match",
    [
        ("#WEBOTS_MOTION,V2.0,HeadYaw\n00:00:000,Pose1,0.1\n", "version"),
        ("#MOTION,V1.0,HeadYaw\n00:00:000,Pose1,0.1\n", "header"),
        (
            "#WEBOTS_MOTION,V1.0,HeadYaw\n00:00:100,Pose1,0.1\n00:00:100,Pose2,0.2\n",
            "non-increasing",
        ),
        ("#WEBOTS_MOTION,V1.0,HeadYaw,HeadPitch\n00:00:000,Pose1,0.1\n", "values"),
        ("#WEBOTS_MOTION,V1.0,HeadYaw\n0.5,Pose1,0.1\n", "time"),
        ("#WEBOTS_MOTION,V1.0,HeadYaw\n00:00:000,Pose1,abc\n", "non-numeric"),
        ("#WEBOTS_MOTION,V1.0,HeadYaw\n00:00:000,Pose1," + "1" * 5000 + "\n", "characters"),
    ],
)
def test_webots_parser_rejects(tmp_path, text, match):
    path = tmp_path / "bad.motion"
    path.write_text(text)
    with pytest.raises(DataContractError, match=match):
        read_webots_motion(path)


def test_webots_parser_reads_short_times_and_stars(tmp_path):
    path = tmp_path / "ok.motion"
    path.write_text("#WEBOTS_MOTION,V1.0,A,B\n0,P1,0.1,*\n1:500,P2,0.2,0.3\n\n9:9:9,ignored,1,1\n")
    df = read_webots_motion(path)
    assert_allclose(df["time_s"], [0.0, 1.5])
    assert np.isnan(df["B"].iloc[0]) and df["B"].iloc[1] == pytest.approx(0.3)


def test_ros_round_trip_and_rules(tmp_path, traj):
    path = write_ros_trajectory(tmp_path / "ros.json", traj)
    raw = json.loads(path.read_text())
    assert raw["joint_names"] == list(NAO_JOINTS)
    first = raw["points"][0]
    assert set(first) >= {"positions", "time_from_start"}
    assert first["time_from_start"] == {"secs": 0, "nsecs": 0}  # StandInit at t = 0
    t40 = raw["points"][40]["time_from_start"]
    assert (t40["secs"], t40["nsecs"]) == (1, 333_333_333)  # 40/30 s
    back = read_ros_trajectory(path)
    assert np.all(np.diff(back["time_s"]) > 0)
    for j in NAO_JOINTS:
        assert_allclose(back[j], traj[j], atol=1e-6)


def test_json_parsers_reject(tmp_path, traj):
    payload = naoqi_payload(traj)
    payload["timeLists"] = [[0.0] + t[1:] for t in payload["timeLists"]]
    bad = tmp_path / "naoqi.json"
    bad.write_text(json.dumps(payload))
    with pytest.raises(DataContractError, match="> 0"):
        read_naoqi_json(bad)
    payload = naoqi_payload(traj)
    payload["angleLists"][3] = payload["angleLists"][3][:-1]
    bad.write_text(json.dumps(payload))
    with pytest.raises(DataContractError, match="as many angles"):
        read_naoqi_json(bad)
    ros = tmp_path / "ros.json"
    write_ros_trajectory(ros, traj)
    d = json.loads(ros.read_text())
    d["points"][1]["time_from_start"]["nsecs"] = 2_000_000_000
    ros.write_text(json.dumps(d))
    with pytest.raises(DataContractError, match="nsecs"):
        read_ros_trajectory(ros)


def test_export_entry_writes_four_files_with_relative_paths(tmp_path, traj):
    files = export_entry(traj, tmp_path, "jumping_jack")
    assert files == {
        "parquet": "jumping_jack/trajectory.parquet",
        "naoqi": "jumping_jack/naoqi.json",
        "webots": "jumping_jack/jumping_jack.motion",
        "ros": "jumping_jack/ros_trajectory.json",
    }
    assert all((tmp_path / rel).is_file() for rel in files.values())


def test_exports_of_a_retimed_trajectory_share_its_times(tmp_path):
    """Every file carries the retimed trajectory's own times: StandInit at t = 0 first."""
    from pipeline.library.retime import playable_trajectory
    from pipeline.robot import STAND_INIT

    raw = random_angles(20)
    raw[list(NAO_JOINTS)] = raw[list(NAO_JOINTS)].to_numpy() * 0.05
    rt, _ = playable_trajectory(raw)
    files = export_entry(library_trajectory(rt), tmp_path, "m")
    webots = read_webots_motion(tmp_path / files["webots"])
    ros = read_ros_trajectory(tmp_path / files["ros"])
    naoqi = read_naoqi_json(tmp_path / files["naoqi"])
    assert webots["time_s"].iloc[0] == 0.0 and ros["time_s"].iloc[0] == 0.0
    assert_allclose(ros["time_s"], rt["time_s"], atol=1e-9)
    assert_allclose(naoqi["time_s"], rt["time_s"].iloc[1:], atol=1e-6)
    for j in NAO_JOINTS:
        assert webots[j].iloc[0] == pytest.approx(STAND_INIT[j], abs=1e-6)


def test_motion_slug():
    assert motion_slug("Jumping Jack") == "Jumping_Jack"
    assert motion_slug("../etc/passwd") == "etc_passwd"
    assert motion_slug("///") == "motion"
