"""Generate the synthetic Kinect v2 corpus: subjects × motions × repetitions.

One recording = subject (body, stance, style) + motion script (keyframes for this
repetition) → minimum-jerk channels at the frame timestamps → balanced skeleton in
the world frame → Kinect camera space → sensor artefacts. Every stage draws from its
own seeded stream (:mod:`pipeline.synth.seeding`), so the same seed gives the same
bytes, and a recording does not depend on how many others are generated.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict, Unpack

import numpy as np
import pandas as pd

from pipeline.atomic import write_json_atomic, write_with_atomic
from pipeline.config import SynthSettings
from pipeline.errors import ConfigError
from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.joints import TRACKED
from pipeline.layout import GENERATOR_FILE, MANIFEST_FILE, contacts_sidecar
from pipeline.recording import Recording
from pipeline.synth import anthropometry, body_model, keyframes, sensor
from pipeline.synth import motions as motions_module
from pipeline.synth.body_model import BodyState, balanced_skeleton
from pipeline.synth.camera import (
    CameraModel,
    CameraPlacement,
    kinect_from_world,
    repetition_placement,
    sample_session,
)
from pipeline.synth.keyframes import MotionPlan, plan_motion
from pipeline.synth.motions import MOTION_NAMES, MOTIONS
from pipeline.synth.seeding import Stream, rng_for
from pipeline.synth.sensor import (
    SensorModel,
    SensorOutput,
    apply_sensor_model,
    nominal_times,
    sample_frame_times,
)
from pipeline.synth.subjects import PopulationModel, Subject, sample_subject, subject_label

#: Bumped whenever the same seed would give different data.
GENERATOR_VERSION = "1.0.0"
DATASET = "synthetic"
SOURCE = "synthetic"
RECORDING_ID_RE = re.compile(r"^syn_s\d+_[a-z_]+_r\d+$")


@dataclass
class Simulation:
    """Everything behind one synthetic recording (for tests and diagnostics).

    Attributes
    ----------
    recording : Recording
        What is written to disk (dropped frames removed).
    subject : Subject
    plan : MotionPlan
    placement : CameraPlacement
    time_s : ndarray, shape (n,), seconds
        Timestamps of all nominal frames (dropped ones included).
    keep : ndarray, shape (n,), bool
        Delivered frames.
    channels : ndarray, shape (n, N_CHANNELS)
        Joint-space channels at ``time_s``.
    body : BodyState
        Noise-free skeleton in the world frame (floor z = 0), all nominal frames.
    kinect_clean : ndarray, shape (n, 25, 3), metres
        Noise-free joints in Kinect camera space.
    sensor : SensorOutput or None
        Artefacts (None for a clean recording).
    """

    recording: Recording
    subject: Subject
    plan: MotionPlan
    placement: CameraPlacement
    time_s: np.ndarray
    keep: np.ndarray
    channels: np.ndarray
    body: BodyState
    kinect_clean: np.ndarray
    sensor: SensorOutput | None


def recording_id(subject: str, motion: str, repetition: int) -> str:
    """``syn_s03_squat_r2``."""
    return f"syn_{subject}_{motion}_r{repetition}"


def make_subject(
    seed: int,
    index: int,
    n_subjects: int = 10,
    population: PopulationModel | None = None,
    camera: CameraModel | None = None,
) -> tuple[Subject, CameraPlacement]:
    """Subject ``index`` (1-based) and her session's sensor set-up."""
    rng = rng_for(seed, Stream.SUBJECT, index)
    subject = sample_subject(rng, index, subject_label(index, n_subjects), population)
    return subject, sample_session(rng, subject.dims.stature, camera)


def _check_motion(motion: str) -> int:
    if motion not in MOTIONS:
        raise ConfigError(f"unknown motion {motion!r}; known: {', '.join(MOTION_NAMES)}")
    return MOTION_NAMES.index(motion)


