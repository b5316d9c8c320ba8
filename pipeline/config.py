"""Typed settings read from one TOML file (``pipeline.toml``), overridable from the CLI.

Every stage parameter lives here, as a field of a pydantic model: option sets are the
``Literal`` aliases of :mod:`pipeline.options`, bounds are ``Field`` constraints and
cross-field rules are ``model_validator`` methods. ``load_settings`` rejects unknown keys,
wrong types and impossible values with one :class:`~pipeline.errors.ConfigError` that
names the key. Profiles (``[profiles.<name>.<section>]`` tables in the TOML) are
applied on top of the base sections, then ``section.key=value`` overrides.

Assigning a field (``settings.ingest.source = "irds"``) is validated too. Checks that
need a stage's tables (label sets, synthetic motion names) are done by that stage.
This module imports nothing from the stages.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Annotated, Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pipeline.errors import ConfigError
from pipeline.layout import CONFIG_FILE
from pipeline.options import (
    AnkleMode,
    BalanceMethod,
    CNNPooling,
    CNNReadout,
    Device,
    DtwFeatureSet,
    EndPose,
    ExperimentGrid,
    HipYawPitchMode,
    InferredRule,
    LongRule,
    Method,
    MLPFeatures,
    Optimizer,
    PadMode,
    PelvisUp,
    RobotVersion,
    ShortRule,
    SourceFormat,
    SplitKind,
    SupportRule,
    TaskRunner,
    UTKinectLabels,
)

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parent.parent / "pipeline.toml"

PositiveInt = Annotated[int, Field(ge=1)]


class _Section(BaseModel):
    """Strict, closed settings model: no unknown keys, no type coercion but int → float."""

    model_config = ConfigDict(extra="forbid", strict=True, validate_assignment=True)

    #: Name of the section in the TOML (prefix of the keys in error messages).
    section_name: ClassVar[str] = ""

    def __setattr__(self, name: str, value: Any) -> None:
        before = self.__dict__.get(name)
        try:
            super().__setattr__(name, value)
        except ValidationError as exc:
            if name in self.__dict__:  # a failed cross-field rule must not leave the new value
                self.__dict__[name] = before
            raise ConfigError(validation_message(exc, self.section_name)) from None


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _require_ordered(section: _Section, *pairs: tuple[str, str], strict: bool = True) -> None:
    """Require ``lo < hi`` (``≤`` unless ``strict``) for each ``(lo, hi)`` pair of field names."""
    name, sign = section.section_name, "<" if strict else "≤"
    for lo, hi in pairs:
        a, b = getattr(section, lo), getattr(section, hi)
        _require(a < b if strict else a <= b, f"{name}.{lo} must be {sign} {name}.{hi}")


class PathsSettings(_Section):
    """Where data, models and reports live (relative paths are relative to the working dir)."""

    section_name: ClassVar[str] = "paths"

    raw_dir: str = Field("data/raw", min_length=1)
    processed_dir: str = Field("data/processed", min_length=1)
    models_dir: str = Field("models", min_length=1)
    reports_dir: str = Field("reports", min_length=1)
    #: Real public datasets (never copied into the repo).
    datasets_dir: str = "../shared/datasets"


class IngestSettings(_Section):
    """Reading and validating raw recordings."""

    section_name: ClassVar[str] = "ingest"

    source: SourceFormat = "canonical"
    max_file_mb: float = Field(50.0, gt=0)
    min_frames: int = Field(15, ge=2)
    #: Plausible Kinect camera volume, metres: |x| ≤ max_abs_xy, |y| ≤ max_abs_xy, z in [z_min, z_max].
    max_abs_xy_m: float = Field(4.0, gt=0)
    z_min_m: float = 0.3
    z_max_m: float = 8.0
    #: A bone whose length varies more than this (robust CV = 1.4826·MAD/median over the
    #: recording) is implausible. Real Kinect v1 data reaches 0.5–0.76 where the sensor
    #: loses occluded limbs while bending (touch toes, pick up); see docs/INGEST.md.
    max_bone_length_cv: float = Field(0.8, gt=0)
    #: Bone lengths outside [min, max] metres (median over the recording) are implausible.
    min_bone_length_m: float = Field(0.02, gt=0)
    max_bone_length_m: float = 0.9
    #: Check for a mirrored skeleton (mapping.md §1.5, user facing the sensor).
    mirror_check: bool = True
    #: UTKinect segments are sampled sparsely (frame ids step 2–6 at 30 fps: a 0.7 s
    #: "throw" has 5 samples), so they get their own minimum (≥ 4 cubic-spline knots).
    utkinect_min_frames: int = Field(5, ge=2)
    #: UTKinect label file: "original" (actionLabel.txt) or "modified" (actionLabel_modified.txt).
    utkinect_labels: UTKinectLabels = "original"
    #: Label set mapping raw motion names to classes (``pipeline.ingest.label_sets``,
    #: e.g. "kg10"); "" = every motion is its own class. Checked by the ingest stage.
    label_set: str = ""
    #: Canonical manifests: the allowed motion labels; another label is quarantined
    #: (``unknown_label``). Empty = any label.
    classes: list[str] = Field(default_factory=list)
    #: Accept manifest paths / files that resolve (links followed) outside the raw
    #: folder (``--allow-outside-raw``); otherwise they are quarantined (``path_outside_raw``).
    allow_outside_raw: bool = False
    #: Longer files are sessions, not one motion (``too_long``; 20 min at 30 Hz).
    max_frames: int = Field(36_000, ge=2)
    #: At least this share of the mapping joints' samples must be tracked, not inferred
    #: (``mostly_inferred``; real Kinect v2 data: ≥ 0.87).
    min_tracked_share: float = Field(0.2, ge=0, le=1)
    #: A frame step is "still" when no joint moves more than this (m); a skeleton still
    #: for the whole file or longer than ``max_frozen_s`` is ``frozen`` (real data: never
    #: 0.1 s still at 0.5 mm).
    frozen_tol_m: float = Field(5e-4, ge=0)
    max_frozen_s: float = Field(1.0, gt=0)
    #: A tracked joint faster than this between frames is ``teleport`` (real Kinect v1
    #: glitches reach 28 m/s, human limbs ~20 m/s).
    max_joint_speed_m_s: float = Field(40.0, gt=0)
    #: The torso may face away from the sensor this long in a row (and < 20 % of the
    #: frames) before the file counts as left/right swapped part-way (``mirrored``).
    max_facing_away_s: float = Field(1.5, gt=0)

    @model_validator(mode="after")
    def _ranges(self) -> IngestSettings:
        _require_ordered(self, ("z_min_m", "z_max_m"), ("min_bone_length_m", "max_bone_length_m"))
        return self


class SynthSettings(_Section):
    """The synthetic default corpus (``kinect-nao synth``; every parameter in docs/SYNTH.md)."""

    section_name: ClassVar[str] = "synth"

    out_dir: str = "data/raw/synthetic"
    subjects: int = Field(10, ge=1)
    repetitions: int = Field(6, ge=1)
    seed: int = 0
    #: Motions to generate (names of ``pipeline.synth.MOTION_NAMES``, checked by the
    #: synth stage); empty = all ten.
    motions: list[str] = Field(default_factory=list)
    #: Noise-free recordings: nominal 30 Hz times, no drops, no noise, every joint tracked.
    clean: bool = False
    #: Subjects: stature uniform in [min, max] m; segment proportions × N(1, proportion_sd).
    stature_min_m: float = Field(1.50, gt=0.5)
    stature_max_m: float = Field(1.95, lt=2.5)
    proportion_sd: float = Field(0.03, ge=0, le=0.1)
    #: Sensor set-up: distance and height ranges (m, distance within the Kinect v2
    #: range [0.5, 4.5] m), the subject's turn (± deg).
    camera_distance_min_m: float = Field(1.8, ge=0.5)
    camera_distance_max_m: float = Field(3.5, le=4.5)
    camera_height_min_m: float = Field(0.6, ge=0)
    camera_height_max_m: float = Field(1.2, le=2.5)
    user_yaw_max_deg: float = Field(20.0, ge=0, lt=60)
    #: Sensor artefacts: σ multiplier, AR(1) coefficient, dropped frames, dropped
    #: bursts / occlusion episodes / spikes (Poisson means per recording).
    noise_scale: float = Field(1.0, ge=0)
    noise_ar_coef: float = Field(0.7, ge=0, lt=1)
    drop_prob: float = Field(0.03, ge=0, lt=0.5)
    burst_rate: float = Field(0.5, ge=0)
    occlusion_rate: float = Field(1.0, ge=0)
    spike_rate: float = Field(0.3, ge=0)

    @model_validator(mode="after")
    def _ranges(self) -> SynthSettings:
        _require_ordered(
            self,
            ("stature_min_m", "stature_max_m"),
            ("camera_distance_min_m", "camera_distance_max_m"),
            ("camera_height_min_m", "camera_height_max_m"),
            strict=False,
        )
        return self


class PreprocessSettings(_Section):
    """Cubic-spline resampling, mapping and Savitzky-Golay smoothing."""

    section_name: ClassVar[str] = "preprocess"

    sample_rate_hz: float = Field(30.0, gt=0)
    #: Use inferred (state 1) samples as spline knots ("use") or drop them ("drop").
    inferred: InferredRule = "use"
    #: Gaps longer than this (seconds) are recorded in the recording's quality fields.
    max_gap_s: float = Field(0.25, gt=0)
    savgol_order: int = Field(5, ge=0)
    savgol_window: int = 13
    #: Sequences shorter than the window: "shrink" the window to the largest odd
    #: length ≤ n that still exceeds the order, or "skip" smoothing.
    short_rule: ShortRule = "shrink"
    hip_yaw_pitch: HipYawPitchMode = "zero"
    ankle_mode: AnkleMode = "flat"
    #: "foot" ankle mode: AP0 = median foot angle over this many first valid frames
    #: (the recording is assumed to start in a neutral stance; mapping.md §2.6).
    foot_calibration_frames: int = Field(10, ge=1)
    #: Up axis of the pelvis frame P, from SpineBase to this joint (mapping.md §1.4:
    #: "SpineMid"). Kinect v1 sources use ``v1_pelvis_up``: their Spine joint (ingested
    #: as SpineMid) sits ~7 cm above HipCenter and ~35° behind the trunk axis, so the
    #: whole trunk ("SpineShoulder") defines P there (docs/PREPROCESS.md).
    pelvis_up: PelvisUp = "SpineMid"
    v1_pelvis_up: PelvisUp = "SpineShoulder"
    wrist_yaw: bool = False
    #: Continuity at the mapping's singular poses (docs/PREPROCESS.md): an angle whose
    #: conditioning measure (e.g. sin of the elbow bend for ElbowYaw) is below
    #: ``continuity_low`` keeps its last well-conditioned value, above
    #: ``continuity_high`` it is the measured one, blended (smoothstep) in between.
    continuity: bool = True
    continuity_low: float = Field(0.25, ge=0, lt=1)
    continuity_high: float = Field(0.6, gt=0, le=1)
    #: Recordings per Prefect task (keeps per-task overhead small).
    batch_size: int = Field(128, ge=1)

    @model_validator(mode="after")
    def _window(self) -> PreprocessSettings:
        _require(
            self.savgol_window % 2 == 1,
            f"preprocess.savgol_window must be odd, got {self.savgol_window}",
        )
        _require(
            self.savgol_window > self.savgol_order,
            f"preprocess.savgol_window ({self.savgol_window}) must be greater than "
            f"preprocess.savgol_order ({self.savgol_order})",
        )
        _require(
            self.continuity_low < self.continuity_high,
            "preprocess.continuity_low must be < preprocess.continuity_high",
        )
        return self


class ContactsSettings(_Section):
    """Per-frame foot contacts from the Kinect feet (pipeline.preprocess.contacts)."""

    section_name: ClassVar[str] = "contacts"

    #: A foot touches down when its lift above its resting height is below this, metres ...
    height_on_m: float = Field(0.05, gt=0)
    #: ... and lifts off when its lift exceeds this (Kinect foot joints err by ~5 cm), metres.
    height_off_m: float = Field(0.08, gt=0)
    #: Touch-down needs the foot slower than this, m/s ...
    speed_on_mps: float = Field(0.3, gt=0)
    #: ... and a foot faster than this is off the floor, m/s.
    speed_off_mps: float = Field(0.8, gt=0)
    #: A foot that moves more than this along the floor within ``slip_window_s`` is off
    #: the floor (a loaded foot does not slide), metres, seconds.
    slip_m: float = Field(0.05, gt=0)
    slip_window_s: float = Field(0.5, gt=0)
    #: Contact or swing phases shorter than this are merged into their neighbours, seconds.
    min_phase_s: float = Field(0.1, ge=0)
    #: Savitzky-Golay window (order 2) for foot positions and speeds, seconds.
    smooth_s: float = Field(0.2, gt=0)
    #: A hand or wrist closer than this to a foot makes its reading unreliable, metres.
    hand_clearance_m: float = Field(0.2, ge=0)
    #: A foot reading more than this below its resting height is a tracking error, metres.
    max_sink_m: float = Field(0.05, gt=0)
    #: The knee must be this fraction of the shank length above the ankle (else: collapsed leg).
    min_shank_rise: float = Field(0.5, ge=0, le=1)
    #: Share of the frames (the most upright) that define the body's up and resting heights.
    upright_fraction: float = Field(0.3, gt=0, le=1)
    #: Fitted floor: this percentile of the Foot joints' heights is the floor, %.
    floor_percentile: float = Field(10.0, ge=0, le=100)
    #: Floor-tilt fit: cell size, and the span the lowest foot samples must cover, metres.
    floor_cell_m: float = Field(0.25, gt=0)
    floor_min_extent_m: float = Field(0.5, gt=0)
    #: Largest accepted tilt of the fitted floor from the body's up, degrees.
    max_floor_tilt_deg: float = Field(20.0, ge=0, le=90)
    #: Flight from the hip (contacts.hip_flight): on/off; the hip this far above its
    #: standing height plus the feet's lift, metres; with the torso within this tilt,
    #: degrees; and a take-off (hip rising faster than this, m/s) within this window, s.
    hip_flight: bool = True
    flight_hip_rise_m: float = Field(0.08, gt=0)
    flight_max_tilt_deg: float = Field(20.0, gt=0, le=90)
    flight_takeoff_mps: float = Field(0.6, ge=0)
    flight_window_s: float = Field(0.3, ge=0)

    @model_validator(mode="after")
    def _hysteresis(self) -> ContactsSettings:
        _require_ordered(self, ("height_on_m", "height_off_m"), ("speed_on_mps", "speed_off_mps"))
        return self


class TensorSettings(_Section):
    """Zero-padded (N, pad_length, n_features) tensors for the recognisers."""

    section_name: ClassVar[str] = "tensors"

    pad_length: int = Field(120, ge=1)
    pad_mode: PadMode = "post"
    #: Sequences longer than pad_length: "resample" (uniform time-normalisation
    #: down to pad_length) or "extend" (pad_length grows to the longest sequence).
    long_rule: LongRule = "resample"
    #: A feature-set name: parts of ``pipeline.preprocess.features`` joined by "+"
    #: (e.g. "paper14", "paper14+positions", "positions+vel"); an open set, so it is
    #: checked by that module (``parse_feature_set``), not here.
    feature_set: str = Field("paper14", min_length=1)


class TrainingSettings(_Section):
    """The 1D-CNN (paper Table V) and the evaluation protocol.

    These are also the defaults of ``pipeline.recognition.cnn.CNNClassifier``.
    """

    section_name: ClassVar[str] = "training"

    epochs: int = Field(60, ge=1)
    batch_size: int = Field(121, ge=1)
    #: 1e-3 in the fast default profile; the paper (``--profile paper``) uses 1e-4.
    learning_rate: float = Field(1e-3, gt=0, lt=1)
    optimizer: Optimizer = "adam"
    #: Early stopping patience in epochs (0 = off: train all epochs, keep the best checkpoint).
    patience: int = Field(15, ge=0)
    dropout: float = Field(0.2, ge=0, lt=1)
    kernel_size: int = Field(3, ge=1)
    pool_size: int = Field(3, ge=1)
    device: Device = "auto"
    #: Seeds of the repeated evaluation (headline figures: mean ± 95 % CI over these).
    seeds: list[int] = Field(default_factory=lambda: [0, 1, 2, 3, 4], min_length=1)
    #: Protocols evaluated: "random" (stratified 60/20/20), "subject" (no subject shared),
    #: "kfold", "loso", "fixed", "odd_even", "adults_to_children" (docs/RECOGNITION.md).
    splits: list[SplitKind] = Field(default_factory=lambda: ["subject", "random"], min_length=1)
    #: Methods evaluated (and trained as final models); the peer baseline is "minirocket";
    #: the own model is "cnn_plus" (cheap in the default run, see CNNPlusSettings).
    methods: list[Method] = Field(
        default_factory=lambda: ["cnn", "hmm", "mlp", "minirocket", "cnn_plus"], min_length=1
    )
    #: Feature sets evaluated (each needs the tensors' raw material; see tensors.feature_set).
    feature_sets: list[str] = Field(default_factory=lambda: ["paper14"], min_length=1)
    #: Subjects of the "fixed" protocol's training part (non-empty adds "fixed" to the splits).
    train_subjects: list[str] = Field(default_factory=list)
    #: Folds of the subject-grouped "kfold" protocol.
    n_folds: int = Field(5, ge=2)
    #: Share of the training subjects held out for validation in the subject protocols.
    val_fraction: float = Field(0.15, gt=0, lt=1)
    #: Run the Fig. 10 / Table VI experiments in the training flow.
    experiments: bool = False
    experiment_epochs: int = Field(60, ge=1)
    #: Which Fig. 10 / Table VI grid ``run_experiments`` uses: "reduced" (a few
    #: values per factor, for the default run) or "full" (the paper's ranges).
    experiment_grid: ExperimentGrid = "reduced"


class HMMSettings(_Section):
    """Discrete HMM baseline (Ajili et al.)."""

    section_name: ClassVar[str] = "hmm"

    n_states: int = Field(5, ge=1)
    n_symbols: int = Field(12, ge=2)
    n_iter: int = Field(50, ge=1)
    #: Probability mass mixed uniformly into every emission/transition row after
    #: fitting, so a symbol unseen in a class's training data never scores -inf.
    emission_floor: float = Field(1e-3, ge=0, lt=1)


class MLPSettings(_Section):
    """MLP baseline (Jawed et al.)."""

    section_name: ClassVar[str] = "mlp"

    hidden_layers: list[PositiveInt] = Field(default_factory=lambda: [128, 64], min_length=1)
    #: "stats" (per-channel statistics) or "flat" (the padded sequence).
    features: MLPFeatures = "stats"
    max_iter: int = Field(500, ge=1)


class CNNPlusSettings(_Section):
    """``cnn_plus``: the multi-scale CNN ensemble trained for small data (docs/RECOGNITION.md)."""

    section_name: ClassVar[str] = "cnn_plus"

    #: Epochs (default run 15; ``--profile benchmark`` / ``paper``: 80).
    epochs: int = Field(15, ge=1)
    batch_size: int = Field(32, ge=1)
    #: Peak learning rate of the warm-up + cosine schedule (AdamW).
    learning_rate: float = Field(3e-3, gt=0, lt=1)
    #: Early stopping patience on the validation part, epochs (0 = off).
    patience: int = Field(30, ge=0)
    #: Hold out validation subjects for early stopping / checkpoint (false: train on all
    #: training subjects for ``epochs``; the epoch of lowest training loss is kept).
    use_validation: bool = False
    weight_decay: float = Field(1e-2, ge=0)
    label_smoothing: float = Field(0.1, ge=0, lt=1)
    dropout: float = Field(0.3, ge=0, lt=1)
    #: Filters per branch of each inception block.
    filters: int = Field(16, ge=1)
    #: Kernel lengths of the parallel convolutions, frames (after downsampling).
    kernels: list[PositiveInt] = Field(default_factory=lambda: [3, 7, 15], min_length=1)
    depth: int = Field(3, ge=1)
    #: Input time pooling factor (2: 30 Hz → 15 Hz).
    downsample: int = Field(2, ge=1)
    #: Global pooling: "avg" (masked average) or "avgmax" (average and max concatenated).
    pooling: CNNPooling = "avg"
    #: Resample each sequence's valid frames onto the whole window instead of zero padding.
    time_normalise: bool = False
    #: Networks in the seed ensemble (default run 1; benchmark / paper profiles: 3).
    n_models: int = Field(1, ge=1)
    #: Test-time mirror: average each sequence's prediction with its left/right mirror's.
    tta_mirror: bool = True
    #: "softmax" (the networks' own layers) or "ridge" (ridge classifier on the ensemble's
    #: pooled features of the training sequences, fitted after training).
    readout: CNNReadout = "softmax"
    #: Evaluate on only the first this many of ``training.seeds`` (0 = all of them).
    max_seeds: int = Field(1, ge=0)
    #: Gaussian noise on the standardised inputs (standard deviations).
    jitter: float = Field(0.05, ge=0)
    #: Left/right mirror with label twins.
    mirror: bool = True
    #: Rotation about the vertical, ± degrees (position channels).
    rotation_deg: float = Field(15.0, ge=0)
    #: Body scale factor range, ± fraction (position channels).
    scale: float = Field(0.1, ge=0, lt=1)
    #: Time warp: mean speed in [1/(1+w), 1+w].
    time_warp: float = Field(0.2, ge=0, lt=1)
    #: Crop: kept fraction of each sequence in [crop, 1].
    crop: float = Field(0.85, gt=0, le=1)


class MiniRocketSettings(_Section):
    """``minirocket``: the peer baseline (aeon MiniRocket + ridge)."""

    section_name: ClassVar[str] = "minirocket"

    n_kernels: int = Field(10_000, ge=84)
    max_dilations_per_kernel: int = Field(32, ge=1)


class BalanceSettings(_Section):
    """Balance: the planned CoM trajectory (default) or ABTN (paper §3.2); docs/BALANCE.md."""

    section_name: ClassVar[str] = "balance"

    #: "planned" (CoM plan from the support, min-jerk transfers, leg IK) or "abtn" (paper).
    method: BalanceMethod = "planned"
    robot_version: RobotVersion = "V5"
    realz_min_m: float = -0.03
    realz_max_m: float = 0.09
    roll_threshold_deg: float = Field(2.0, ge=0)
    #: Extra safety margin required inside the support polygon, metres.
    margin_m: float = Field(0.0, ge=0)
    #: Roll control's range for RealY, the CoM's lateral offset from the stance ankle
    #: measured OUTWARD, metres (the sole less 2 cm each side; docs/BALANCE.md).
    realy_min_m: float = -0.018
    realy_max_m: float = 0.029
    #: Support phase: "contacts" (the human's contact_left/right columns; flight = double
    #: support; without them foot heights), "both" (a lifted foot by foot heights, else the
    #: paper's hip-roll rule), "hip_roll" (the paper's rule only) or "feet" (foot heights).
    support_rule: SupportRule = "contacts"
    #: A sole more than this above the other sole's plane is lifted, metres.
    lift_threshold_m: float = Field(0.01, gt=0)
    #: Support-phase runs shorter than this many frames are merged away (1 = off, the
    #: paper); only unconfirmed hip-roll single support and short double-support gaps
    #: between same-foot single support are changed (pipeline.robot.support.debounce_phases).
    min_phase_frames: int = Field(5, ge=1)
    #: Passes of Algorithm 1 + 2 with the CoM recomputed by FK between them (paper: i = 0..2).
    iterations: int = Field(3, ge=1)
    #: Newton steps per level (ankles, then hips) of the final full-FK CoM correction.
    correction_steps: int = Field(4, ge=0)
    #: Planned: duration of a minimum-jerk weight transfer onto / off the stance foot, s.
    transfer_s: float = Field(1.0, gt=0)
    #: Planned: the double-support CoM target stays this far inside the two-sole hull, m
    #: (servo sag and the torso's angular momentum move the real CoP ~20-30 mm).
    com_margin_m: float = Field(0.035, ge=0)
    #: Planned: single-support runs shorter than this keep both feet down, s.
    min_single_s: float = Field(0.2, ge=0)
    #: Planned: double support kept at each recording's start and end (lead-in time), s.
    min_lead_s: float = Field(0.5, ge=0)
    #: Planned: keep every commanded pose inside the robot envelope (pipeline.robot.envelope).
    envelope: bool = True
    #: Planned envelope: torso tilt from vertical at most this, degrees (fall: 45).
    envelope_max_tilt_deg: float = Field(30.0, gt=0, le=90)
    #: Planned envelope: torso height at least this share of StandInit's (fall: 0.6).
    envelope_min_height_ratio: float = Field(0.72, gt=0, lt=1)
    #: Planned envelope: the per-frame leg scale is a running minimum over this window, s.
    envelope_window_s: float = Field(1.0, gt=0)
    #: Planned: Gaussian smoothing (sigma) of the motion's own CoM, s.
    smooth_s: float = Field(0.1, ge=0)
    #: Planned: most Gauss-Newton iterations of the leg IK per frame.
    ik_iterations: int = Field(40, ge=1)
    #: Planned: IK re-solves around the time-smoothed correction (one IK branch over time).
    temporal_passes: int = Field(2, ge=0)
    #: Planned: in single support the swing sole stays this far above the floor, m ...
    swing_clearance_m: float = Field(0.01, ge=0)
    #: ... reached this long after lift-off (and left this long before touch-down), s.
    swing_rise_s: float = Field(0.15, gt=0)

    @model_validator(mode="after")
    def _ranges(self) -> BalanceSettings:
        _require_ordered(self, ("realz_min_m", "realz_max_m"), ("realy_min_m", "realy_max_m"))
        return self


class RetimeSettings(_Section):
    """NAO-feasible timing of every export (pipeline.library.retime; docs/LIBRARY.md)."""

    section_name: ClassVar[str] = "retime"

    #: Commanded joint speeds stay below this share of NAO's velocity limits.
    velocity_safety: float = Field(0.8, gt=0, le=1)
    #: Stated joint acceleration bound, rad/s², on the exported samples (15: a fast bow's
    #: torso angular momentum, absent from the cart-table ZMP, tipped the robot at 50).
    accel_limit_rad_s2: float = Field(15.0, gt=0)
    #: Acceleration bound of the arms and head, rad/s² (the legs take accel_limit_rad_s2).
    upper_accel_limit_rad_s2: float = Field(50.0, gt=0)
    #: Sample rate of the retimed trajectory, Hz.
    rate_hz: float = Field(30.0, gt=0)
    #: Arms and head low-passed (Gaussian sigma, s) before retiming; the legs are not.
    smooth_s: float = Field(0.05, ge=0)
    #: Shortest minimum-jerk lead-in from StandInit to the first frame, s.
    min_lead_in_s: float = Field(1.0, ge=0)
    #: After the motion: "return" to StandInit (minimum jerk) or "hold" the last pose.
    end_pose: EndPose = "return"
    #: Hold at the end (after the return), s.
    end_hold_s: float = Field(0.5, ge=0)
    #: Servo-sag compensation (pipeline.robot.sag): commands = pose + static torque /
    #: this stiffness, N·m/rad (0 = off). NAO's position servos sag under load; on one
    #: leg the stance hip roll's sag tips the robot over at 40–50 N·m/rad.
    sag_stiffness_nm_per_rad: float = Field(100.0, ge=0)


class LibrarySettings(_Section):
    """Motion library: exemplar selection and exports (rule in docs/LIBRARY.md)."""

    section_name: ClassVar[str] = "library"

    weight_confidence: float = Field(0.4, ge=0)
    weight_typicality: float = Field(0.3, ge=0)
    weight_stability: float = Field(0.3, ge=0)
    #: Sakoe-Chiba band of the typicality DTW, as a fraction of normalised time
    #: (1.0 = unconstrained).
    dtw_band: float = Field(0.1, gt=0, le=1)
    #: Joints compared by the typicality DTW: a ``FEATURE_SETS`` name or "all" (NAO_JOINTS).
    dtw_feature_set: DtwFeatureSet = "paper14"
    #: Stability score = 1 − exp(−min_margin_after / stability_scale_m); 0 if any infeasible frame.
    stability_scale_m: float = Field(0.015, gt=0)
    #: NAOqi / ROS exports: time of the first keyframe, seconds (NAOqi needs times > 0;
    #: the robot moves from its current posture to the first pose in this time).
    lead_in_s: float = Field(0.5, gt=0)

    @model_validator(mode="after")
    def _weights(self) -> LibrarySettings:
        total = self.weight_confidence + self.weight_typicality + self.weight_stability
        _require(total > 0, "library weights must be ≥ 0 with a positive sum")
        return self


PositiveFloat = Annotated[float, Field(gt=0)]


class PhysicsSettings(_Section):
    """Physics check on a MuJoCo NAO built from the robot tables (docs/PHYSICS.md)."""

    section_name: ClassVar[str] = "physics"

    #: Servo stiffness of every joint, N·m/rad; every check runs each value.
    stiffnesses: list[PositiveFloat] = Field(default_factory=lambda: [50.0, 100.0], min_length=1)
    #: Servo damping (position actuator kv), N·m·s/rad.
    servo_damping_nms_per_rad: float = Field(1.0, ge=0)
    #: Reflected rotor inertia added to every joint (MuJoCo armature), kg·m².
    armature_kgm2: float = Field(0.01, ge=0)
    #: Passive joint friction loss, N·m.
    frictionloss_nm: float = Field(0.02, ge=0)
    #: Sole–floor sliding friction coefficient.
    friction: float = Field(1.0, gt=0)
    #: Simulation time step, seconds (implicitfast integrator).
    timestep_s: float = Field(0.002, gt=0, le=0.01)
    #: Settling in the first pose before playback / hold of the last pose after it, seconds.
    settle_s: float = Field(1.0, ge=0)
    hold_s: float = Field(1.0, ge=0)
    #: Record every n-th simulation step.
    record_every: int = Field(5, ge=1)
    #: A fall: torso below this share of its pose's standing height, or tilted more than
    #: fall_tilt_deg from the pose's upright.
    fall_height_ratio: float = Field(0.6, gt=0, lt=1)
    fall_tilt_deg: float = Field(45.0, gt=0, lt=90)
    #: Also the literal criterion: the same thresholds against the vertical and the settled
    #: StandInit height (what an outside replay of the exported files applies).
    literal_fall: bool = True
    #: Verdict margins to the fall criteria (a pass needs both).
    pass_height_ratio: float = Field(0.75, gt=0, le=1)
    pass_tilt_deg: float = Field(25.0, gt=0, lt=90)
    #: Verdict: stance-foot slip at most this, millimetres.
    max_slip_mm: float = Field(20.0, ge=0)
    #: Verdict: a lifted foot is unloaded on at least this share of its lifted frames.
    min_lift_unloaded: float = Field(0.5, ge=0, le=1)
    #: A foot bears load above this normal force, newtons.
    contact_force_n: float = Field(1.0, ge=0)
    #: Kinematic lift rule (trajectories without contact columns), metres, and the
    #: shortest lift that counts (shorter ones are retiming / IK artefacts), seconds.
    lift_threshold_m: float = Field(0.02, gt=0)
    min_lift_s: float = Field(0.2, ge=0)
    #: Robustness run at the lowest stiffness: friction and damping scales, command delay
    #: (s), stiffness and sole-size scales.
    robust_variant: bool = True
    robust_friction_scale: float = Field(0.7, gt=0)
    robust_damping_scale: float = Field(0.5, ge=0)
    robust_delay_s: float = Field(0.02, ge=0)
    robust_stiffness_scale: float = Field(0.8, gt=0)
    robust_sole_scale: float = Field(0.95, gt=0, le=1)
    #: Physics flow: recordings per motion and version in the physics table (0 = all).
    sample_per_motion: int = Field(0, ge=0)
    sample_seed: int = 0
    #: The library exports only exemplars that pass the physics check.
    gate_library: bool = True
    #: Library: at most this many candidates per motion are simulated, best-ranked first
    #: (0 = all eligible ones).
    max_checks_per_motion: int = Field(8, ge=0)


class FlowSettings(_Section):
    """How the Prefect flows execute (the scale-out path is Dask via prefect-dask)."""

    section_name: ClassVar[str] = "flows"

    #: "thread" (Prefect's ThreadPoolTaskRunner) or "dask" (prefect-dask's DaskTaskRunner).
    task_runner: TaskRunner = "thread"
    max_workers: int = Field(2, ge=1)
    #: Address of an existing Dask scheduler ("" = start a local cluster with max_workers).
    dask_address: str = ""
    #: A second command on the same output folders waits this long (s) for the first
    #: to finish, then refuses (pipeline/locking.py; 0 = refuse at once).
    lock_wait_s: float = Field(0.0, ge=0)


class Settings(_Section):
    """All settings of a run."""

    seed: int = 0
    profile: str = "default"
    paths: PathsSettings = Field(default_factory=PathsSettings)
    ingest: IngestSettings = Field(default_factory=IngestSettings)
    synth: SynthSettings = Field(default_factory=SynthSettings)
    preprocess: PreprocessSettings = Field(default_factory=PreprocessSettings)
    contacts: ContactsSettings = Field(default_factory=ContactsSettings)
    tensors: TensorSettings = Field(default_factory=TensorSettings)
    training: TrainingSettings = Field(default_factory=TrainingSettings)
    hmm: HMMSettings = Field(default_factory=HMMSettings)
    mlp: MLPSettings = Field(default_factory=MLPSettings)
    cnn_plus: CNNPlusSettings = Field(default_factory=CNNPlusSettings)
    minirocket: MiniRocketSettings = Field(default_factory=MiniRocketSettings)
    balance: BalanceSettings = Field(default_factory=BalanceSettings)
    library: LibrarySettings = Field(default_factory=LibrarySettings)
    retime: RetimeSettings = Field(default_factory=RetimeSettings)
    physics: PhysicsSettings = Field(default_factory=PhysicsSettings)
    flows: FlowSettings = Field(default_factory=FlowSettings)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every setting (for the effective-config file)."""
        return self.model_dump()


