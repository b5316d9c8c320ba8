"""From a motion script to a timed keyframe plan: tempo, idle frames, length rules, sway."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.synth.channels import CH, N_CHANNELS
from pipeline.synth.motions import MotionScript
from pipeline.synth.profiles import keyframe_trajectory, postural_sway
from pipeline.synth.subjects import Subject

DEG = np.pi / 180.0
#: Nominal Kinect v2 frame rate, Hz.
FRAME_RATE_HZ = 30.0
#: Shortest and longest recording, in nominal frames (idle is stretched / all steps
#: are compressed to stay inside).
MIN_FRAMES = 45
MAX_FRAMES = 150
#: Idle time before and after the movement, seconds (uniform) ...
IDLE_S = (0.15, 0.6)
#: ... and sometimes the subject starts or finishes late: with this probability one
#: end's idle is longer by U(LATE_S).
LATE_PROB = 0.12
LATE_S = (0.3, 0.9)
#: Sway amplitude per channel at ``Subject.sway = 1`` (channel units), 3 components each.
SWAY_AMPLITUDE: dict[str, float] = {
    "com_shift_x": 0.004,
    "com_shift_y": 0.03,
    "pelvis_yaw": 0.5 * DEG,
    "trunk_flex": 0.5 * DEG,
    "trunk_lat": 0.4 * DEG,
    "neck_flex": 1.0 * DEG,
    **{f"{s}_sh_elev": 0.8 * DEG for s in "LR"},
    **{f"{s}_sh_plane": 1.5 * DEG for s in "LR"},
    **{f"{s}_elbow": 1.2 * DEG for s in "LR"},
    **{f"{s}_wrist": 2.0 * DEG for s in "LR"},
}
SWAY_FREQUENCY_HZ = (0.1, 0.8)


@dataclass
class MotionPlan:
    """A timed motion: keyframes, per-channel delays and sway.

    Attributes
    ----------
    motion : str
    key_times : ndarray, shape (k,), seconds
    key_values : ndarray, shape (k, N_CHANNELS)
    delays : ndarray, shape (N_CHANNELS,), seconds
    sway_amplitude, sway_frequency, sway_phase : ndarray, shape (N_CHANNELS, 3)
    duration : float, seconds
    n_frames : int
        Nominal frame count ``round(duration · 30) + 1``.
    planted : (bool, bool)
    movement : (float, float)
        Start and end of the movement (after / before the idle frames), seconds.
    amplitude : float
        The repetition's amplitude factor (``MotionScript.amplitude``).
    half_hearted : bool
        ``MotionScript.half_hearted``.
    """

    motion: str
    key_times: np.ndarray
    key_values: np.ndarray
    delays: np.ndarray
    sway_amplitude: np.ndarray
    sway_frequency: np.ndarray
    sway_phase: np.ndarray
    duration: float
    n_frames: int
    planted: tuple[bool, bool]
    movement: tuple[float, float]
    amplitude: float = 1.0
    half_hearted: bool = False

    def channels(self, t: np.ndarray, sway: bool = True) -> np.ndarray:
        """Channel values at times ``t`` (s), shape (n, N_CHANNELS)."""
        ch = keyframe_trajectory(self.key_times, self.key_values, t, self.delays)
        if sway:
            ch += postural_sway(t, self.sway_amplitude, self.sway_frequency, self.sway_phase)
        return ch


def _step_timing(
    script: MotionScript,
    subject: Subject,
    rng: np.random.Generator,
    frame_rate_hz: float,
    min_frames: int,
    max_frames: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Step durations (tempo applied) and the idle time before and after, seconds.

    Returns
    -------
    durations : numpy.ndarray, shape (n_steps,)
    idle : numpy.ndarray, shape (2,)
        Lengthened to reach ``min_frames``; both compressed to stay within ``max_frames``.
    """
    tempo = subject.tempo * float(np.clip(rng.normal(1.0, 0.06), 0.85, 1.15))
    durations = np.array([step.duration for step in script.steps]) * tempo
    idle = rng.uniform(*IDLE_S, size=2)
    if rng.random() < LATE_PROB:
        idle[int(rng.integers(2))] += rng.uniform(*LATE_S)
    dt = 1.0 / frame_rate_hz
    total = durations.sum() + idle.sum()
    if total < (min_frames - 1) * dt:
        idle += 0.5 * ((min_frames - 1) * dt - total) + 1e-6
    elif total > (max_frames - 1) * dt:
        f = ((max_frames - 1) * dt - 1e-6) / total
        durations, idle = durations * f, idle * f
    return durations, idle


def _sway(subject: Subject, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Postural sway: amplitude (radians or metres), frequency (Hz), phase, each (N_CHANNELS, 3)."""
    amp = np.zeros((N_CHANNELS, 3))
    for name, a in SWAY_AMPLITUDE.items():
        amp[CH[name]] = a * subject.sway * rng.uniform(0.3, 1.0, 3) / np.sqrt(3.0)
    freq = rng.uniform(*SWAY_FREQUENCY_HZ, size=(N_CHANNELS, 3))
    phase = rng.uniform(0.0, 2 * np.pi, size=(N_CHANNELS, 3))
    return amp, freq, phase


def plan_motion(
    script: MotionScript,
    subject: Subject,
    rng: np.random.Generator,
    frame_rate_hz: float = FRAME_RATE_HZ,
    min_frames: int = MIN_FRAMES,
    max_frames: int = MAX_FRAMES,
) -> MotionPlan:
    """Time a motion script for one repetition.

    Step durations are multiplied by the subject's tempo and a repetition factor
    N(1, 0.06); idle time U(0.15, 0.6) s is added before and after (now and then
    more: ``LATE_PROB``, ``LATE_S``). A plan shorter than
    ``min_frames`` gets longer idle; one longer than ``max_frames`` is compressed.

    Parameters
    ----------
    script : MotionScript
    subject : Subject
    rng : numpy.random.Generator
        The repetition's stream.
    frame_rate_hz : float
    min_frames, max_frames : int

    Returns
    -------
    MotionPlan
    """
    durations, idle = _step_timing(script, subject, rng, frame_rate_hz, min_frames, max_frames)
    values = np.tile(subject.rest, (len(script.steps) + 3, 1))
    for k, step in enumerate(script.steps):
        for name, v in step.pose.items():
            values[k + 2, CH[name]] = v
    times = np.concatenate([[0.0, idle[0]], idle[0] + np.cumsum(durations), [0.0]])
    times[-1] = times[-2] + idle[1]
    duration = float(times[-1])
    n_frames = int(round(duration * frame_rate_hz)) + 1
    delays = np.zeros(N_CHANNELS)
    for name, d in script.delays.items():
        delays[CH[name]] = d
    amp, freq, phase = _sway(subject, rng)
    return MotionPlan(
        motion=script.motion,
        key_times=times,
        key_values=values,
        delays=delays,
        sway_amplitude=amp,
        sway_frequency=freq,
        sway_phase=phase,
        duration=duration,
        n_frames=n_frames,
        planted=script.planted,
        movement=(float(idle[0]), float(times[-2])),
        amplitude=script.amplitude,
        half_hearted=script.half_hearted,
    )