def plan_for(seed: int, subject: Subject, motion: str, repetition: int) -> MotionPlan:
    """Return the keyframe plan of one repetition (cheap: no body, no sensor)."""
    m = _check_motion(motion)
    style_rng = rng_for(seed, Stream.MOTION_STYLE, subject.index, m)
    rep_rng = rng_for(seed, Stream.REPETITION, subject.index, m, repetition)
    script = MOTIONS[motion](subject, style_rng, rep_rng)
    return plan_motion(script, subject, rep_rng)


def simulate_recording(
    seed: int,
    subject_index: int,
    motion: str,
    repetition: int,
    *,
    n_subjects: int = 10,
    clean: bool = False,
    population: PopulationModel | None = None,
    camera: CameraModel | None = None,
    sensor_model: SensorModel | None = None,
    made_subject: tuple[Subject, CameraPlacement] | None = None,
) -> Simulation:
    """Simulate one recording.

    Parameters
    ----------
    seed : int
        Corpus seed.
    subject_index : int
        1-based subject number.
    motion : str
        One of ``MOTION_NAMES``.
    repetition : int
        1-based repetition number.
    n_subjects : int
        Corpus size (only sets the width of the subject label).
    clean : bool
        No sensor artefacts: nominal 30 Hz timestamps, no drops, no noise, all tracked.
    population, camera, sensor_model : optional
        Model parameters (defaults: :class:`PopulationModel`, :class:`CameraModel`,
        :class:`SensorModel`).
    made_subject : (Subject, CameraPlacement), optional
        The subject and session already made by :func:`make_subject` (saves redrawing them).

    Returns
    -------
    Simulation
    """
    m = _check_motion(motion)
    sensor_model = sensor_model or SensorModel()
    subj, session = made_subject or make_subject(
        seed, subject_index, n_subjects, population, camera
    )
    plan = plan_for(seed, subj, motion, repetition)
    placement = repetition_placement(
        rng_for(seed, Stream.PLACEMENT, subj.index, m, repetition), session, camera
    )
    sensor_rng = rng_for(seed, Stream.SENSOR, subj.index, m, repetition)
    t, keep = _frame_times(plan.n_frames, clean, sensor_rng, sensor_model)
    channels = plan.channels(t)
    body = balanced_skeleton(subj.dims, subj.stance, channels, plan.planted)
    kinect = kinect_from_world(body.positions, placement)
    out = None if clean else _sensor_pass(kinect, t, keep, sensor_rng, sensor_model, subj)
    extra = _generator_extra(seed, clean, subj, placement, plan.n_frames, keep)
    rec = _synthetic_recording(subj, motion, repetition, kinect, out, t, keep, extra)
    return Simulation(rec, subj, plan, placement, t, keep, channels, body, kinect, out)


def _generator_extra(
    seed: int,
    clean: bool,
    subject: Subject,
    placement: CameraPlacement,
    n_frames: int,
    keep: np.ndarray,
) -> dict:
    """``Recording.extra`` of a synthetic recording (generator, seed, stature m, camera)."""
    return {
        "generator_version": GENERATOR_VERSION,
        "seed": seed,
        "clean": clean,
        "stature_m": subject.dims.stature,
        "camera": placement.to_dict(),
        "n_frames_nominal": n_frames,
        "n_dropped": int((~keep).sum()),
    }


def _frame_times(
    n_frames: int, clean: bool, rng: np.random.Generator, sensor_model: SensorModel
) -> tuple[np.ndarray, np.ndarray]:
    """Frame times (seconds) and delivered frames, shape (n_frames,): nominal when ``clean``."""
    if clean:
        return nominal_times(n_frames, sensor_model.frame_rate_hz), np.ones(n_frames, dtype=bool)
    return sample_frame_times(n_frames, rng, sensor_model)