def _section_types() -> dict[str, type[_Section]]:
    return {
        name: info.annotation
        for name, info in Settings.model_fields.items()
        if isinstance(info.annotation, type) and issubclass(info.annotation, _Section)
    }


_SECTION_TYPES = _section_types()

_PHRASES = {
    "int_type": "must be an integer",
    "float_type": "must be a number",
    "bool_type": "must be true or false",
    "string_type": "must be a string",
    "list_type": "must be a list",
    "model_type": "must be a table",
    "dict_type": "must be a table",
    "too_short": "must not be empty",
    "extra_forbidden": "is an unknown key",
}
_BOUNDS = {"greater_than": ">", "greater_than_equal": "≥", "less_than": "<", "less_than_equal": "≤"}


def _key(loc: tuple[Any, ...], prefix: str) -> str:
    parts = [prefix] if prefix else []
    text = ".".join([*parts, *(str(p) for p in loc if not isinstance(p, int))])
    return text + "".join(f"[{p}]" for p in loc if isinstance(p, int))


def validation_message(exc: ValidationError, prefix: str = "") -> str:
    """One line naming the key, from pydantic's first error (e.g. ``training.epochs must be ≥ 1``).

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error raised while validating (part of) the settings.
    prefix : str
        Section name when ``exc`` comes from validating one section alone.
    """
    errors = exc.errors()
    err = errors[0]
    kind, ctx = err["type"], err.get("ctx") or {}
    key = _key(tuple(err["loc"]), prefix)
    if kind == "value_error":
        text = str(ctx.get("error", err["msg"]))
    elif kind in _BOUNDS:
        bound = next(iter(ctx.values()))
        text = f"{key} must be {_BOUNDS[kind]} {bound}, got {err['input']!r}"
    elif kind == "literal_error":
        text = f"{key} must be one of {ctx['expected']}, got {err['input']!r}"
    elif kind in _PHRASES:
        text = f"{key} {_PHRASES[kind]}, got {err['input']!r}"
    else:
        text = f"{key}: {err['msg']}"
    more = f" (and {len(errors) - 1} more problem(s))" if len(errors) > 1 else ""
    return text + more


