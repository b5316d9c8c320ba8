"""Typed settings read from one TOML file (``pipeline.toml``), overridable from the CLI.

Every stage parameter lives here. ``load_settings`` rejects unknown keys, wrong
types and impossible values with one :class:`~pipeline.errors.ConfigError` that
names the key. Profiles (``[profiles.<name>.<section>]`` tables in the TOML) are
applied on top of the base sections, then ``section.key=value`` overrides.
"""

from __future__ import annotations

import dataclasses
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.errors import ConfigError

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parent.parent / "pipeline.toml"


@dataclass
class PathsSettings:
    """Where data, models and reports live (relative paths are relative to the working dir)."""

    raw_dir: str = "data/raw"
    processed_dir: str = "data/processed"
    models_dir: str = "models"
    reports_dir: str = "reports"
    #: Real public datasets (never copied into the repo).
    datasets_dir: str = "../shared/datasets"

    def validate(self) -> None:
        for name in ("raw_dir", "processed_dir", "models_dir", "reports_dir"):
            if not getattr(self, name):
                raise ConfigError(f"paths.{name} must not be empty")


@dataclass
class IngestSettings:
    """Reading and validating raw recordings."""

    source: str = "canonical"
    max_file_mb: float = 50.0
    min_frames: int = 15
    #: Plausible Kinect camera volume, metres: |x| ≤ max_abs_xy, |y| ≤ max_abs_xy, z in [z_min, z_max].
    max_abs_xy_m: float = 4.0
    z_min_m: float = 0.3
    z_max_m: float = 8.0
    #: A bone whose length varies more than this (robust CV = 1.4826·MAD/median over the
    #: recording) is implausible. Real Kinect v1 data reaches 0.5–0.76 where the sensor
    #: loses occluded limbs while bending (touch toes, pick up); see docs/INGEST.md.
    max_bone_length_cv: float = 0.8
    #: Bone lengths outside [min, max] metres (median over the recording) are implausible.
    min_bone_length_m: float = 0.02
    max_bone_length_m: float = 0.9
    #: Check for a mirrored skeleton (mapping.md §1.5, user facing the sensor).
    mirror_check: bool = True
    #: UTKinect segments are sampled sparsely (frame ids step 2–6 at 30 fps: a 0.7 s
    #: "throw" has 5 samples), so they get their own minimum (≥ 4 cubic-spline knots).
    utkinect_min_frames: int = 5
    #: UTKinect label file: "original" (actionLabel.txt) or "modified" (actionLabel_modified.txt).
    utkinect_labels: str = "original"
    #: Label set mapping raw motion names to classes (``pipeline.ingest.label_sets``,
    #: e.g. "kg10"); "" = every motion is its own class.
    label_set: str = ""

    def validate(self) -> None:
        from pipeline.ingest.label_sets import LABEL_SETS

        if self.label_set and self.label_set not in LABEL_SETS:
            raise ConfigError(
                f"ingest.label_set must be '' or one of {sorted(LABEL_SETS)}, got {self.label_set!r}"
            )
        if self.utkinect_min_frames < 2:
            raise ConfigError("ingest.utkinect_min_frames must be ≥ 2")
        if self.utkinect_labels not in ("original", "modified"):
            raise ConfigError("ingest.utkinect_labels must be 'original' or 'modified'")
        if self.max_bone_length_cv <= 0:
            raise ConfigError("ingest.max_bone_length_cv must be > 0")
        if self.max_abs_xy_m <= 0:
            raise ConfigError("ingest.max_abs_xy_m must be > 0")
        if self.source not in ("canonical", "kinder-gator", "utkinect", "irds"):
            raise ConfigError(
                f"ingest.source must be one of canonical, kinder-gator, utkinect, irds; got {self.source!r}"
            )
        if self.max_file_mb <= 0:
            raise ConfigError("ingest.max_file_mb must be > 0")
        if self.min_frames < 2:
            raise ConfigError("ingest.min_frames must be ≥ 2")
        if not self.z_min_m < self.z_max_m:
            raise ConfigError("ingest.z_min_m must be < ingest.z_max_m")
        if not 0 < self.min_bone_length_m < self.max_bone_length_m:
            raise ConfigError("ingest bone length bounds must satisfy 0 < min < max")