def _synthetic_recording(
    subject: Subject,
    motion: str,
    repetition: int,
    kinect: np.ndarray,
    sensed: SensorOutput | None,
    t: np.ndarray,
    keep: np.ndarray,
    extra: dict,
) -> Recording:
    """Return the :class:`Recording` of a simulation: the frames the sensor delivered.

    Parameters
    ----------
    subject : Subject
    motion : str
    repetition : int
    kinect : numpy.ndarray, shape (n, 25, 3)
        Noise-free joints in the camera frame, metres (the recording of a clean run).
    sensed : SensorOutput or None
        The sensor's output; None for a clean run (every joint tracked).
    t, keep : numpy.ndarray, shape (n,)
        Frame times (seconds) and the frames delivered.
    extra : dict
        ``Recording.extra``.

    Returns
    -------
    Recording
    """
    if sensed is None:
        positions, states = kinect, np.full(kinect.shape[:2], TRACKED, dtype=np.int8)
    else:
        positions, states = sensed.positions, sensed.states
    return Recording(
        recording_id=recording_id(subject.label, motion, repetition),
        time_s=t[keep],
        positions=positions[keep],
        states=states[keep],
        dataset=DATASET,
        subject=subject.label,
        motion=motion,
        repetition=repetition,
        source=SOURCE,
        kinect_version=2,
        extra=extra,
    )


def _sensor_pass(
    kinect: np.ndarray,
    t: np.ndarray,
    keep: np.ndarray,
    rng: np.random.Generator,
    sensor_model: SensorModel,
    subject: Subject,
) -> SensorOutput:
    """Return the sensor artefacts on the noise-free Kinect-frame skeleton, with the frame times.

    Parameters
    ----------
    kinect : numpy.ndarray, shape (n_frames, 25, 3)
        Noise-free joint positions in the camera frame, metres.
    t, keep : numpy.ndarray, shape (n_frames,)
        Frame times (seconds) and the frames the sensor delivered.
    rng : numpy.random.Generator
        The recording's sensor stream.
    sensor_model : SensorModel
    subject : Subject
        Sets the torso radius of self-occlusion (0.4 × shoulder spacing, metres).

    Returns
    -------
    SensorOutput
        With ``time_s`` and ``keep`` set to ``t`` and ``keep``.
    """
    out = apply_sensor_model(
        kinect, rng, sensor_model, torso_radius=0.4 * subject.dims.shoulder_spacing
    )
    out.time_s, out.keep = t, keep
    return out


#: A swing foot whose Ankle, Foot or heel point is more than this from where it is
#: planted (world frame, noise-free) is off the floor in the ground truth, metres.
CONTACT_TOLERANCE_M = 0.01
#: Columns of ``<id>.contacts.csv`` (contract C1).
CONTACT_CSV_COLUMNS = ("frame_time_s", "contact_left", "contact_right")


def ground_truth_contacts(sim: Simulation, tolerance_m: float = CONTACT_TOLERANCE_M) -> np.ndarray:
    """Return the generator's own foot contacts, per nominal frame.

    A planted foot (``plan.planted``) never moves: in contact throughout. The swing
    leg's foot starts planted (leg channels are changes from the planted posture and
    start at 0) and is in contact while its Ankle, Foot and heel points stay within
    ``tolerance_m`` of their planted positions (the first frame's).

    Parameters
    ----------
    sim : Simulation
    tolerance_m : float
        Metres.

    Returns
    -------
    ndarray, shape (n_nominal, 2), bool
        Left, right; rows for ``sim.time_s`` (use ``sim.keep`` for the delivered frames).
    """
    from pipeline.joints import JOINT_INDEX

    out = np.ones((sim.time_s.shape[0], 2), dtype=bool)
    for k, side in enumerate(("Left", "Right")):
        if sim.plan.planted[k]:
            continue
        pts = np.stack(
            [sim.body.positions[:, JOINT_INDEX[f"Ankle{side}"]],
             sim.body.positions[:, JOINT_INDEX[f"Foot{side}"]], sim.body.heels[:, k]], axis=1,
        )  # fmt: skip
        moved = np.linalg.norm(pts - pts[:1], axis=2).max(axis=1)
        out[:, k] = moved <= tolerance_m
    return out