def _check_keys(table: dict[str, Any], where: str) -> None:
    """Raise ConfigError naming ``where`` for an unknown key or a section that is not a table."""
    top = Settings.model_fields
    for key, value in table.items():
        if key == "profiles":
            continue
        if key not in top:
            raise ConfigError(f"{where}: unknown key {key!r} (known: {sorted(top)})")
        if key not in _SECTION_TYPES:
            continue
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: [{key}] must be a table")
        known = _SECTION_TYPES[key].model_fields
        for sub in value:
            if sub not in known:
                raise ConfigError(f"{where}: unknown key {key}.{sub} (known: {sorted(known)})")


def _merge(into: dict[str, Any], table: dict[str, Any]) -> None:
    """Apply a TOML-like table onto the nested dict ``into`` (sections merge key by key)."""
    for key, value in table.items():
        if key == "profiles":
            continue
        if key in _SECTION_TYPES:
            into.setdefault(key, {}).update(value)
        else:
            into[key] = value


def parse_override(text: str) -> tuple[str, Any]:
    """Parse ``section.key=value`` (value in TOML syntax; bare words are strings)."""
    if "=" not in text:
        raise ConfigError(f"override {text!r} must look like section.key=value")
    key, raw = (s.strip() for s in text.split("=", 1))
    if not key:
        raise ConfigError(f"override {text!r} has an empty key")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def _nest(key: str, value: Any) -> dict[str, Any]:
    parts = key.split(".")
    if len(parts) > 2:
        raise ConfigError(f"override key {key!r} must be 'key' or 'section.key'")
    return {parts[0]: {parts[1]: value}} if len(parts) == 2 else {parts[0]: value}


