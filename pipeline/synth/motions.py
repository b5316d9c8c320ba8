"""The ten whole-body motions, as keyframed postures in joint space.

Each motion is a function ``(subject, style_rng, rep_rng) -> MotionScript``. The
``style_rng`` stream is the same for every repetition of a subject's motion (her way
of doing it: how high, in which plane, arms where); ``rep_rng`` varies per repetition
(a few per cent of amplitude, a few degrees, the timing). A script is a list of
steps; each step moves, by a minimum-jerk profile, from the previous posture to a new
one (channels not named stay at the subject's rest posture). Idle frames before and
after are added by :func:`pipeline.synth.keyframes.plan_motion`.

Pairs that people confuse are kept close on purpose: a leg raised to the side and a
knee raised share the weight shift onto the right leg and overlap at their low ends
(a side raise with some hip flexion, a low knee raise with the knee turned out);
``arms_side_raise`` and ``arms_side_left_leg_side`` differ only by a sometimes small
leg abduction.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pipeline.synth.channels import CH
from pipeline.synth.subjects import Subject

DEG = np.pi / 180.0
#: Probability that a repetition is half-hearted, and its amplitude factor (uniform).
SLOPPY_PROB = 0.05
SLOPPY_SCALE = (0.6, 0.8)
#: Share of the amplitude factor applied to arm raises aimed at a target (horizontal, overhead).
TARGET_GAIN = 0.5


@dataclass
class Step:
    """Move to ``pose`` (channel → value; others at rest) in ``duration`` seconds."""

    duration: float
    pose: dict[str, float]


@dataclass
class MotionScript:
    """A motion as steps from the rest posture.

    Attributes
    ----------
    motion : str
    steps : list of Step
    planted : (bool, bool)
        Whether the left / right foot stays on the floor throughout.
    delays : dict
        Per-channel time shifts, seconds (left and right arms not exactly together).
    amplitude : float
        This repetition's amplitude factor (subject × repetition).
    half_hearted : bool
        A half-hearted repetition (probability ``SLOPPY_PROB``, amplitude × ``SLOPPY_SCALE``).
    """

    motion: str
    steps: list[Step]
    planted: tuple[bool, bool] = (True, True)
    delays: dict[str, float] = field(default_factory=dict)
    amplitude: float = 1.0
    half_hearted: bool = False


class _Style:
    """Sampling helpers: degrees in, radians out; amplitude and asymmetry applied."""

    def __init__(
        self, subject: Subject, style: np.random.Generator, rep: np.random.Generator
    ) -> None:
        self.subject, self.style, self.rep = subject, style, rep
        self.amp = subject.amplitude * float(rep.normal(1.0, 0.06))
        self.half_hearted = bool(rep.random() < SLOPPY_PROB)
        if self.half_hearted:
            self.amp *= float(rep.uniform(*SLOPPY_SCALE))

    def s_uniform(self, lo: float, hi: float) -> float:
        """Subject-level choice in [lo, hi] degrees (same every repetition), radians."""
        return float(self.style.uniform(lo, hi)) * DEG

    def s_normal(self, mu: float, sd: float) -> float:
        """Subject-level normal choice (degrees, truncated at ±2 sd), radians."""
        return float(mu + sd * np.clip(self.style.standard_normal(), -2.0, 2.0)) * DEG

    def vary(self, value: float, sd_deg: float = 3.0) -> float:
        """Return a repetition's version of a subject-level angle (radians)."""
        return value + float(self.rep.normal(0.0, sd_deg)) * DEG

    def scaled(
        self, value: float, side: str | None = None, sd_deg: float = 3.0, gain: float = 1.0
    ) -> float:
        """Amplitude-scaled (subject × repetition, with left/right asymmetry) angle.

        ``gain`` < 1 damps the amplitude factor for movements aimed at a target
        (arms "to the horizontal").
        """
        a = 1.0 + gain * (self.amp - 1.0)
        if side == "L":
            a *= 1.0 + self.subject.asymmetry
        elif side == "R":
            a *= 1.0 - self.subject.asymmetry
        return self.vary(value * a, sd_deg)

    def duration(self, lo: float, hi: float) -> float:
        return float(self.rep.uniform(lo, hi))

    def choice(self, options: dict[str, float]) -> str:
        names = list(options)
        p = np.array([options[k] for k in names], dtype=float)
        return names[int(self.style.choice(len(names), p=p / p.sum()))]

    def arm_delays(self) -> dict[str, float]:
        lag = float(self.rep.normal(0.0, 0.04))
        return {f"R_{d}": lag for d in ("sh_elev", "sh_plane", "sh_rot", "elbow", "wrist")}

    def hold_and_return(
        self,
        name: str,
        pose: dict[str, float],
        move_s: tuple[float, float],
        hold_s: tuple[float, float],
    ) -> MotionScript:
        """Go to ``pose``, hold it, return to rest; the right arm lags (:meth:`arm_delays`).

        ``move_s`` bounds the duration of the way there and of the way back, ``hold_s``
        that of the hold (seconds, drawn per repetition in that order).
        """
        steps = [
            Step(self.duration(*move_s), pose),
            Step(self.duration(*hold_s), pose),
            Step(self.duration(*move_s), {}),
        ]
        return MotionScript(
            name,
            steps,
            delays=self.arm_delays(),
            amplitude=self.amp,
            half_hearted=self.half_hearted,
        )