def contacts_table(sim: Simulation) -> pd.DataFrame:
    """``<id>.contacts.csv`` content: the delivered frames' times and 0/1 contacts."""
    gt = ground_truth_contacts(sim)[sim.keep]
    return pd.DataFrame(
        {"frame_time_s": sim.time_s[sim.keep], "contact_left": gt[:, 0].astype(np.int8),
         "contact_right": gt[:, 1].astype(np.int8)},
        columns=list(CONTACT_CSV_COLUMNS),
    )  # fmt: skip


def contacts_path(recording_path: str | Path) -> Path:
    """``<id>.contacts.csv`` beside ``<id>.csv`` (:func:`pipeline.layout.contacts_sidecar`)."""
    return contacts_sidecar(recording_path)


def write_contacts_csv(sim: Simulation, recording_path: str | Path) -> Path:
    """Write the ground-truth contacts of ``sim`` beside its recording CSV, atomically."""
    table = contacts_table(sim)
    return write_with_atomic(
        contacts_path(recording_path),
        lambda tmp: table.to_csv(tmp, index=False, float_format="%.5f"),
    )


def read_contacts_csv(path: str | Path) -> pd.DataFrame:
    """Read a ``<id>.contacts.csv`` (``frame_time_s`` float, contacts as bool)."""
    df = pd.read_csv(path)
    for c in CONTACT_CSV_COLUMNS[1:]:
        df[c] = df[c].astype(bool)
    return df


def generate_recording(
    seed: int, subject_index: int, motion: str, repetition: int, **kwargs: Any
) -> Recording:
    """One synthetic recording (see :func:`simulate_recording` for the parameters)."""
    return simulate_recording(seed, subject_index, motion, repetition, **kwargs).recording


def _motions(motions: Sequence[str] | None) -> tuple[str, ...]:
    chosen = tuple(motions) if motions else MOTION_NAMES
    for m in chosen:
        _check_motion(m)
    return chosen


class CorpusOptions(TypedDict, total=False):
    """Keyword options of every corpus generator (defaults: :func:`iter_simulations`).

    ``motions`` (subset of ``MOTION_NAMES``; default all ten), ``clean`` (noise-free
    recordings), ``population``, ``camera``, ``sensor_model`` (model parameters).
    """

    motions: Sequence[str] | None
    clean: bool
    population: PopulationModel | None
    camera: CameraModel | None
    sensor_model: SensorModel | None


def iter_corpus(
    subjects: int = 10, repetitions: int = 6, seed: int = 0, **options: Unpack[CorpusOptions]
) -> Iterator[tuple[Subject, CameraPlacement, list[Recording]]]:
    """Yield ``(subject, session, [Recording, ...])`` per subject, motions × repetitions in order."""
    for subj, session, sims in iter_simulations(subjects, repetitions, seed, **options):
        yield subj, session, [sim.recording for sim in sims]


def iter_simulations(
    subjects: int = 10,
    repetitions: int = 6,
    seed: int = 0,
    *,
    motions: Sequence[str] | None = None,
    clean: bool = False,
    population: PopulationModel | None = None,
    camera: CameraModel | None = None,
    sensor_model: SensorModel | None = None,
) -> Iterator[tuple[Subject, CameraPlacement, list[Simulation]]]:
    """As :func:`iter_corpus`, with the whole :class:`Simulation` of each recording."""
    if subjects < 1 or repetitions < 1:
        raise ConfigError("subjects and repetitions must be ≥ 1")
    chosen = _motions(motions)
    for s in range(1, subjects + 1):
        subj = make_subject(seed, s, subjects, population, camera)
        sims = [
            simulate_recording(
                seed, s, motion, r, n_subjects=subjects, clean=clean, population=population,
                camera=camera, sensor_model=sensor_model, made_subject=subj,
            )
            for motion in chosen
            for r in range(1, repetitions + 1)
        ]  # fmt: skip
        yield subj[0], subj[1], sims