@dataclass
class SynthSettings:
    """The synthetic default corpus (``kinect-nao synth``; every parameter in docs/SYNTH.md)."""

    out_dir: str = "data/raw/synthetic"
    subjects: int = 10
    repetitions: int = 6
    seed: int = 0
    #: Motions to generate (names of ``pipeline.synth.MOTION_NAMES``); empty = all ten.
    motions: list[str] = field(default_factory=list)
    #: Noise-free recordings: nominal 30 Hz times, no drops, no noise, every joint tracked.
    clean: bool = False
    #: Subjects: stature uniform in [min, max] m; segment proportions × N(1, proportion_sd).
    stature_min_m: float = 1.50
    stature_max_m: float = 1.95
    proportion_sd: float = 0.03
    #: Sensor set-up: distance and height ranges (m), the subject's turn (± deg).
    camera_distance_min_m: float = 1.8
    camera_distance_max_m: float = 3.5
    camera_height_min_m: float = 0.6
    camera_height_max_m: float = 1.2
    user_yaw_max_deg: float = 20.0
    #: Sensor artefacts: σ multiplier, AR(1) coefficient, dropped frames, dropped
    #: bursts / occlusion episodes / spikes (Poisson means per recording).
    noise_scale: float = 1.0
    noise_ar_coef: float = 0.7
    drop_prob: float = 0.03
    burst_rate: float = 0.5
    occlusion_rate: float = 1.0
    spike_rate: float = 0.3

    def validate(self) -> None:
        if self.subjects < 1 or self.repetitions < 1:
            raise ConfigError("synth.subjects and synth.repetitions must be ≥ 1")
        from pipeline.synth.motions import MOTION_NAMES

        unknown = [m for m in self.motions if m not in MOTION_NAMES]
        if unknown:
            raise ConfigError(
                f"synth.motions: unknown motion(s) {', '.join(unknown)}; known: {', '.join(MOTION_NAMES)}"
            )
        if not 0.5 < self.stature_min_m <= self.stature_max_m < 2.5:
            raise ConfigError("synth.stature_min_m ≤ synth.stature_max_m required, within (0.5, 2.5) m")
        if not 0 <= self.proportion_sd <= 0.1:
            raise ConfigError("synth.proportion_sd must be in [0, 0.1]")
        if not 0.5 <= self.camera_distance_min_m <= self.camera_distance_max_m <= 4.5:
            raise ConfigError(
                "synth.camera_distance_min_m ≤ synth.camera_distance_max_m required, within the "
                "Kinect v2 range [0.5, 4.5] m"
            )
        if not 0 <= self.camera_height_min_m <= self.camera_height_max_m <= 2.5:
            raise ConfigError("synth.camera_height_min_m ≤ synth.camera_height_max_m required, within [0, 2.5] m")
        if not 0 <= self.user_yaw_max_deg < 60:
            raise ConfigError("synth.user_yaw_max_deg must be in [0, 60)")
        if self.noise_scale < 0:
            raise ConfigError("synth.noise_scale must be ≥ 0")
        if not 0 <= self.noise_ar_coef < 1:
            raise ConfigError("synth.noise_ar_coef must be in [0, 1)")
        if not 0 <= self.drop_prob < 0.5:
            raise ConfigError("synth.drop_prob must be in [0, 0.5)")
        for key in ("burst_rate", "occlusion_rate", "spike_rate"):
            if getattr(self, key) < 0:
                raise ConfigError(f"synth.{key} must be ≥ 0")