def _arm(
    side: str, elev: float, plane: float, rot: float = 0.0, elbow: float = 0.1, wrist: float = 0.0
) -> dict:
    return {
        f"{side}_sh_elev": elev,
        f"{side}_sh_plane": plane,
        f"{side}_sh_rot": rot,
        f"{side}_elbow": elbow,
        f"{side}_wrist": wrist,
    }


def _both_arms_side(st: _Style) -> dict:
    elev = st.s_normal(90.0, 7.0)
    plane = st.s_uniform(60.0, 98.0)
    elbow = st.s_uniform(3.0, 25.0)
    rot = st.s_normal(5.0, 10.0)
    pose: dict[str, float] = {}
    for side in "LR":
        pose |= _arm(
            side,
            st.scaled(elev, side, gain=TARGET_GAIN),
            st.vary(plane, 4.0),
            st.vary(rot),
            max(st.vary(elbow), 0.0),
        )
    return pose


def _balance_arms(st: _Style) -> dict:
    """Arm posture while standing on one leg: relaxed, held out for balance, or hands on hips."""
    kind = st.choice({"relaxed": 0.45, "out": 0.35, "hips": 0.2})
    pose: dict[str, float] = {}
    if kind == "relaxed":
        elev, plane, rot, elbow = (
            st.s_uniform(8, 22),
            st.s_uniform(60, 95),
            0.0,
            st.s_uniform(10, 30),
        )
    elif kind == "out":
        elev, plane, rot, elbow = (
            st.s_uniform(25, 55),
            st.s_uniform(70, 100),
            0.0,
            st.s_uniform(5, 25),
        )
    else:
        elev, plane, rot, elbow = (
            st.s_uniform(35, 50),
            st.s_uniform(95, 115),
            -st.s_uniform(20, 45),
            st.s_uniform(95, 120),
        )
    for side in "LR":
        pose |= _arm(side, st.vary(elev), st.vary(plane), st.vary(rot), max(st.vary(elbow), 0.0))
    return pose