def generate_corpus(
    subjects: int = 10, repetitions: int = 6, seed: int = 0, **options: Unpack[CorpusOptions]
) -> list[Recording]:
    """Return the synthetic corpus in memory: ``subjects × len(motions) × repetitions`` recordings.

    Parameters
    ----------
    subjects, repetitions : int
        Counts (≥ 1); subjects are ``s01…``, repetitions ``r1…``.
    seed : int
    **options
        :class:`CorpusOptions`: ``motions`` (subset of ``MOTION_NAMES``, default all ten),
        ``clean`` (noise-free recordings, see :func:`simulate_recording`),
        ``population``, ``camera``, ``sensor_model`` (model parameters).

    Returns
    -------
    list of Recording
        Ordered by subject, motion, repetition.
    """
    return [rec for _, _, recs in iter_corpus(subjects, repetitions, seed, **options) for rec in recs]


def generator_parameters(
    subjects: int,
    repetitions: int,
    seed: int,
    motions: Sequence[str],
    clean: bool,
    population: PopulationModel,
    camera: CameraModel,
    sensor_model: SensorModel,
) -> dict:
    """Every parameter of a corpus, for ``generator.json``."""
    return {
        "generator": "pipeline.synth",
        "version": GENERATOR_VERSION,
        "note": "Synthetic Kinect v2 skeletons from a kinematic human body model with a sensor-artefact model; not recordings of real people.",
        "dataset": DATASET,
        "source": SOURCE,
        "seed": seed,
        "subjects": subjects,
        "repetitions": repetitions,
        "motions": list(motions),
        "clean": clean,
        "frame_rate_hz": sensor_model.frame_rate_hz,
        "min_frames": keyframes.MIN_FRAMES,
        "max_frames": keyframes.MAX_FRAMES,
        "idle_s": list(keyframes.IDLE_S),
        "late_prob": keyframes.LATE_PROB,
        "late_s": list(keyframes.LATE_S),
        "half_hearted_prob": motions_module.SLOPPY_PROB,
        "half_hearted_scale": list(motions_module.SLOPPY_SCALE),
        "target_gain": motions_module.TARGET_GAIN,
        "population": population.to_dict(),
        "camera": camera.to_dict(),
        "sensor": sensor_model.to_dict(),
        "body_model": {
            "drillis_contini_fractions": anthropometry.DRILLIS_CONTINI,
            "kinect_placement_fractions": anthropometry.KINECT_PLACEMENT,
            "segment_mass_dempster": {k: list(v) for k, v in anthropometry.SEGMENT_MASS.items()},
            "shrug_fraction": body_model.SHRUG_FRACTION,
            "knee_min_flex_rad": float(body_model.KNEE_MIN_FLEX),
            "sway_amplitude": keyframes.SWAY_AMPLITUDE,
            "sway_frequency_hz": list(keyframes.SWAY_FREQUENCY_HZ),
        },
        "sensor_tables": {
            "joint_noise_mm": sensor.JOINT_NOISE_MM,
            "noise_clusters": {k: list(v) for k, v in sensor.NOISE_CLUSTERS.items()},
        },
    }