@dataclass
class PreprocessSettings:
    """Cubic-spline resampling, mapping and Savitzky-Golay smoothing."""

    sample_rate_hz: float = 30.0
    #: Use inferred (state 1) samples as spline knots ("use") or drop them ("drop").
    inferred: str = "use"
    #: Gaps longer than this (seconds) are recorded in the recording's quality fields.
    max_gap_s: float = 0.25
    savgol_order: int = 5
    savgol_window: int = 13
    #: Sequences shorter than the window: "shrink" the window to the largest odd
    #: length ≤ n that still exceeds the order, or "skip" smoothing.
    short_rule: str = "shrink"
    hip_yaw_pitch: str = "zero"  # "zero" | "estimate"
    ankle_mode: str = "flat"  # "flat" | "foot"
    #: "foot" ankle mode: AP0 = median foot angle over this many first valid frames
    #: (the recording is assumed to start in a neutral stance; mapping.md §2.6).
    foot_calibration_frames: int = 10
    #: Up axis of the pelvis frame P, from SpineBase to this joint (mapping.md §1.4:
    #: "SpineMid"). Kinect v1 sources use ``v1_pelvis_up``: their Spine joint (ingested
    #: as SpineMid) sits ~7 cm above HipCenter and ~35° behind the trunk axis, so the
    #: whole trunk ("SpineShoulder") defines P there (docs/PREPROCESS.md).
    pelvis_up: str = "SpineMid"
    v1_pelvis_up: str = "SpineShoulder"
    wrist_yaw: bool = False
    #: Recordings per Prefect task (keeps per-task overhead small).
    batch_size: int = 128

    def validate(self) -> None:
        if self.sample_rate_hz <= 0:
            raise ConfigError("preprocess.sample_rate_hz must be > 0")
        if self.inferred not in ("use", "drop"):
            raise ConfigError("preprocess.inferred must be 'use' or 'drop'")
        if self.max_gap_s <= 0:
            raise ConfigError("preprocess.max_gap_s must be > 0")
        if self.savgol_order < 0:
            raise ConfigError("preprocess.savgol_order must be ≥ 0")
        if self.savgol_window % 2 == 0:
            raise ConfigError(
                f"preprocess.savgol_window must be odd, got {self.savgol_window}"
            )
        if self.savgol_window <= self.savgol_order:
            raise ConfigError(
                f"preprocess.savgol_window ({self.savgol_window}) must be greater than "
                f"preprocess.savgol_order ({self.savgol_order})"
            )
        if self.short_rule not in ("shrink", "skip"):
            raise ConfigError("preprocess.short_rule must be 'shrink' or 'skip'")
        if self.hip_yaw_pitch not in ("zero", "estimate"):
            raise ConfigError("preprocess.hip_yaw_pitch must be 'zero' or 'estimate'")
        if self.ankle_mode not in ("flat", "foot"):
            raise ConfigError("preprocess.ankle_mode must be 'flat' or 'foot'")
        if self.batch_size < 1:
            raise ConfigError("preprocess.batch_size must be ≥ 1")
        if self.foot_calibration_frames < 1:
            raise ConfigError("preprocess.foot_calibration_frames must be ≥ 1")
        for key in ("pelvis_up", "v1_pelvis_up"):
            if getattr(self, key) not in ("SpineMid", "SpineShoulder"):
                raise ConfigError(f"preprocess.{key} must be 'SpineMid' or 'SpineShoulder'")


@dataclass
class TensorSettings:
    """Zero-padded (N, pad_length, n_features) tensors for the recognisers."""

    pad_length: int = 120
    pad_mode: str = "post"  # "post" | "pre" | "centre"
    #: Sequences longer than pad_length: "resample" (uniform time-normalisation
    #: down to pad_length) or "extend" (pad_length grows to the longest sequence).
    long_rule: str = "resample"
    feature_set: str = "paper14"

    def validate(self) -> None:
        from pipeline.joints import FEATURE_SETS

        if self.pad_length < 1:
            raise ConfigError(f"tensors.pad_length must be ≥ 1, got {self.pad_length}")
        if self.pad_mode not in ("post", "pre", "centre"):
            raise ConfigError("tensors.pad_mode must be 'post', 'pre' or 'centre'")
        if self.long_rule not in ("resample", "extend"):
            raise ConfigError("tensors.long_rule must be 'resample' or 'extend'")
        if self.feature_set not in FEATURE_SETS:
            raise ConfigError(
                f"tensors.feature_set must be one of {sorted(FEATURE_SETS)}, got {self.feature_set!r}"
            )