def arms_side_raise(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Both arms raised sideways to the horizontal, held, lowered."""
    st = _Style(subject, style, rep)
    up = _both_arms_side(st)
    up["trunk_flex"] = subject.rest[CH["trunk_flex"]] + st.s_normal(-1.0, 2.0)
    up["com_shift_y"] = float(rep.normal(0.0, 0.1))
    return st.hold_and_return("arms_side_raise", up, (0.51, 0.74), (0.2, 0.55))


def arms_front_raise(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Both arms raised forward to the horizontal, held, lowered."""
    st = _Style(subject, style, rep)
    elev, plane = st.s_normal(89.0, 7.0), st.s_uniform(0.0, 40.0)
    elbow, rot = st.s_uniform(3.0, 15.0), st.s_normal(0.0, 8.0)
    up: dict[str, float] = {"trunk_flex": subject.rest[CH["trunk_flex"]] + st.s_normal(-2.0, 2.0)}
    for side in "LR":
        up |= _arm(
            side,
            st.scaled(elev, side, gain=TARGET_GAIN),
            max(st.vary(plane, 4.0), 0.0),
            st.vary(rot),
            max(st.vary(elbow), 0.0),
        )
    return st.hold_and_return("arms_front_raise", up, (0.51, 0.74), (0.2, 0.55))


def arms_overhead(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Both arms raised above the head (sideways or forward path), held, lowered."""
    st = _Style(subject, style, rep)
    lateral = st.choice({"lateral": 0.5, "frontal": 0.5}) == "lateral"
    plane = st.s_uniform(50.0, 95.0) if lateral else st.s_uniform(5.0, 40.0)
    elev, elbow = st.s_normal(152.0, 10.0), st.s_uniform(5.0, 30.0)
    up: dict[str, float] = {
        "neck_flex": subject.rest[CH["neck_flex"]] - st.s_uniform(0.0, 12.0),
        "trunk_flex": subject.rest[CH["trunk_flex"]] - st.s_uniform(0.0, 5.0),
    }
    for side in "LR":
        e = min(st.scaled(elev, side, 4.0, gain=TARGET_GAIN), 175.0 * DEG)
        up |= _arm(
            side, e, st.vary(plane, 4.0), st.vary(st.s_normal(10.0, 10.0)), max(st.vary(elbow), 0.0)
        )
    return st.hold_and_return("arms_overhead", up, (0.62, 0.86), (0.2, 0.55))


def right_hand_wave(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Right hand raised, forearm up, waved side to side 2–3 times, lowered."""
    st = _Style(subject, style, rep)
    elev = st.scaled(st.s_uniform(95.0, 130.0), "R")
    plane, rot = st.vary(st.s_uniform(55.0, 90.0)), st.vary(st.s_uniform(65.0, 100.0))
    elbow = st.vary(st.s_uniform(55.0, 85.0))
    by_rotation = st.choice({"elbow": 0.7, "rotation": 0.3}) == "rotation"
    swing = st.vary(st.s_uniform(15.0, 30.0), 3.0) * st.amp
    half_period = 0.5 / float(st.style.uniform(1.5, 2.4)) * float(rep.normal(1.0, 0.05))
    n_half = 2 * int(rep.integers(2, 4))
    base = _arm("R", elev, plane, rot, elbow) | {
        "trunk_lat": subject.rest[CH["trunk_lat"]] + st.s_uniform(0.0, 3.0)
    }
    key = "R_sh_rot" if by_rotation else "R_elbow"
    steps = [Step(st.duration(0.43, 0.66), base | {key: base[key] + swing})]
    for k in range(1, n_half):
        steps.append(Step(half_period, base | {key: base[key] + (swing if k % 2 == 0 else -swing)}))
    steps += [Step(0.6 * half_period, base), Step(st.duration(0.43, 0.66), {})]
    return MotionScript("right_hand_wave", steps, amplitude=st.amp, half_hearted=st.half_hearted)


def squat(subject: Subject, style: np.random.Generator, rep: np.random.Generator) -> MotionScript:
    """Squat with heels down: hips back, trunk forward, arms forward / on hips / relaxed."""
    st = _Style(subject, style, rep)
    depth = float(style.uniform(0.24, 0.40)) * st.amp * float(rep.normal(1.0, 0.05))
    down: dict[str, float] = {
        "pelvis_drop": depth * subject.dims.leg_length,
        "pelvis_pitch": st.vary(st.s_uniform(18.0, 35.0) * depth / 0.32),
        "trunk_flex": st.vary(st.s_uniform(5.0, 20.0)),
        "neck_flex": subject.rest[CH["neck_flex"]] - st.s_uniform(5.0, 15.0),
    }
    thorax_pitch = down["pelvis_pitch"] + down["trunk_flex"]
    kind = st.choice({"forward": 0.55, "hips": 0.25, "relaxed": 0.2})
    for side in "LR":
        if kind == "forward":
            arm = _arm(
                side,
                st.scaled(st.s_uniform(75.0, 95.0), side) - thorax_pitch,
                st.vary(st.s_uniform(0.0, 20.0)),
                0.0,
                st.vary(st.s_uniform(5.0, 25.0)),
            )
        elif kind == "hips":
            arm = _arm(
                side,
                st.vary(st.s_uniform(35.0, 50.0)),
                st.vary(st.s_uniform(95.0, 115.0)),
                -st.s_uniform(20.0, 45.0),
                st.vary(st.s_uniform(95.0, 120.0)),
            )
        else:
            arm = _arm(
                side,
                st.vary(st.s_uniform(15.0, 40.0)),
                st.vary(st.s_uniform(0.0, 30.0)),
                0.0,
                st.vary(st.s_uniform(20.0, 50.0)),
            )
        down |= arm
    return st.hold_and_return("squat", down, (0.7, 1.01), (0.12, 0.39))


def bow(subject: Subject, style: np.random.Generator, rep: np.random.Generator) -> MotionScript:
    """Bow from the hips, knees soft, arms hanging (or sliding down the thighs)."""
    st = _Style(subject, style, rep)
    down: dict[str, float] = {
        "pelvis_pitch": st.scaled(st.s_uniform(25.0, 45.0)),
        "trunk_flex": st.vary(st.s_uniform(5.0, 18.0)),
        "pelvis_drop": float(style.uniform(0.005, 0.03)) * subject.dims.leg_length,
        "neck_flex": st.vary(st.s_uniform(-5.0, 20.0)),
    }
    thorax_pitch = down["pelvis_pitch"] + down["trunk_flex"]
    hang = st.choice({"hang": 0.7, "thighs": 0.3}) == "hang"
    frac = float(style.uniform(0.75, 1.0)) if hang else float(style.uniform(0.35, 0.6))
    for side in "LR":
        down |= _arm(
            side,
            st.vary(thorax_pitch * frac),
            st.vary(st.s_uniform(0.0, 15.0)),
            0.0,
            st.vary(st.s_uniform(5.0, 25.0)),
        )
    return st.hold_and_return("bow", down, (0.62, 0.94), (0.23, 0.62))


def _one_leg(
    st: _Style,
    swing: str,
    lift: dict[str, float],
    arms: dict[str, float],
    name: str,
    lean_deg: tuple[float, float],
) -> MotionScript:
    """Shift the weight onto the other leg, lift ``swing``, hold, lower, shift back."""
    sub = st.subject
    s = 1.0 if swing == "L" else -1.0  # the CoM moves towards the stance foot: −s
    shift = {
        "com_shift_y": -s * float(st.rep.uniform(0.92, 1.04)),
        "trunk_lat": sub.rest[CH["trunk_lat"]] - s * st.s_uniform(1.0, 3.0),
    }
    up = shift | arms | {f"{swing}_{k}": v for k, v in lift.items()}
    up["trunk_lat"] = sub.rest[CH["trunk_lat"]] - s * st.vary(st.s_uniform(*lean_deg), 1.5)
    up["pelvis_roll"] = sub.rest[CH["pelvis_roll"]] + s * max(
        st.vary(st.s_uniform(0.0, 5.0), 1.0), 0.0
    )
    steps = [
        Step(st.duration(0.31, 0.51), shift),
        Step(st.duration(0.39, 0.66), up),
        Step(st.duration(0.16, 0.43), up),
        Step(st.duration(0.39, 0.66), shift),
        Step(st.duration(0.31, 0.51), {}),
    ]
    planted = (swing != "L", swing != "R")
    return MotionScript(
        name,
        steps,
        planted=planted,
        delays=st.arm_delays(),
        amplitude=st.amp,
        half_hearted=st.half_hearted,
    )


def _leg_side_lift(st: _Style, abd: tuple[float, float]) -> dict[str, float]:
    """Leg abducted; some subjects lift it diagonally (some hip and knee flexion)."""
    diagonal = st.choice({"pure": 0.65, "diagonal": 0.35}) == "diagonal"
    flex = max(st.vary(st.s_uniform(15.0, 40.0) if diagonal else st.s_uniform(0.0, 12.0)), 0.0)
    knee = min(max(st.vary(st.s_uniform(0.0, 12.0)), 0.0), flex + 5.0 * DEG)
    return {
        "hip_abd": st.scaled(st.s_uniform(*abd)),
        "hip_flex": flex,
        "hip_rot": st.vary(st.s_normal(0.0, 8.0)),
        "knee": knee + (0.5 * flex if diagonal else 0.0),
        "ankle": max(st.vary(st.s_uniform(0.0, 15.0)), 0.0),
    }


def _leg_side(st: _Style, swing: str) -> MotionScript:
    """Stand on the other leg, ``swing`` ("L" or "R") abducted to the side."""
    name = "left_leg_side" if swing == "L" else "right_leg_side"
    return _one_leg(
        st, swing, _leg_side_lift(st, (15.0, 32.0)), _balance_arms(st), name, (3.0, 8.0)
    )


def left_leg_side(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Stand on the right leg, left leg abducted to the side."""
    return _leg_side(_Style(subject, style, rep), "L")


def right_leg_side(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Stand on the left leg, right leg abducted to the side."""
    return _leg_side(_Style(subject, style, rep), "R")


def left_knee_raise(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Stand on the right leg, left knee raised in front (hip and knee flexed)."""
    st = _Style(subject, style, rep)
    lift = {
        "hip_flex": st.scaled(st.s_uniform(45.0, 92.0)),
        "knee": st.scaled(st.s_uniform(45.0, 105.0)),
        "hip_abd": st.vary(st.s_uniform(-8.0, 20.0)),
        "hip_rot": st.vary(st.s_normal(5.0, 8.0)),
        "ankle": max(st.vary(st.s_uniform(5.0, 25.0)), 0.0),
    }
    script = _one_leg(st, "L", lift, _balance_arms(st), "left_knee_raise", (0.0, 5.0))
    for step in script.steps[1:3]:
        step.pose["pelvis_pitch"] = subject.rest[CH["pelvis_pitch"]] - st.s_uniform(0.0, 8.0)
    return script


def arms_side_left_leg_side(
    subject: Subject, style: np.random.Generator, rep: np.random.Generator
) -> MotionScript:
    """Both arms out to the side and the left leg abducted, standing on the right (paper Fig. 11)."""
    st = _Style(subject, style, rep)
    arms = _both_arms_side(st)
    script = _one_leg(
        st, "L", _leg_side_lift(st, (8.0, 28.0)), arms, "arms_side_left_leg_side", (2.0, 8.0)
    )
    half = {k: subject.rest[CH[k]] + 0.45 * (v - subject.rest[CH[k]]) for k, v in arms.items()}
    script.steps[0].pose |= half
    script.steps[3].pose |= half
    return script


MotionBuilder = Callable[[Subject, np.random.Generator, np.random.Generator], MotionScript]

#: The ten motions, in class order.
MOTIONS: dict[str, MotionBuilder] = {
    "arms_side_raise": arms_side_raise,
    "arms_front_raise": arms_front_raise,
    "arms_overhead": arms_overhead,
    "right_hand_wave": right_hand_wave,
    "squat": squat,
    "bow": bow,
    "left_leg_side": left_leg_side,
    "right_leg_side": right_leg_side,
    "left_knee_raise": left_knee_raise,
    "arms_side_left_leg_side": arms_side_left_leg_side,
}
MOTION_NAMES: tuple[str, ...] = tuple(MOTIONS)
