"""Camera placement and the Kinect v2 artefact model."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.joints import INFERRED, NOT_TRACKED, TRACKED
from pipeline.joints import JOINT_INDEX as J
from pipeline.synth.camera import CameraPlacement, floor_normal_kinect, kinect_from_world
from pipeline.synth.generate import simulate_recording
from pipeline.synth.motions import MOTION_NAMES
from pipeline.synth.rotations import rot_z
from pipeline.synth.sensor import (
    SensorModel,
    apply_sensor_model,
    ar1_unit_noise,
    noise_sigma,
    outside_field_of_view,
    torso_occlusion,
)
from tests.synth.helpers import clean


@lru_cache(maxsize=8)
def noisy_batch(noise_scale: float = 1.0, n_subjects: int = 3) -> tuple:
    model = SensorModel(noise_scale=noise_scale)
    return tuple(
        simulate_recording(0, s, m, 1, sensor_model=model)
        for s in range(1, n_subjects + 1)
        for m in MOTION_NAMES
    )


def _torso_forward_z(p: np.ndarray) -> np.ndarray:
    """z of the torso's forward axis x_T in Kinect space (mapping.md §1.3)."""
    z_t = p[:, J["SpineShoulder"]] - p[:, J["SpineMid"]]
    z_t /= np.linalg.norm(z_t, axis=1, keepdims=True)
    side = p[:, J["ShoulderLeft"]] - p[:, J["ShoulderRight"]]
    y_t = side - np.sum(side * z_t, axis=1, keepdims=True) * z_t
    y_t /= np.linalg.norm(y_t, axis=1, keepdims=True)
    return np.cross(y_t, z_t)[:, 2]


def test_world_to_kinect_matches_mapping_md_convention() -> None:
    """mapping.md §7: K = (−p'_y, p'_z, 2.5 − p'_x), p' = Rz(ψ)·p (sensor at floor level there)."""
    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (20, 3))
    for yaw in (0.0, np.deg2rad(30), np.deg2rad(-45)):
        k = kinect_from_world(p, CameraPlacement(2.5, 0.0, 0.0, yaw, 0.0, 0.0))
        q = p @ rot_z(yaw).T
        assert_allclose(k, np.stack([-q[:, 1], q[:, 2], 2.5 - q[:, 0]], axis=1), atol=1e-12)
    k = kinect_from_world(np.array([0.0, 0.0, 0.0]), CameraPlacement(3.0, 0.9, 0.0, 0.0, 0.0, 0.0))
    assert_allclose(k, [0.0, -0.9, 3.0], atol=1e-12)
    down = CameraPlacement(3.0, 0.9, 0.0, 0.0, 0.2, 0.0)
    normal = floor_normal_kinect(down)
    assert (
        normal[1] > 0.95 and normal[2] < 0
    )  # tilted down: the floor's up axis leans to the sensor


@pytest.mark.parametrize("motion", MOTION_NAMES)
def test_subject_faces_the_sensor_unmirrored(motion: str) -> None:
    for subject in (1, 2, 3, 4):
        sim = clean(motion, subject, 1)
        p = sim.recording.positions
        assert (_torso_forward_z(p) < -0.2).all()  # forward = −z: the ingest mirror check passes
        assert (p[:, J["Head"], 1] > p[:, J["SpineBase"], 1]).all()  # +y up
        assert np.median(p[:, J["ShoulderLeft"], 0] - p[:, J["ShoulderRight"], 0]) < 0  # left at −x
        z = p[:, J["SpineBase"], 2]
        assert 1.6 < z.min() and z.max() < 3.7
        assert_allclose(p, kinect_from_world(sim.body.positions, sim.placement))


def test_camera_placements_cover_the_configured_ranges() -> None:
    placements = [clean("bow", s, 1).placement for s in range(1, 13)]
    d = np.array([pl.distance for pl in placements])
    h = np.array([pl.height for pl in placements])
    yaw = np.degrees([pl.user_yaw for pl in placements])
    assert 1.75 <= d.min() and d.max() <= 3.55 and np.ptp(d) > 0.8
    assert 0.6 <= h.min() and h.max() <= 1.2
    assert np.abs(yaw).max() <= 20.0 and np.abs(yaw).max() > 5.0


def test_ar1_noise_has_unit_variance_and_the_set_correlation() -> None:
    x = ar1_unit_noise(np.random.default_rng(0), (4000, 50), 0.7)
    assert x.std() == pytest.approx(1.0, rel=0.05)
    r = np.mean(x[1:] * x[:-1]) / np.mean(x * x)
    assert r == pytest.approx(0.7, abs=0.03)


def _standardised_residuals(sims, model: SensorModel) -> tuple[np.ndarray, np.ndarray]:
    """(noisy − clean) / configured σ for tracked, unbiased, spike-free samples; plus lag-1 pairs."""
    res, pairs = [], []
    for sim in sims:
        out = sim.sensor
        sigma = noise_sigma(sim.kinect_clean, model)
        ok = (out.states == TRACKED) & ~out.spike & (np.abs(out.bias).sum(-1) == 0)
        ok &= sim.keep[:, None]
        u = (np.nan_to_num(out.positions) - sim.kinect_clean) / sigma
        res.append(u[ok])
        both = ok[1:] & ok[:-1]
        pairs.append(np.stack([u[1:][both], u[:-1][both]], axis=-1))
    return np.concatenate(res), np.concatenate(pairs)