def write_corpus(
    out_dir: str | Path,
    subjects: int = 10,
    repetitions: int = 6,
    seed: int = 0,
    *,
    progress: Callable[[str], None] | None = None,
    **options: Unpack[CorpusOptions],
) -> Path:
    """Generate the corpus and write it as canonical CSVs + ``manifest.csv`` + ``generator.json``.

    Beside each ``<id>.csv`` goes ``<id>.contacts.csv``, the generator's ground-truth
    foot contacts (:func:`contacts_table`; ingest skips these sidecars). Files are
    written atomically; ``syn_*.csv`` files (and sidecars) of an earlier, larger corpus
    that are not part of this one are removed so the folder matches its manifest.

    Parameters
    ----------
    out_dir : str or Path
    subjects, repetitions, seed, **options
        As :func:`generate_corpus`.
    progress : callable, optional
        Called with one line of text per subject.

    Returns
    -------
    Path
        The manifest.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    population = options.get("population") or PopulationModel()
    camera = options.get("camera") or CameraModel()
    sensor_model = options.get("sensor_model") or SensorModel()
    chosen, clean = _motions(options.get("motions")), bool(options.get("clean"))
    rows, subject_info = [], []
    for subj, session, sims in iter_simulations(
        subjects, repetitions, seed, motions=chosen, clean=clean, population=population,
        camera=camera, sensor_model=sensor_model,
    ):  # fmt: skip
        rows += _write_simulations(out, sims)
        subject_info.append(subj.to_dict() | {"camera_session": session.to_dict()})
        if progress:
            frames = sum(sim.recording.n_frames for sim in sims)
            progress(
                f"synth: {subj.label} ({subj.index}/{subjects}): {len(sims)} recordings, {frames} frames"
            )
    manifest = write_manifest(rows, out / MANIFEST_FILE)
    params = generator_parameters(
        subjects, repetitions, seed, chosen, clean, population, camera, sensor_model
    )
    params["n_recordings"] = len(rows)
    params["subjects_sampled"] = subject_info
    write_json_atomic(out / GENERATOR_FILE, params)
    _remove_stale_files(out, {r["path"] for r in rows})
    return manifest


def _write_simulations(out: Path, sims: list[Simulation]) -> list[dict]:
    """Write each simulation's ``<id>.csv`` and ``<id>.contacts.csv``; their manifest rows."""
    rows = []
    for sim in sims:
        rel = f"{sim.recording.recording_id}.csv"
        write_canonical_csv(sim.recording, out / rel)
        write_contacts_csv(sim, out / rel)
        rows.append(manifest_row(sim.recording, rel))
    return rows


def _remove_stale_files(out: Path, current: set[str]) -> None:
    """Remove ``syn_*.csv`` files (and contact sidecars) of ``out`` not listed in ``current``."""
    for stale in sorted(out.glob("syn_*.csv")):
        stem = stale.name.removesuffix(".csv").removesuffix(".contacts")
        if f"{stem}.csv" not in current and RECORDING_ID_RE.match(stem):
            stale.unlink()


def models_from_settings(settings: SynthSettings) -> dict:
    """Keyword arguments of :func:`generate_corpus` / :func:`write_corpus` from ``[synth]`` settings."""
    return {
        "motions": tuple(settings.motions) or None,
        "clean": settings.clean,
        "population": PopulationModel(
            stature_min_m=settings.stature_min_m,
            stature_max_m=settings.stature_max_m,
            proportion_sd=settings.proportion_sd,
        ),
        "camera": CameraModel(
            distance_min_m=settings.camera_distance_min_m,
            distance_max_m=settings.camera_distance_max_m,
            height_min_m=settings.camera_height_min_m,
            height_max_m=settings.camera_height_max_m,
            user_yaw_max_deg=settings.user_yaw_max_deg,
        ),
        "sensor_model": SensorModel(
            noise_scale=settings.noise_scale,
            noise_ar_coef=settings.noise_ar_coef,
            drop_prob=settings.drop_prob,
            burst_rate=settings.burst_rate,
            occlusion_rate=settings.occlusion_rate,
            spike_rate=settings.spike_rate,
        ),
    }


def write_corpus_from_settings(
    settings: SynthSettings,
    out_dir: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """:func:`write_corpus` configured by ``[synth]`` (what ``make run`` uses when data/raw is empty).

    Parameters
    ----------
    settings : SynthSettings
    out_dir : str or Path, optional
        Default ``settings.out_dir``.
    progress : callable, optional

    Returns
    -------
    Path
        The manifest.
    """
    return write_corpus(
        out_dir if out_dir is not None else settings.out_dir,
        settings.subjects,
        settings.repetitions,
        settings.seed,
        progress=progress,
        **models_from_settings(settings),
    )