@dataclass
class TrainingSettings:
    """The 1D-CNN (paper Table V) and the evaluation protocol."""

    epochs: int = 60
    batch_size: int = 121
    #: 1e-3 in the fast default profile; the paper (``--profile paper``) uses 1e-4.
    learning_rate: float = 1e-3
    optimizer: str = "adam"
    #: Early stopping patience in epochs (0 = off: train all epochs, keep the best checkpoint).
    patience: int = 15
    dropout: float = 0.2
    kernel_size: int = 3
    pool_size: int = 3
    device: str = "auto"  # "auto" | "cpu" | "cuda"
    #: Seeds of the repeated evaluation (headline figures: mean ± 95 % CI over these).
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2, 3, 4])
    #: Splits evaluated: "random" (stratified 60/20/20) and/or "subject" (no subject shared).
    splits: list[str] = field(default_factory=lambda: ["subject", "random"])
    #: Run the Fig. 10 / Table VI experiments in the training flow.
    experiments: bool = False
    experiment_epochs: int = 60
    #: Which Fig. 10 / Table VI grid ``run_experiments`` uses: "reduced" (a few
    #: values per factor, for the default run) or "full" (the paper's ranges).
    experiment_grid: str = "reduced"

    def validate(self) -> None:
        if self.epochs < 1:
            raise ConfigError("training.epochs must be ≥ 1")
        if self.batch_size < 1:
            raise ConfigError("training.batch_size must be ≥ 1")
        if not 0 < self.learning_rate < 1:
            raise ConfigError("training.learning_rate must be in (0, 1)")
        if self.optimizer not in ("adam", "adamax", "nadam", "rmsprop", "sgd"):
            raise ConfigError(
                "training.optimizer must be one of adam, adamax, nadam, rmsprop, sgd"
            )
        if self.patience < 0:
            raise ConfigError("training.patience must be ≥ 0")
        if not 0 <= self.dropout < 1:
            raise ConfigError("training.dropout must be in [0, 1)")
        if self.kernel_size < 1 or self.pool_size < 1:
            raise ConfigError("training.kernel_size and training.pool_size must be ≥ 1")
        if self.device not in ("auto", "cpu", "cuda"):
            raise ConfigError("training.device must be 'auto', 'cpu' or 'cuda'")
        if not self.seeds:
            raise ConfigError("training.seeds must not be empty")
        bad = [s for s in self.splits if s not in ("random", "subject")]
        if bad or not self.splits:
            raise ConfigError("training.splits must be a non-empty list of 'random'/'subject'")
        if self.experiment_epochs < 1:
            raise ConfigError("training.experiment_epochs must be ≥ 1")
        if self.experiment_grid not in ("reduced", "full"):
            raise ConfigError("training.experiment_grid must be 'reduced' or 'full'")


@dataclass
class HMMSettings:
    """Discrete HMM baseline (Ajili et al.)."""

    n_states: int = 5
    n_symbols: int = 12
    n_iter: int = 50
    #: Probability mass mixed uniformly into every emission/transition row after
    #: fitting, so a symbol unseen in a class's training data never scores -inf.
    emission_floor: float = 1e-3

    def validate(self) -> None:
        if self.n_states < 1 or self.n_symbols < 2 or self.n_iter < 1:
            raise ConfigError("hmm.n_states ≥ 1, hmm.n_symbols ≥ 2 and hmm.n_iter ≥ 1 required")
        if not 0 <= self.emission_floor < 1:
            raise ConfigError("hmm.emission_floor must be in [0, 1)")


@dataclass
class MLPSettings:
    """MLP baseline (Jawed et al.)."""

    hidden_layers: list[int] = field(default_factory=lambda: [128, 64])
    features: str = "stats"  # "stats" (per-channel statistics) | "flat" (padded sequence)
    max_iter: int = 500

    def validate(self) -> None:
        if not self.hidden_layers or any(h < 1 for h in self.hidden_layers):
            raise ConfigError("mlp.hidden_layers must be a non-empty list of positive ints")
        if self.features not in ("stats", "flat"):
            raise ConfigError("mlp.features must be 'stats' or 'flat'")
        if self.max_iter < 1:
            raise ConfigError("mlp.max_iter must be ≥ 1")


