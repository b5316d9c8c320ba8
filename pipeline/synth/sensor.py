"""Kinect v2 sensor artefacts: timing, joint noise, inferred and lost joints, spikes.

Applied to noise-free joint positions in Kinect camera space, on the nominal 30 Hz
frame grid of a recording:

* **Timing**: frame ``i`` is stamped ``i/30 · (1 + drift) + jitter`` (drift
  N(0, ``clock_drift_sd``), jitter N(0, ``timestamp_jitter_ms``)); frames are dropped
  one at a time with probability ``drop_prob`` and in bursts (Poisson
  ``burst_rate`` per recording, ``burst_min_frames``–``burst_max_frames`` long): the
  paper's "breakpoints". The first and last frame are kept.
* **Joint noise**: σ per joint at ``noise_depth_ref_m`` (``JOINT_NOISE_MM``: the spine
  is steadiest, hands, feet, hand tips and thumbs the noisiest), × ``noise_scale``,
  × (depth / ref) ** ``noise_depth_exponent``, × ``noise_depth_axis_factor`` along z.
  Temporally correlated: AR(1) with coefficient ``noise_ar_coef`` per nominal frame;
  a fraction ``noise_shared_fraction`` of the variance is shared by the joints of one
  body part (``NOISE_CLUSTERS``), as a tracker's error moves a whole hand.
* **Inferred joints** (state 1): joints behind the torso as seen from the sensor, joints
  outside the field of view (pulled towards its edge), and random occlusion episodes
  (Poisson ``occlusion_rate``; with probability ``occlusion_far_side_prob`` on the limb
  farther from the sensor), each with a smooth bias of about ``inferred_bias_m`` and
  ``inferred_noise_factor`` × the noise.
* **Not tracked** (state 0): short episodes of a hand tip or thumb (Poisson
  ``untracked_rate``); coordinates NaN.
* **Spikes**: Poisson ``spike_rate`` per recording; one joint jumps by
  ``spike_min_m``–``spike_max_m`` for one or two frames, still reported as tracked.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import lfilter

from pipeline.joints import INFERRED, JOINT_INDEX, KINECT_V2_JOINTS, NOT_TRACKED, TRACKED
from pipeline.synth.camera import FIELD_OF_VIEW_DEG

J = JOINT_INDEX
N_JOINTS = len(KINECT_V2_JOINTS)

#: Noise standard deviation per joint and axis at the reference depth (2.5 m), millimetres.
#: With the default depth scaling this spans about 5 mm (spine at 1.8 m) to 20 mm
#: (thumbs at 3.5 m), the range reported for Kinect v2 skeleton jitter.
JOINT_NOISE_MM: dict[str, float] = {
    "SpineBase": 6.5, "SpineMid": 6.5, "SpineShoulder": 6.5, "Neck": 7.0, "Head": 7.5,
    "ShoulderLeft": 8.0, "ShoulderRight": 8.0, "HipLeft": 8.0, "HipRight": 8.0,
    "ElbowLeft": 9.0, "ElbowRight": 9.0, "KneeLeft": 9.0, "KneeRight": 9.0,
    "WristLeft": 11.0, "WristRight": 11.0, "AnkleLeft": 11.0, "AnkleRight": 11.0,
    "HandLeft": 12.5, "HandRight": 12.5, "FootLeft": 12.5, "FootRight": 12.5,
    "HandTipLeft": 14.0, "HandTipRight": 14.0, "ThumbLeft": 14.0, "ThumbRight": 14.0,
}  # fmt: skip

#: Body parts whose joints share part of their noise.
NOISE_CLUSTERS: dict[str, tuple[str, ...]] = {
    "torso": ("SpineBase", "SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft",
              "ShoulderRight", "HipLeft", "HipRight"),
    "arm_left": ("ElbowLeft",), "arm_right": ("ElbowRight",),
    "hand_left": ("WristLeft", "HandLeft", "HandTipLeft", "ThumbLeft"),
    "hand_right": ("WristRight", "HandRight", "HandTipRight", "ThumbRight"),
    "knee_left": ("KneeLeft",), "knee_right": ("KneeRight",),
    "foot_left": ("AnkleLeft", "FootLeft"), "foot_right": ("AnkleRight", "FootRight"),
}  # fmt: skip

#: Joints an occlusion episode of a limb affects.
LIMB_JOINTS: dict[str, tuple[str, ...]] = {
    "arm": ("Wrist", "Hand", "HandTip", "Thumb"),
    "leg": ("Ankle", "Foot"),
}
#: Joints that can be occluded by the torso (checked geometrically).
ARM_JOINTS: tuple[str, ...] = tuple(
    f"{j}{s}" for s in ("Left", "Right") for j in ("Elbow", "Wrist", "Hand", "HandTip", "Thumb")
)
#: Joints that can be lost (state 0).
LOSABLE_JOINTS: tuple[str, ...] = ("HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight")
#: Relative spike probability per joint (extremities are the usual culprits).
SPIKE_WEIGHT: np.ndarray = np.array(
    [
        3.0 if any(k in j for k in ("Hand", "Thumb", "Foot", "Wrist")) else 1.0
        for j in KINECT_V2_JOINTS
    ]
)


@dataclass(frozen=True)
class SensorModel:
    """Parameters of the Kinect v2 artefact model (see the module docstring)."""

    frame_rate_hz: float = 30.0
    timestamp_jitter_ms: float = 1.5
    clock_drift_sd: float = 0.001
    drop_prob: float = 0.03
    burst_rate: float = 0.5
    burst_min_frames: int = 3
    burst_max_frames: int = 9
    noise_scale: float = 1.0
    noise_depth_ref_m: float = 2.5
    noise_depth_exponent: float = 0.8
    noise_depth_axis_factor: float = 1.15
    noise_ar_coef: float = 0.7
    noise_shared_fraction: float = 0.5
    occlusion_rate: float = 1.0
    occlusion_far_side_prob: float = 0.8
    inferred_bias_m: float = 0.04
    inferred_noise_factor: float = 1.5
    untracked_rate: float = 0.05
    spike_rate: float = 0.3
    spike_min_m: float = 0.03
    spike_max_m: float = 0.10
    torso_occlusion: bool = True
    field_of_view: bool = True

    def to_dict(self) -> dict:
        """Return the fields as a dict (for ``generator.json``)."""
        return asdict(self)


@dataclass
class SensorOutput:
    """What the sensor reports for one recording (nominal frame grid of ``n`` frames).

    Attributes
    ----------
    time_s : ndarray, shape (n,), seconds
        Timestamps of every nominal frame (dropped ones included).
    keep : ndarray, shape (n,), bool
        Frames that were delivered.
    positions : ndarray, shape (n, 25, 3), metres
        Reported joints (NaN where state 0).
    states : ndarray, shape (n, 25), int8
    sigma : ndarray, shape (n, 25, 3), metres
        Noise standard deviation applied.
    noise : ndarray, shape (n, 25, 3), metres
        The noise added (excluding biases and spikes).
    bias : ndarray, shape (n, 25, 3), metres
        Bias of inferred joints.
    spike : ndarray, shape (n, 25), bool
        Samples displaced by a spike.
    """

    time_s: np.ndarray
    keep: np.ndarray
    positions: np.ndarray
    states: np.ndarray
    sigma: np.ndarray
    noise: np.ndarray
    bias: np.ndarray
    spike: np.ndarray


def nominal_times(n_frames: int, frame_rate_hz: float = 30.0) -> np.ndarray:
    """Ideal frame times ``i / frame_rate_hz``, shape (n_frames,), seconds."""
    return np.arange(n_frames) / frame_rate_hz


def sample_frame_times(
    n_frames: int, rng: np.random.Generator, model: SensorModel
) -> tuple[np.ndarray, np.ndarray]:
    """Jittered timestamps and the delivered-frame mask.

    Returns
    -------
    time_s : ndarray, shape (n_frames,), seconds (strictly increasing)
    keep : ndarray, shape (n_frames,), bool
    """
    dt = 1.0 / model.frame_rate_hz
    drift = float(np.clip(rng.normal(0.0, model.clock_drift_sd), -0.01, 0.01))
    jitter = np.clip(
        rng.normal(0.0, model.timestamp_jitter_ms * 1e-3, n_frames), -0.3 * dt, 0.3 * dt
    )
    t = np.arange(n_frames) * dt * (1.0 + drift) + jitter
    t -= t[0]
    keep = rng.random(n_frames) >= model.drop_prob
    for _ in range(int(rng.poisson(model.burst_rate))):
        length = int(rng.integers(model.burst_min_frames, model.burst_max_frames + 1))
        start = int(rng.integers(1, max(2, n_frames - length - 1)))
        keep[start : start + length] = False
    keep[0] = keep[-1] = True
    return t, keep


def _cluster_index() -> np.ndarray:
    idx = np.empty(N_JOINTS, dtype=np.intp)
    for k, joints in enumerate(NOISE_CLUSTERS.values()):
        for j in joints:
            idx[J[j]] = k
    return idx


CLUSTER_OF_JOINT = _cluster_index()
assert sorted(j for js in NOISE_CLUSTERS.values() for j in js) == sorted(KINECT_V2_JOINTS)
SIGMA_REF_M = np.array([JOINT_NOISE_MM[j] for j in KINECT_V2_JOINTS]) * 1e-3


def ar1_unit_noise(rng: np.random.Generator, shape: tuple[int, ...], coef: float) -> np.ndarray:
    """Stationary AR(1) noise with unit variance along axis 0.

    ``x_0 ~ N(0, 1)``, ``x_t = a·x_{t−1} + sqrt(1 − a²)·e_t``.

    Parameters
    ----------
    rng : numpy.random.Generator
    shape : tuple
        ``(n_frames, ...)``.
    coef : float
        Lag-one autocorrelation ``a`` in [0, 1).
    """
    e = rng.standard_normal(shape)
    if coef == 0.0 or shape[0] < 2:
        return e
    x = np.empty_like(e)
    x[0] = e[0]
    x[1:] = lfilter([np.sqrt(1.0 - coef**2)], [1.0, -coef], e[1:], axis=0, zi=coef * e[0][None])[0]
    return x


def noise_sigma(kinect: np.ndarray, model: SensorModel) -> np.ndarray:
    """Noise σ of every sample, shape (n, 25, 3), metres (depth-dependent, z axis larger)."""
    depth = np.maximum(kinect[..., 2], 0.3) / model.noise_depth_ref_m
    sigma = model.noise_scale * SIGMA_REF_M[None, :] * depth**model.noise_depth_exponent
    axis = np.array([1.0, 1.0, model.noise_depth_axis_factor])
    return sigma[..., None] * axis


def correlated_noise(rng: np.random.Generator, n_frames: int, model: SensorModel) -> np.ndarray:
    """Unit-variance joint noise, AR(1) in time, partly shared within body parts, shape (n, 25, 3)."""
    shared = ar1_unit_noise(rng, (n_frames, len(NOISE_CLUSTERS), 3), model.noise_ar_coef)
    own = ar1_unit_noise(rng, (n_frames, N_JOINTS, 3), model.noise_ar_coef)
    c = model.noise_shared_fraction
    return np.sqrt(c) * shared[:, CLUSTER_OF_JOINT] + np.sqrt(1.0 - c) * own


def _smooth_envelope(mask: np.ndarray, ramp: int = 3) -> np.ndarray:
    """Raised-cosine ramps around the True runs of ``mask`` (n, k) → values in [0, 1]."""
    w = np.sin(np.linspace(0, np.pi, 2 * ramp + 1)) ** 2
    w /= w.max()
    m = mask.astype(float)
    padded = np.pad(m, ((ramp, ramp), (0, 0)))
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * ramp + 1, axis=0)
    return np.clip(np.max(windows * w, axis=-1), 0.0, 1.0)


def torso_occlusion(kinect: np.ndarray, radius: float, margin: float = 0.04) -> np.ndarray:
    """Arm joints hidden behind the torso as seen from the sensor.

    Parameters
    ----------
    kinect : ndarray, shape (n, 25, 3), metres, camera space
    radius : float, metres
        Half-width of the torso silhouette.
    margin : float, metres
        How far behind the torso a joint must be.

    Returns
    -------
    ndarray, shape (n, 25), bool
    """
    a, b = kinect[:, J["SpineBase"]], kinect[:, J["SpineShoulder"]]
    idx = np.array([J[j] for j in ARM_JOINTS])
    p = kinect[:, idx]
    # image-plane coordinates (pinhole, metric at the joint's depth)
    pa, pb, pp = a[:, :2] / a[:, 2:], b[:, :2] / b[:, 2:], p[..., :2] / p[..., 2:]
    ab = (pb - pa)[:, None]
    s = np.clip(
        np.sum((pp - pa[:, None]) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0, 1
    )
    closest = pa[:, None] + s[..., None] * ab
    lateral = np.linalg.norm(pp - closest, axis=-1) * p[..., 2]
    torso_z = a[:, None, 2] + s * (b[:, None, 2] - a[:, None, 2])
    hidden = (lateral < radius) & (p[..., 2] > torso_z + margin)
    out = np.zeros(kinect.shape[:2], dtype=bool)
    out[:, idx] = hidden
    return out


def outside_field_of_view(kinect: np.ndarray) -> np.ndarray:
    """Joints outside the Kinect v2 depth field of view, shape (n, 25) bool."""
    tan_h, tan_v = np.tan(np.deg2rad(np.array(FIELD_OF_VIEW_DEG) / 2))
    z = np.maximum(kinect[..., 2], 1e-6)
    return (np.abs(kinect[..., 0] / z) > tan_h) | (np.abs(kinect[..., 1] / z) > tan_v)


def _pull_into_view(kinect: np.ndarray, outside: np.ndarray) -> np.ndarray:
    """Bias (n, 25, 3) moving out-of-view joints half-way back towards the edge (≤ 5 cm)."""
    tan = np.tan(np.deg2rad(np.array(FIELD_OF_VIEW_DEG) / 2))
    z = kinect[..., 2:3]
    lim = tan * z
    xy = kinect[..., :2]
    over = xy - np.clip(xy, -lim, lim)
    bias = np.zeros_like(kinect)
    bias[..., :2] = np.clip(-0.5 * over, -0.05, 0.05)
    return bias * outside[..., None]


def _limb_occlusions(
    kinect_clean: np.ndarray, rng: np.random.Generator, model: SensorModel
) -> tuple[np.ndarray, np.ndarray]:
    """Random occlusion episodes of a limb, mostly the one farther from the sensor.

    Parameters
    ----------
    kinect_clean : numpy.ndarray, shape (n, 25, 3)
        Noise-free joints, metres, camera space.
    rng : numpy.random.Generator
    model : SensorModel
        ``occlusion_rate`` (episodes a recording), ``occlusion_far_side_prob``,
        ``inferred_bias_m``.

    Returns
    -------
    episodes : numpy.ndarray, shape (n, 25), bool
        Frames of each joint inside an episode.
    directions : numpy.ndarray, shape (25, 3)
        Each occluded joint's bias vector, metres.
    """
    n = kinect_clean.shape[0]
    left_far = (
        np.mean(kinect_clean[:, J["ShoulderLeft"], 2] - kinect_clean[:, J["ShoulderRight"], 2]) > 0
    )
    episodes = np.zeros((n, N_JOINTS), dtype=bool)
    ep_dir = np.zeros((N_JOINTS, 3))
    for _ in range(int(rng.poisson(model.occlusion_rate))):
        far = rng.random() < model.occlusion_far_side_prob
        side = "Left" if far == left_far else "Right"
        limb = "arm" if rng.random() < 0.6 else "leg"
        length = int(rng.integers(4, 21))
        start = int(rng.integers(0, max(1, n - length)))
        d = rng.normal(0.0, 1.0, 3)
        d *= rng.uniform(0.5, 1.5) * model.inferred_bias_m / np.linalg.norm(d)
        for j in LIMB_JOINTS[limb]:
            episodes[start : start + length, J[j + side]] = True
            ep_dir[J[j + side]] = d
    return episodes, ep_dir


def _spikes(n: int, rng: np.random.Generator, model: SensorModel) -> tuple[np.ndarray, np.ndarray]:
    """Short single-joint glitches (``spike_rate`` a recording, 1–2 frames each).

    Returns
    -------
    spike : numpy.ndarray, shape (n, 25), bool
    displacement : numpy.ndarray, shape (n, 25, 3)
        Metres, between ``spike_min_m`` and ``spike_max_m`` in length where ``spike``.
    """
    spike = np.zeros((n, N_JOINTS), dtype=bool)
    spike_disp = np.zeros((n, N_JOINTS, 3))
    p_joint = SPIKE_WEIGHT / SPIKE_WEIGHT.sum()
    for _ in range(int(rng.poisson(model.spike_rate))):
        j = int(rng.choice(N_JOINTS, p=p_joint))
        start = int(rng.integers(0, n))
        length = int(rng.integers(1, 3))
        d = rng.normal(0.0, 1.0, 3)
        d *= rng.uniform(model.spike_min_m, model.spike_max_m) / np.linalg.norm(d)
        spike[start : start + length, j] = True
        spike_disp[start : start + length, j] = d
    return spike, spike_disp


def _drop_tracking(states: np.ndarray, rng: np.random.Generator, model: SensorModel) -> None:
    """Mark short runs of a losable joint NOT_TRACKED in ``states`` (n, 25), in place."""
    n = states.shape[0]
    for _ in range(int(rng.poisson(model.untracked_rate))):
        j = J[LOSABLE_JOINTS[int(rng.integers(len(LOSABLE_JOINTS)))]]
        length = int(rng.integers(2, 7))
        start = int(rng.integers(0, max(1, n - length)))
        states[start : start + length, j] = NOT_TRACKED


def apply_sensor_model(
    kinect_clean: np.ndarray,
    rng: np.random.Generator,
    model: SensorModel,
    torso_radius: float = 0.14,
) -> SensorOutput:
    """Turn noise-free joints on the nominal frame grid into what a Kinect v2 reports.

    Parameters
    ----------
    kinect_clean : ndarray, shape (n, 25, 3), metres, camera space
        Noise-free joints at the frame timestamps.
    rng : numpy.random.Generator
    model : SensorModel
    torso_radius : float, metres
        Half-width of the torso silhouette for the occlusion test.

    Returns
    -------
    SensorOutput
        ``time_s`` and ``keep`` are not set here (the caller samples the times first,
        so that the body is evaluated at them); they are filled with zeros / True.
    """
    n = kinect_clean.shape[0]
    inferred = np.zeros((n, N_JOINTS), dtype=bool)
    bias = np.zeros_like(kinect_clean)
    if model.torso_occlusion:
        hidden = torso_occlusion(kinect_clean, torso_radius)
        env = _smooth_envelope(hidden)
        direction = rng.normal(0.0, 1.0, (N_JOINTS, 3))
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        bias += env[..., None] * model.inferred_bias_m * direction
        inferred |= env > 0.3
    if model.field_of_view:
        outside = outside_field_of_view(kinect_clean)
        bias += _pull_into_view(kinect_clean, outside)
        inferred |= outside
    episodes, ep_dir = _limb_occlusions(kinect_clean, rng, model)
    if episodes.any():
        env = _smooth_envelope(episodes)
        bias += env[..., None] * ep_dir[None]
        inferred |= env > 0.3
    sigma = noise_sigma(kinect_clean, model)
    sigma = np.where(inferred[..., None], sigma * model.inferred_noise_factor, sigma)
    noise = sigma * correlated_noise(rng, n, model)
    spike, spike_disp = _spikes(n, rng, model)
    states = np.where(inferred, INFERRED, TRACKED).astype(np.int8)
    _drop_tracking(states, rng, model)
    positions = kinect_clean + bias + noise + spike_disp
    positions[states == NOT_TRACKED] = np.nan
    return SensorOutput(
        time_s=np.zeros(n),
        keep=np.ones(n, dtype=bool),
        positions=positions,
        states=states,
        sigma=sigma,
        noise=noise,
        bias=bias,
        spike=spike,
    )