def _read_table(cfg_path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(cfg_path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{cfg_path}: not valid TOML: {exc}") from None


def settings_from_dict(table: dict[str, Any]) -> Settings:
    """Validate a nested dict (the shape of ``Settings.to_dict()``) into Settings.

    Raises
    ------
    ConfigError
        The first problem, one line naming the key.
    """
    try:
        return Settings.model_validate(table)
    except ValidationError as exc:
        raise ConfigError(validation_message(exc)) from None


def load_settings(
    path: str | Path | None = None,
    overrides: list[str] | None = None,
    profile: str | None = None,
) -> Settings:
    """Read settings from TOML, apply a profile and CLI overrides, validate.

    Parameters
    ----------
    path : str or Path, optional
        TOML file; default ``pipeline.toml`` at the project root (defaults only if absent).
    overrides : list of str, optional
        ``section.key=value`` strings, applied last.
    profile : str, optional
        Name of a ``[profiles.<name>]`` table to apply (e.g. ``"paper"``).

    Raises
    ------
    ConfigError
        Unknown key, wrong type, impossible value, unreadable file or unknown profile.
    """
    merged: dict[str, Any] = {}
    table: dict[str, Any] = {}
    cfg_path = Path(path) if path is not None else DEFAULT_CONFIG_PATH
    if path is not None and not cfg_path.is_file():
        raise ConfigError(f"configuration file not found: {cfg_path}")
    if cfg_path.is_file():
        table = _read_table(cfg_path)
        _check_keys(table, str(cfg_path))
        _merge(merged, table)
    chosen = profile if profile is not None else merged.get("profile", "default")
    if chosen and chosen != "default":
        profiles = table.get("profiles", {})
        if chosen not in profiles:
            raise ConfigError(f"unknown profile {chosen!r} (defined: {sorted(profiles) or 'none'})")
        _check_keys(profiles[chosen], f"profile {chosen!r}")
        _merge(merged, profiles[chosen])
    merged["profile"] = chosen or "default"
    for text in overrides or []:
        key, value = parse_override(text)
        nested = _nest(key, value)
        _check_keys(nested, f"override {text!r}")
        _merge(merged, nested)
    return settings_from_dict(merged)


def write_effective_config(settings: Settings, out_dir: str | Path, name: str = CONFIG_FILE) -> Path:
    """Write the effective configuration of a run next to its outputs (atomic JSON)."""
    from pipeline.atomic import write_json_atomic

    return write_json_atomic(Path(out_dir) / name, settings.to_dict())