@dataclass
class BalanceSettings:
    """ABTN balance control (paper §3.2)."""

    robot_version: str = "V5"  # "V5" | "V4"
    realz_min_m: float = -0.03
    realz_max_m: float = 0.09
    roll_threshold_deg: float = 2.0
    #: Extra safety margin required inside the support polygon, metres.
    margin_m: float = 0.0
    #: Roll control's range for RealY, the CoM's lateral offset from the stance ankle
    #: measured OUTWARD, metres (the sole less 2 cm each side; docs/BALANCE.md).
    realy_min_m: float = -0.018
    realy_max_m: float = 0.029
    #: Support phase: "both" (a lifted foot by foot heights, else the paper's hip-roll
    #: rule), "hip_roll" (the paper's rule only) or "feet" (foot heights only).
    support_rule: str = "both"
    #: A sole more than this above the other sole's plane is lifted, metres.
    lift_threshold_m: float = 0.01
    #: Support-phase runs shorter than this many frames are merged away (1 = off, the
    #: paper); only unconfirmed hip-roll single support and short double-support gaps
    #: between same-foot single support are changed (pipeline.robot.support.debounce_phases).
    min_phase_frames: int = 5
    #: Passes of Algorithm 1 + 2 with the CoM recomputed by FK between them (paper: i = 0..2).
    iterations: int = 3
    #: Newton steps per level (ankles, then hips) of the final full-FK CoM correction.
    correction_steps: int = 4

    def validate(self) -> None:
        if self.robot_version not in ("V5", "V4"):
            raise ConfigError("balance.robot_version must be 'V5' or 'V4'")
        if not self.realz_min_m < self.realz_max_m:
            raise ConfigError("balance.realz_min_m must be < balance.realz_max_m")
        if not self.realy_min_m < self.realy_max_m:
            raise ConfigError("balance.realy_min_m must be < balance.realy_max_m")
        if self.roll_threshold_deg < 0:
            raise ConfigError("balance.roll_threshold_deg must be ≥ 0")
        if self.margin_m < 0:
            raise ConfigError("balance.margin_m must be ≥ 0")
        if self.support_rule not in ("both", "hip_roll", "feet"):
            raise ConfigError("balance.support_rule must be 'both', 'hip_roll' or 'feet'")
        if self.lift_threshold_m <= 0:
            raise ConfigError("balance.lift_threshold_m must be > 0")
        if self.iterations < 1:
            raise ConfigError("balance.iterations must be ≥ 1")
        if self.min_phase_frames < 1:
            raise ConfigError("balance.min_phase_frames must be ≥ 1")
        if self.correction_steps < 0:
            raise ConfigError("balance.correction_steps must be ≥ 0")


@dataclass
class LibrarySettings:
    """Motion library: exemplar selection and exports (rule in docs/LIBRARY.md)."""

    weight_confidence: float = 0.4
    weight_typicality: float = 0.3
    weight_stability: float = 0.3
    #: Sakoe-Chiba band of the typicality DTW, as a fraction of normalised time
    #: (1.0 = unconstrained).
    dtw_band: float = 0.1
    #: Joints compared by the typicality DTW: a ``FEATURE_SETS`` name or "all" (NAO_JOINTS).
    dtw_feature_set: str = "paper14"
    #: Stability score = 1 − exp(−min_margin_after / stability_scale_m); 0 if any infeasible frame.
    stability_scale_m: float = 0.015
    #: NAOqi / ROS exports: time of the first keyframe, seconds (NAOqi needs times > 0;
    #: the robot moves from its current posture to the first pose in this time).
    lead_in_s: float = 0.5

    def validate(self) -> None:
        from pipeline.joints import FEATURE_SETS

        ws = (self.weight_confidence, self.weight_typicality, self.weight_stability)
        if any(w < 0 for w in ws) or sum(ws) <= 0:
            raise ConfigError("library weights must be ≥ 0 with a positive sum")
        if not 0 < self.dtw_band <= 1:
            raise ConfigError(f"library.dtw_band must be in (0, 1], got {self.dtw_band}")
        if self.dtw_feature_set != "all" and self.dtw_feature_set not in FEATURE_SETS:
            raise ConfigError(
                f"library.dtw_feature_set must be 'all' or one of {sorted(FEATURE_SETS)}, "
                f"got {self.dtw_feature_set!r}"
            )
        if self.stability_scale_m <= 0:
            raise ConfigError("library.stability_scale_m must be > 0")
        if self.lead_in_s <= 0:
            raise ConfigError("library.lead_in_s must be > 0 (NAOqi keyframe times must be > 0)")


@dataclass
class FlowSettings:
    """How the Prefect flows execute (the scale-out path is Dask via prefect-dask)."""

    #: "thread" (Prefect's ThreadPoolTaskRunner) or "dask" (prefect-dask's DaskTaskRunner).
    task_runner: str = "thread"
    max_workers: int = 2
    #: Address of an existing Dask scheduler ("" = start a local cluster with max_workers).
    dask_address: str = ""

    def validate(self) -> None:
        if self.task_runner not in ("thread", "dask"):
            raise ConfigError("flows.task_runner must be 'thread' or 'dask'")
        if self.max_workers < 1:
            raise ConfigError("flows.max_workers must be ≥ 1")