@pytest.mark.parametrize("noise_scale", [1.0, 2.0])
def test_noise_matches_the_configured_sigma(noise_scale: float) -> None:
    """Noisy minus clean, divided by the configured σ, has unit spread (within 20 %) on every axis."""
    u, pairs = _standardised_residuals(
        noisy_batch(noise_scale), SensorModel(noise_scale=noise_scale)
    )
    assert u.shape[0] > 10_000
    for axis in range(3):
        assert 0.8 < u[:, axis].std() < 1.2
        assert abs(u[:, axis].mean()) < 0.2
    lag1 = np.mean(pairs[..., 0] * pairs[..., 1]) / np.mean(pairs**2)
    assert lag1 == pytest.approx(SensorModel().noise_ar_coef, abs=0.1)  # temporally correlated


def test_noise_grows_with_depth_and_towards_the_extremities() -> None:
    model = SensorModel()
    near = noise_sigma(np.full((1, 25, 3), [0.0, 0.0, 1.8]), model)[0]
    far = noise_sigma(np.full((1, 25, 3), [0.0, 0.0, 3.5]), model)[0]
    assert (far > near).all()
    assert near[J["HandLeft"], 0] > 1.5 * near[J["SpineMid"], 0]
    assert near[J["FootRight"], 0] > 1.5 * near[J["SpineBase"], 0]
    assert 0.0045 < near[:, :2].min() and far[:, :2].max() < 0.02
    assert (far[:, 2] > far[:, 0]).all()  # depth axis noisier


def test_dropped_frames_and_bursts_and_irregular_timestamps() -> None:
    sims = noisy_batch(1.0)
    gaps, dts, dropped = [], [], 0
    for sim in sims:
        t = sim.recording.time_s
        assert np.all(np.diff(t) > 0)
        assert sim.recording.n_frames == sim.keep.sum() and sim.keep[0] and sim.keep[-1]
        dt = np.diff(t)
        dts.append(dt)
        gaps.append(np.round(dt * 30).astype(int))
        dropped += (~sim.keep).sum()
    dt, gaps = np.concatenate(dts), np.concatenate(gaps)
    assert np.median(dt) == pytest.approx(1 / 30, rel=0.01)
    regular = dt[gaps == 1]
    assert 0.0005 < regular.std() < 0.005  # jitter of a few ms
    assert (gaps == 2).sum() >= 5  # single dropped frames
    assert (gaps >= 4).sum() >= 3  # dropped bursts ("breakpoints")
    share = dropped / sum(s.keep.size for s in sims)
    assert 0.02 < share < 0.12


def test_inferred_joints_are_biased_and_flagged() -> None:
    sims = noisy_batch(1.0)
    inferred = sum(int((s.sensor.states == INFERRED).sum()) for s in sims)
    assert inferred > 50
    bias = np.concatenate(
        [np.linalg.norm(s.sensor.bias, axis=-1)[s.sensor.states == INFERRED] for s in sims]
    )
    assert np.median(bias) > 0.01
    # the far-side limb is occluded more often than the near one
    far = near = 0
    for s in sims:
        left_far = (
            np.mean(
                s.kinect_clean[:, J["ShoulderLeft"], 2] - s.kinect_clean[:, J["ShoulderRight"], 2]
            )
            > 0
        )
        inf = s.sensor.states == INFERRED
        n_left = inf[:, [J["WristLeft"], J["AnkleLeft"]]].sum()
        n_right = inf[:, [J["WristRight"], J["AnkleRight"]]].sum()
        far += n_left if left_far else n_right
        near += n_right if left_far else n_left
    assert far > near


def test_untracked_joints_are_nan_and_spikes_are_modest() -> None:
    sim = clean("squat", 1, 1)
    model = SensorModel(untracked_rate=5.0, spike_rate=5.0)
    out = apply_sensor_model(sim.kinect_clean, np.random.default_rng(0), model)
    lost = out.states == NOT_TRACKED
    assert lost.any() and np.isnan(out.positions[lost]).all()
    assert np.isfinite(out.positions[~lost]).all()
    assert out.spike.any()
    jump = np.linalg.norm(out.positions - sim.kinect_clean - out.noise - out.bias, axis=-1)[
        out.spike & ~lost
    ]
    assert (jump >= model.spike_min_m - 1e-9).all() and (jump <= model.spike_max_m + 1e-9).all()
    again = apply_sensor_model(sim.kinect_clean, np.random.default_rng(0), model)
    assert_allclose(again.positions, out.positions, equal_nan=True)


def test_torso_occlusion_and_field_of_view() -> None:
    p = np.zeros((2, 25, 3))
    p[:, :, 2] = 2.5
    p[:, J["SpineBase"], 1], p[:, J["SpineShoulder"], 1] = -0.2, 0.3
    p[0, J["HandLeft"]] = [0.02, 0.0, 2.7]  # behind the torso
    p[1, J["HandLeft"]] = [0.02, 0.0, 2.3]  # in front of it
    hidden = torso_occlusion(p, radius=0.14)
    assert hidden[0, J["HandLeft"]] and not hidden[1, J["HandLeft"]]
    p[0, J["Head"]] = [0.0, 1.6, 2.5]  # above a 60° vertical field of view at 2.5 m
    out = outside_field_of_view(p)
    assert out[0, J["Head"]] and not out[1, J["Head"]]
