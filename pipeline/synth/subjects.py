"""Synthetic subjects: body dimensions, how they stand, and their personal style."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pipeline.synth.anthropometry import BodyDimensions, sample_body_dimensions
from pipeline.synth.body_model import Stance
from pipeline.synth.channels import CH, N_CHANNELS

DEG = np.pi / 180.0


@dataclass(frozen=True)
class PopulationModel:
    """Ranges subjects are drawn from.

    Attributes
    ----------
    stature_min_m, stature_max_m : float
        Stature, uniform.
    proportion_sd : float
        Relative sd of each segment-length group (Drillis–Contini proportions × N(1, sd)).
    """

    stature_min_m: float = 1.50
    stature_max_m: float = 1.95
    proportion_sd: float = 0.03

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a dict (for ``generator.json``)."""
        return asdict(self)


@dataclass(frozen=True)
class Subject:
    """One synthetic subject.

    Attributes
    ----------
    index : int
        1-based subject number; ``label`` is ``"s03"`` style.
    dims : BodyDimensions
    stance : Stance
        Feet placement, toe-out, knee flexion and CoM position at rest.
    rest : ndarray, shape (N_CHANNELS,)
        Rest posture (arms hanging, slight trunk and head posture), channel units.
    amplitude : float
        Personal scale of movement amplitudes (1 = typical).
    asymmetry : float
        Left/right amplitude imbalance: left × (1 + a), right × (1 − a).
    tempo : float
        Duration multiplier of every movement (> 1 slower).
    sway : float
        Scale of postural sway and tremor.
    """

    index: int
    label: str
    dims: BodyDimensions
    stance: Stance
    rest: np.ndarray
    amplitude: float
    asymmetry: float
    tempo: float
    sway: float

    def to_dict(self) -> dict:
        """Summary for ``generator.json``."""
        return {
            "subject": self.label,
            "stature_m": round(self.dims.stature, 4),
            "amplitude": round(self.amplitude, 4),
            "asymmetry": round(self.asymmetry, 4),
            "tempo": round(self.tempo, 4),
            "stance_width_m": round(
                float(self.stance.ankle_left[1] - self.stance.ankle_right[1]), 4
            ),
        }


def subject_label(index: int, n_subjects: int = 10) -> str:
    """``s03`` for subject 3 (two digits, more when there are ≥ 100 subjects)."""
    return f"s{index:0{max(2, len(str(n_subjects)))}d}"


def sample_subject(
    rng: np.random.Generator,
    index: int,
    label: str,
    model: PopulationModel | None = None,
) -> Subject:
    """Draw one subject.

    Parameters
    ----------
    rng : numpy.random.Generator
    index : int
        1-based subject number.
    label : str
    model : PopulationModel, optional
    """
    m = model or PopulationModel()
    dims = sample_body_dimensions(rng, (m.stature_min_m, m.stature_max_m), m.proportion_sd)
    half = 0.5 * dims.hip_spacing + rng.uniform(0.0, 0.05)
    stance = Stance(
        ankle_left=np.array([rng.normal(0.0, 0.01), half, dims.ankle_height]),
        ankle_right=np.array([rng.normal(0.0, 0.01), -half, dims.ankle_height]),
        toe_out_left=float(rng.uniform(4.0, 16.0) * DEG),
        toe_out_right=float(rng.uniform(4.0, 16.0) * DEG),
        knee_flex=float(rng.uniform(2.0, 7.0) * DEG),
        com_forward=float(rng.uniform(0.035, 0.06)),
    )
    rest = np.zeros(N_CHANNELS)
    rest[CH["com_shift_y"]] = rng.normal(0.0, 0.08)
    rest[CH["pelvis_pitch"]] = rng.normal(4.0, 3.0) * DEG
    rest[CH["pelvis_roll"]] = rng.normal(0.0, 1.0) * DEG
    rest[CH["pelvis_yaw"]] = rng.normal(0.0, 2.0) * DEG
    rest[CH["trunk_flex"]] = rng.normal(-2.0, 3.0) * DEG
    rest[CH["trunk_lat"]] = rng.normal(0.0, 1.0) * DEG
    rest[CH["neck_flex"]] = rng.normal(5.0, 4.0) * DEG
    for side in "LR":
        rest[CH[f"{side}_sh_elev"]] = rng.uniform(4.0, 12.0) * DEG
        rest[CH[f"{side}_sh_plane"]] = rng.uniform(60.0, 100.0) * DEG
        rest[CH[f"{side}_sh_rot"]] = rng.normal(0.0, 8.0) * DEG
        rest[CH[f"{side}_elbow"]] = rng.uniform(8.0, 22.0) * DEG
        rest[CH[f"{side}_wrist"]] = rng.uniform(0.0, 10.0) * DEG
    return Subject(
        index=index,
        label=label,
        dims=dims,
        stance=stance,
        rest=rest,
        amplitude=float(np.clip(rng.normal(1.0, 0.07), 0.82, 1.18)),
        asymmetry=float(np.clip(rng.normal(0.0, 0.04), -0.1, 0.1)),
        tempo=float(np.exp(np.clip(rng.normal(0.0, 0.15), -0.35, 0.35))),
        sway=float(rng.uniform(0.6, 1.4)),
    )