@dataclass
class Settings:
    """All settings of a run."""

    seed: int = 0
    profile: str = "default"
    paths: PathsSettings = field(default_factory=PathsSettings)
    ingest: IngestSettings = field(default_factory=IngestSettings)
    synth: SynthSettings = field(default_factory=SynthSettings)
    preprocess: PreprocessSettings = field(default_factory=PreprocessSettings)
    tensors: TensorSettings = field(default_factory=TensorSettings)
    training: TrainingSettings = field(default_factory=TrainingSettings)
    hmm: HMMSettings = field(default_factory=HMMSettings)
    mlp: MLPSettings = field(default_factory=MLPSettings)
    balance: BalanceSettings = field(default_factory=BalanceSettings)
    library: LibrarySettings = field(default_factory=LibrarySettings)
    flows: FlowSettings = field(default_factory=FlowSettings)

    def validate(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if dataclasses.is_dataclass(value):
                value.validate()

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every setting (for the effective-config file)."""
        return dataclasses.asdict(self)


_SECTION_TYPES: dict[str, type] = {
    name: hint for name, hint in typing.get_type_hints(Settings).items() if dataclasses.is_dataclass(hint)
}


def _check_type(key: str, value: Any, hint: Any) -> Any:
    """Return ``value`` coerced to ``hint`` or raise ConfigError naming ``key``."""
    origin = typing.get_origin(hint)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key} must be a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key} must be an integer, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key} must be true or false, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key} must be a string, got {value!r}")
        return value
    if origin is list:
        (inner,) = typing.get_args(hint)
        if not isinstance(value, list):
            raise ConfigError(f"{key} must be a list, got {value!r}")
        return [_check_type(f"{key}[{i}]", v, inner) for i, v in enumerate(value)]
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(hint):
            try:
                return _check_type(key, value, arg)
            except ConfigError:
                continue
        raise ConfigError(f"{key} has the wrong type: {value!r}")
    return value


def _apply(settings: Settings, table: dict[str, Any], where: str) -> None:
    """Apply a nested TOML-like table onto ``settings`` with strict checking."""
    top_hints = typing.get_type_hints(Settings)
    for key, value in table.items():
        if key == "profiles":
            continue
        if key not in top_hints:
            raise ConfigError(f"{where}: unknown key {key!r} (known: {sorted(top_hints)})")
        if key in _SECTION_TYPES:
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: [{key}] must be a table")
            section = getattr(settings, key)
            hints = typing.get_type_hints(type(section))
            for sub, subval in value.items():
                if sub not in hints:
                    raise ConfigError(
                        f"{where}: unknown key {key}.{sub} (known: {sorted(hints)})"
                    )
                setattr(section, sub, _check_type(f"{key}.{sub}", subval, hints[sub]))
        else:
            setattr(settings, key, _check_type(key, value, top_hints[key]))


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
    settings = Settings()
    table: dict[str, Any] = {}
    cfg_path = Path(path) if path is not None else DEFAULT_CONFIG_PATH
    if path is not None and not cfg_path.is_file():
        raise ConfigError(f"configuration file not found: {cfg_path}")
    if cfg_path.is_file():
        try:
            table = tomllib.loads(cfg_path.read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{cfg_path}: not valid TOML: {exc}") from None
        _apply(settings, table, str(cfg_path))
    chosen = profile if profile is not None else settings.profile
    if chosen and chosen != "default":
        profiles = table.get("profiles", {})
        if chosen not in profiles:
            raise ConfigError(
                f"unknown profile {chosen!r} (defined: {sorted(profiles) or 'none'})"
            )
        _apply(settings, profiles[chosen], f"profile {chosen!r}")
    settings.profile = chosen or "default"
    for text in overrides or []:
        key, value = parse_override(text)
        _apply(settings, _nest(key, value), f"override {text!r}")
    settings.validate()
    return settings


def write_effective_config(settings: Settings, out_dir: str | Path, name: str = "config.json") -> Path:
    """Write the effective configuration of a run next to its outputs (atomic JSON)."""
    from pipeline.atomic import write_json_atomic

    return write_json_atomic(Path(out_dir) / name, settings.to_dict())
