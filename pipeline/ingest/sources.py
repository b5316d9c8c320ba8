"""Source formats → discovered items → validated Recordings + ledger rows.

Sources: ``"canonical"`` (``manifest.csv`` files anywhere under the raw folder,
each listing canonical CSVs beside it), ``"kinder-gator"``, ``"utkinect"`` (one
item per labelled segment) and ``"irds"``. The flow is::

    items, rows = discover(source, raw_dir, settings)   # rows: failed at discovery
    recs, more = ingest_items(items, settings)          # never raises for a bad file
    write_ledger(rows + more, "data/processed/recordings.parquet")

Every raw file ends in exactly one ledger row (processed or quarantined).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pandas as pd

from pipeline.config import IngestSettings
from pipeline.errors import ConfigError, DataContractError, InputFileError, PipelineError
from pipeline.ingest import canonical, irds, kinder_gator, utkinect
from pipeline.ingest.label_sets import LABEL_SET_DATASET, LABEL_SETS, label_for
from pipeline.ingest.ledger import (
    PROCESSED,
    QUARANTINED,
    ledger_frame,
    ledger_row,
    quarantine_row,
)
from pipeline.ingest.rawfile import read_raw_text
from pipeline.ingest.validate import validate_recording
from pipeline.layout import CONTACTS_SUFFIX, MANIFEST_FILE
from pipeline.options import SourceFormat, options_of
from pipeline.recording import Recording, sha256_file

SOURCES: tuple[str, ...] = options_of(SourceFormat)
MANIFEST_NAME = MANIFEST_FILE
#: Sidecar files beside canonical CSVs that are not recordings (the synthetic
#: generator's ground-truth foot contacts, ``<id>.contacts.csv``): never strays.
SIDECAR_SUFFIXES: tuple[str, ...] = (CONTACTS_SUFFIX,)

#: Progress callback: (items done, items in all).
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class RawItem:
    """One unit to load: a raw file, or (UTKinect) one labelled segment of a file.

    Attributes
    ----------
    item_id : str
        The recording id it will get.
    source : str
        One of ``SOURCES``.
    path : str
        The raw file.
    metadata : dict
        ``dataset``, ``subject``, ``motion``, ``repetition``, ``label``, ``extra``
        and, for UTKinect, ``recording``, ``start``, ``end``.
    """

    item_id: str
    source: str
    path: str
    metadata: dict[str, Any] = field(default_factory=dict, hash=False)


def write_items(items: Sequence[RawItem], path: str | Path) -> Path:
    """Record the raw items of a run (``items.json``) so later stages can re-read one recording."""
    from dataclasses import asdict

    from pipeline.atomic import write_json_atomic

    return write_json_atomic(Path(path), [asdict(it) for it in items])


def read_items(path: str | Path) -> dict[str, RawItem]:
    """recording_id → :class:`RawItem` from an ``items.json``."""
    import json

    return {d["item_id"]: RawItem(**d) for d in json.loads(Path(path).read_text(encoding="utf-8"))}


def dataset_name(source: str, raw_dir: str | Path, label_set: str | None) -> str:
    """Return the short dataset name used in output folders and metric tables.

    The label set's name when there is one (``kg10``); for canonical data the one
    ``dataset`` its manifests name (``synthetic`` for the generated corpus), else the raw
    folder's name; otherwise the source name (``kinder-gator``, ``utkinect``, ``irds``).
    So the console and the output folders say ``poses`` for a canonical ``poses`` corpus
    in ``data/raw``, never ``synthetic``.
    """
    if label_set:
        return label_set
    if source != "canonical":
        return source
    raw = Path(raw_dir).resolve()
    named: set[str] = set()
    for manifest in sorted(raw.rglob(MANIFEST_NAME)) if raw.is_dir() else []:
        try:
            values = pd.read_csv(manifest, usecols=["dataset"], dtype=str)["dataset"]
        except (OSError, ValueError, pd.errors.ParserError):
            continue
        named.update(v.strip() for v in values.dropna() if v.strip())
    if len(named) == 1:
        return named.pop()
    return raw.name


# --------------------------------------------------------------------------- discovery


def _check_source(source: str) -> None:
    if source not in SOURCES:
        raise ConfigError(f"unknown source {source!r} (known: {', '.join(SOURCES)})")


def _resolve_label_set(source: str, label_set: str | None, settings: IngestSettings) -> str | None:
    chosen = label_set if label_set is not None else (settings.label_set or None)
    if chosen is None or chosen == "":
        return None
    if chosen not in LABEL_SETS:
        raise ConfigError(f"unknown label set {chosen!r} (known: {', '.join(sorted(LABEL_SETS))})")
    dataset = LABEL_SET_DATASET[chosen]
    if source != dataset:
        raise ConfigError(f"label set {chosen!r} is for source {dataset!r}, not {source!r}")
    return chosen


def _safe_sha256(path: str | Path) -> str:
    try:
        return sha256_file(path) if Path(path).is_file() else ""
    except OSError:
        return ""


def _row_from_item(item: RawItem, code: str, reason: str) -> dict[str, Any]:
    meta = item.metadata
    return quarantine_row(
        {
            "recording_id": item.item_id,
            "dataset": meta.get("dataset", ""),
            "subject": str(meta.get("subject", "")),
            "motion": str(meta.get("motion", "")),
            "label": str(meta.get("label", meta.get("motion", ""))),
            "repetition": int(meta.get("repetition", 0)),
            "source": str(meta.get("origin", item.source)),
            "source_path": item.path,
            "source_sha256": _safe_sha256(item.path),
            "kinect_version": int(meta.get("kinect_version", 0)),
        },
        code,
        reason,
    )


def _discover_canonical(
    raw_dir: Path, settings: IngestSettings
) -> tuple[list[RawItem], list[dict[str, Any]]]:
    manifests = sorted(raw_dir.rglob(MANIFEST_NAME))
    if not manifests:
        raise InputFileError(raw_dir, f"no {MANIFEST_NAME} in this folder or below", "no_manifest")
    items: list[RawItem] = []
    rows: list[dict[str, Any]] = []
    first_seen: dict[str, str] = {}
    listed: set[Path] = set()
    for manifest in manifests:
        try:
            table = canonical.read_manifest(manifest)
        except InputFileError as exc:
            rows.append(
                quarantine_row(
                    {"recording_id": f"manifest:{manifest.relative_to(raw_dir)}",
                     "source": "canonical", "source_path": str(manifest),
                     "source_sha256": _safe_sha256(manifest)},
                    exc.code, exc.reason,
                )
            )  # fmt: skip
            continue
        _manifest_items(table, manifest, raw_dir, settings, first_seen, listed, items, rows)
    rows += _stray_csv_rows(raw_dir, listed)
    return items, rows


def _manifest_items(
    table: pd.DataFrame,
    manifest: Path,
    raw_dir: Path,
    settings: IngestSettings,
    first_seen: dict[str, str],
    listed: set[Path],
    items: list[RawItem],
    rows: list[dict[str, Any]],
) -> None:
    """Items (appended to ``items``) and failed rows (to ``rows``) of one read manifest."""
    for number, rec in enumerate(table.to_dict("records"), start=1):
        path = Path(rec["resolved_path"])
        listed.add(path)
        rid = rec["recording_id"]
        meta = {
            "dataset": rec["dataset"],
            "subject": rec["subject"],
            "motion": rec["motion"],
            "label": rec["motion"],
            "repetition": int(rec["repetition"]),
            "origin": rec["source"] or "canonical",
            "kinect_version": 2,
            "manifest": str(manifest),
            "manifest_row": number,
            "sensor": rec.get("sensor", ""),
        }
        item = RawItem(rid, "canonical", str(path), meta)
        where = f"{manifest.name} row {number}"
        if rid in first_seen:
            rows.append(
                _row_from_item(
                    item,
                    "duplicate_id",
                    f"recording id {rid!r} repeats ({where}; first at {first_seen[rid]})",
                )
            )
            continue
        first_seen[rid] = f"{manifest} row {number}"
        problem = canonical.manifest_row_problem(
            rec, raw_dir, where,
            allow_outside_raw=bool(getattr(settings, "allow_outside_raw", False)),
            classes=tuple(getattr(settings, "classes", ()) or ()),
        )  # fmt: skip
        if problem is not None:
            rows.append(_row_from_item(item, *problem))
            continue
        if not path.exists():
            rows.append(
                _row_from_item(
                    item, "file_missing", f"{where} points at a missing file: {rec['path']}"
                )
            )
            continue
        items.append(item)


def _stray_csv_rows(raw_dir: Path, listed: set[Path]) -> list[dict[str, Any]]:
    """``not_in_manifest`` rows: every CSV under the raw folder is accounted for."""
    rows: list[dict[str, Any]] = []
    for stray in sorted(raw_dir.rglob("*.csv")):
        resolved = stray.resolve()
        if stray.name == MANIFEST_NAME or resolved in listed or stray.name.endswith(SIDECAR_SUFFIXES):
            continue
        listed.add(resolved)
        rows.append(
            quarantine_row(
                {"recording_id": stray.stem, "source": "canonical", "source_path": str(stray),
                 "source_sha256": _safe_sha256(stray)},
                "not_in_manifest",
                f"CSV file not listed in any {MANIFEST_NAME} (no metadata)",
            )
        )  # fmt: skip
    return rows


def _discover_named_files(
    source: str,
    files: Sequence[Path],
    parse_name: Callable[[Path], dict[str, Any]],
    id_prefix: str,
    dataset: str,
    kinect_version: int,
    label_set: str | None,
) -> tuple[list[RawItem], list[dict[str, Any]]]:
    items: list[RawItem] = []
    rows: list[dict[str, Any]] = []
    for path in files:
        try:
            meta = parse_name(path)
        except InputFileError as exc:
            item = RawItem(f"{id_prefix}{path.stem}", source, str(path),
                           {"dataset": dataset, "kinect_version": kinect_version, "label": ""})  # fmt: skip
            rows.append(_row_from_item(item, exc.code, exc.reason))
            continue
        rid = meta.pop("recording_id")
        meta.update(
            dataset=dataset,
            kinect_version=kinect_version,
            label=label_for(meta["motion"], label_set),
        )
        items.append(RawItem(rid, source, str(path), meta))
    return items, rows


def _discover_utkinect(
    raw_dir: Path, settings: IngestSettings
) -> tuple[list[RawItem], list[dict[str, Any]]]:
    labels = utkinect.read_action_labels(utkinect.label_file(raw_dir, settings.utkinect_labels))
    items: list[RawItem] = []
    rows: list[dict[str, Any]] = []
    seen: set[str] = set()
    for seg in labels.itertuples(index=False):
        path = utkinect.joints_file(raw_dir, seg.recording)
        rid = utkinect.segment_recording_id(seg.recording, seg.action)
        meta = {
            "dataset": utkinect.DATASET,
            "subject": seg.subject,
            "motion": seg.action,
            "label": seg.action,
            "repetition": int(seg.episode[1:]),
            "kinect_version": 1,
            "recording": seg.recording,
            "start": float(seg.start),
            "end": float(seg.end),
            "label_file": utkinect.LABEL_FILES[settings.utkinect_labels],
            "label_line": int(seg.line),
        }
        item = RawItem(rid, "utkinect", str(path), meta)
        if rid in seen:
            rows.append(
                _row_from_item(
                    item, "duplicate_id", f"segment {rid} is labelled twice (line {seg.line})"
                )
            )
            continue
        seen.add(rid)
        if not (np.isfinite(seg.start) and np.isfinite(seg.end)):
            rows.append(
                _row_from_item(
                    item,
                    "segment_nan",
                    f"segment {seg.action!r} of {seg.recording} has no frame bounds "
                    f"(NaN in {meta['label_file']}, line {seg.line})",
                )
            )
            continue
        if not path.is_file():
            rows.append(
                _row_from_item(item, "file_missing", f"joints file for {seg.recording} not found")
            )
            continue
        items.append(item)
    return items, rows + _unlabelled_utkinect_rows(raw_dir, items, rows)


def _unlabelled_utkinect_rows(
    raw_dir: Path, items: list[RawItem], rows: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """``unlabelled`` rows: joints files with no segment in the action label file."""
    labelled = {Path(i.path).resolve() for i in items} | {
        Path(r["source_path"]).resolve() for r in rows
    }
    out: list[dict[str, Any]] = []
    base = utkinect.joints_file(raw_dir, "x").parent
    for stray in sorted(base.glob("joints_*.txt")):
        if stray.resolve() not in labelled:
            out.append(
                quarantine_row(
                    {"recording_id": f"utk_{stray.stem.removeprefix('joints_')}", "dataset": utkinect.DATASET,
                     "source": "utkinect", "source_path": str(stray), "source_sha256": _safe_sha256(stray),
                     "kinect_version": 1},
                    "unlabelled",
                    "joints file has no segment in the action label file",
                )
            )  # fmt: skip
    return out


# --------------------------------------------------------------------------- adapters


@dataclass(frozen=True)
class SourceAdapter:
    """Everything the ingest stage needs to know about one raw format.

    Attributes
    ----------
    name : str
        The ``ingest.source`` value (one of ``pipeline.options.SourceFormat``).
    kinect_version : int
        1 or 2 (canonical files may say otherwise per recording).
    discover : callable(raw_dir, settings, label_set) -> (items, rows)
        The units to load under a resolved raw folder, and the rows that already failed.
    read : callable(item, settings) -> Recording
        Parse one discovered item (no plausibility validation).
    read_file : callable(path, settings) -> Recording
        Parse one file with no discovery metadata (``kinect-nao predict``).
    looks_like : callable(first_line) -> bool
        Whether a file's first line is this format's (format detection).
    ledger_metadata : callable(path, recording_id, settings) -> dict
        What a ledger row lacks to re-read the item (name-derived extras, segment bounds).
    min_frames : callable(settings) -> int
        The shortest recording this format's validation accepts.
    """

    name: str
    kinect_version: int
    discover: Callable[[Path, IngestSettings, str | None], tuple[list[RawItem], list[dict[str, Any]]]]
    read: Callable[[RawItem, IngestSettings], Recording]
    read_file: Callable[[Path, IngestSettings], Recording]
    looks_like: Callable[[str], bool]
    ledger_metadata: Callable[[Path, str, IngestSettings], dict[str, Any]] = lambda _p, _r, _s: {}
    min_frames: Callable[[IngestSettings], int] = lambda s: s.min_frames


@dataclass(frozen=True)
class _NamedFiles:
    """Discovery of a one-file-per-recording format whose metadata is in the file name."""

    source: str
    list_files: Callable[[Path], list[Path]]
    parse_name: Callable[[Path], dict[str, Any]]
    id_prefix: str
    dataset: str
    pattern: str
    uses_label_set: bool

    def __call__(
        self, raw_dir: Path, settings: IngestSettings, label_set: str | None
    ) -> tuple[list[RawItem], list[dict[str, Any]]]:
        files = self.list_files(raw_dir)
        if not files:
            raise PipelineError(f"no {self.source} files ({self.pattern}) under {raw_dir}")
        found = _discover_named_files(
            self.source, files, self.parse_name, self.id_prefix, self.dataset,
            ADAPTERS[self.source].kinect_version, label_set if self.uses_label_set else None,
        )  # fmt: skip
        return _confine(found, raw_dir, settings)


def _read_canonical(item: RawItem, settings: IngestSettings) -> Recording:
    meta = item.metadata
    return canonical.read_canonical_csv(
        item.path,
        recording_id=item.item_id,
        dataset=meta.get("dataset", ""),
        subject=str(meta.get("subject", "")),
        motion=str(meta.get("motion", "")),
        repetition=int(meta.get("repetition", 0)),
        source=str(meta.get("origin", "canonical")),
        max_file_mb=settings.max_file_mb,
        sensor=str(meta.get("sensor", "") or ""),
        max_frames=int(getattr(settings, "max_frames", 36_000)),
    )


def _text_reader(from_text: Callable[[Any, dict[str, Any]], Recording]) -> Callable[[RawItem, IngestSettings], Recording]:
    """``read`` of a text format whose metadata comes from the file name."""

    def read(item: RawItem, settings: IngestSettings) -> Recording:
        raw = read_raw_text(item.path, settings.max_file_mb)
        meta = item.metadata
        name_meta = {k: meta[k] for k in ("subject", "motion", "repetition")}
        name_meta["recording_id"] = item.item_id
        name_meta["extra"] = dict(meta.get("extra", {}))
        return from_text(raw, name_meta)

    return read


def _text_file_reader(
    from_text: Callable[[Any, dict[str, Any]], Recording], parse_name: Callable[[Path], dict[str, Any]]
) -> Callable[[Path, IngestSettings], Recording]:
    """``read_file`` of a text format: metadata from the name when it parses."""

    def read_file(path: Path, settings: IngestSettings) -> Recording:
        raw = read_raw_text(path, settings.max_file_mb)
        try:
            meta = parse_name(path)
        except InputFileError:
            meta = {"recording_id": path.stem}
        return from_text(raw, meta)

    return read_file


def _read_utkinect(item: RawItem, settings: IngestSettings) -> Recording:
    meta = item.metadata
    joints = utkinect.read_utkinect_joints(item.path, settings.max_file_mb)
    return utkinect.recording_from_segment(
        joints, item.path, meta["recording"], meta["motion"], meta["start"], meta["end"],
        extra={"label_file": meta.get("label_file", "")},
    )  # fmt: skip


def _read_utkinect_file(path: Path, settings: IngestSettings) -> Recording:
    """Return a whole UTKinect joints file as one unlabelled recording."""
    joints = utkinect.read_utkinect_joints(path, settings.max_file_mb)
    return utkinect.recording_from_segment(
        joints, path, path.stem.removeprefix("joints_"), "", -np.inf, np.inf
    )


def _looks_utkinect(first_line: str) -> bool:
    """61 numbers: frame id + 20 joints × (x, y, z)."""
    fields = first_line.split()
    if len(fields) != 61:
        return False
    try:
        [float(v) for v in fields]
    except ValueError:
        return False
    return True


def _name_extras(parse_name: Callable[[Path], dict[str, Any]]) -> Callable[[Path, str, IngestSettings], dict[str, Any]]:
    return lambda path, _rid, _settings: {"extra": parse_name(path)["extra"]}


#: The registry: one adapter per format module, in format-detection order.
ADAPTERS: Mapping[str, SourceAdapter] = MappingProxyType({
    "canonical": SourceAdapter(
        "canonical", 2, lambda raw, s, _ls: _discover_canonical(raw, s), _read_canonical,
        lambda path, s: canonical.read_canonical_csv(path, max_file_mb=s.max_file_mb),
        canonical.looks_canonical,
    ),
    "kinder-gator": SourceAdapter(
        "kinder-gator", 1,
        _NamedFiles("kinder-gator", kinder_gator.kinder_gator_files, kinder_gator.parse_kinder_gator_name,
                    "kg_", kinder_gator.DATASET, "*.csv", True),
        _text_reader(kinder_gator.recording_from_kinder_gator_text),
        _text_file_reader(kinder_gator.recording_from_kinder_gator_text, kinder_gator.parse_kinder_gator_name),
        kinder_gator.looks_kinder_gator, _name_extras(kinder_gator.parse_kinder_gator_name),
    ),
    "irds": SourceAdapter(
        "irds", 2,
        _NamedFiles("irds", irds.irds_files, irds.parse_irds_name, "irds_", irds.DATASET, "*.txt", False),
        _text_reader(irds.recording_from_irds_text),
        _text_file_reader(irds.recording_from_irds_text, irds.parse_irds_name),
        irds.looks_irds, _name_extras(irds.parse_irds_name),
    ),
    "utkinect": SourceAdapter(
        "utkinect", 1, lambda raw, s, _ls: _confine(_discover_utkinect(raw, s), raw, s),
        _read_utkinect, _read_utkinect_file, _looks_utkinect,
        lambda path, rid, s: _utkinect_segment_bounds(path, rid, s),
        lambda s: s.utkinect_min_frames,
    ),
})  # fmt: skip
if set(ADAPTERS) != set(SOURCES):  # pragma: no cover - a format added to one place only
    raise AssertionError(f"adapters {sorted(ADAPTERS)} != SourceFormat {sorted(SOURCES)}")


def _settings_for(source: str, settings: IngestSettings) -> IngestSettings:
    """Return the validation settings of a format (its own minimum length)."""
    min_frames = ADAPTERS[source].min_frames(settings)
    if min_frames == settings.min_frames:
        return settings
    return settings.model_copy(update={"min_frames": min_frames})


def discover(
    source: str,
    raw_dir: str | Path,
    settings: IngestSettings,
    label_set: str | None = None,
) -> tuple[list[RawItem], list[dict[str, Any]]]:
    """Find the units to load under ``raw_dir``.

    Parameters
    ----------
    source : str
        One of ``SOURCES``.
    raw_dir : str or Path
        The raw folder (for UTKinect the dataset folder or its ``joints/``; for
        IRDS the dataset folder or ``RawDataCopy/``).
    settings : IngestSettings
    label_set : str, optional
        A ``LABEL_SETS`` key (default ``settings.label_set``; "" or None = none).

    Returns
    -------
    items : list of RawItem
        Sorted by file (UTKinect: file order of the label file).
    ledger_rows : list of dict
        Quarantined rows for what already failed: manifest rows pointing at
        missing files or repeating an id, unreadable manifests, stray CSVs not in
        a manifest, file names that do not parse, NaN UTKinect segments.

    Raises
    ------
    PipelineError
        Missing folder, unknown source or label set, nothing to ingest (canonical:
        no manifest), an unusable UTKinect label file.
    """
    _check_source(source)
    raw_dir = Path(raw_dir).resolve()  # ledger paths stay valid from any working folder
    if not raw_dir.is_dir():
        raise PipelineError(f"raw folder not found: {raw_dir}")
    chosen = _resolve_label_set(source, label_set, settings)
    return ADAPTERS[source].discover(raw_dir, settings, chosen)


def _confine(
    found: tuple[list[RawItem], list[dict[str, Any]]], raw_dir: Path, settings: IngestSettings
) -> tuple[list[RawItem], list[dict[str, Any]]]:
    """Quarantine items whose file (links resolved) lies outside ``raw_dir`` (``path_outside_raw``)."""
    items, rows = found
    if getattr(settings, "allow_outside_raw", False):
        return found
    kept: list[RawItem] = []
    for item in items:
        outside = canonical.outside_root(item.path, raw_dir)
        if outside is None:
            kept.append(item)
            continue
        reason = (
            f"{item.path} resolves to {outside}, outside the raw folder {raw_dir} "
            "(pass --allow-outside-raw to read it anyway)"
        )
        rows.append(_row_from_item(item, "path_outside_raw", reason))
    return kept, rows


# --------------------------------------------------------------------------- loading


def read_item(item: RawItem, settings: IngestSettings) -> Recording:
    """Parse one item into a Recording (no plausibility validation).

    Raises
    ------
    InputFileError
        Any reader problem.
    """
    _check_source(item.source)
    meta = item.metadata
    rec = ADAPTERS[item.source].read(item, settings)
    if "label" in meta:
        rec.extra["label"] = meta["label"]
    return rec


def load_item(item: RawItem, settings: IngestSettings) -> Recording:
    """Read and validate one item.

    Returns
    -------
    Recording
        Validated (repeated timestamps dropped; see ``validate_recording``).

    Raises
    ------
    InputFileError
        Reader or validation failure, with its ``code``.
    """
    return validate_recording(read_item(item, settings), _settings_for(item.source, settings))


def ingest_items(
    items: Sequence[RawItem],
    settings: IngestSettings,
    progress: Progress | None = None,
) -> tuple[list[Recording], list[dict[str, Any]]]:
    """Load every item; a bad one becomes a quarantined ledger row, never an exception.

    Reader and validation failures keep their ``InputFileError`` code; any other
    exception a malformed file provokes is recorded as ``reader_error`` with its
    message (so one odd file cannot stop a 1,000-file batch).

    Parameters
    ----------
    items : sequence of RawItem
    settings : IngestSettings
    progress : callable, optional
        Called as ``progress(done, total)`` after each item.

    Returns
    -------
    recordings : list of Recording
        The processed ones, in item order.
    ledger_rows : list of dict
        One row per item (``LEDGER_COLUMNS``).
    """
    recordings: list[Recording] = []
    rows: list[dict[str, Any]] = []
    total = len(items)
    for done, item in enumerate(items, start=1):
        rec: Recording | None = None
        try:
            rec = read_item(item, settings)
            rec = validate_recording(rec, _settings_for(item.source, settings))
        except Exception as exc:  # one odd file must never stop a batch
            if not isinstance(exc, InputFileError):
                exc = InputFileError(
                    item.path,
                    f"unexpected {type(exc).__name__} while reading: {exc}",
                    "reader_error",
                )
            if rec is not None:
                rows.append(
                    ledger_row(rec, status=QUARANTINED, reason_code=exc.code, reason=exc.reason)
                )
            else:
                rows.append(_row_from_item(item, exc.code, exc.reason))
        else:
            recordings.append(rec)
            rows.append(ledger_row(rec, status=PROCESSED))
        if progress is not None:
            progress(done, total)
    return recordings, rows


def ingest_directory(
    source: str,
    raw_dir: str | Path,
    settings: IngestSettings,
    label_set: str | None = None,
    progress: Progress | None = None,
) -> tuple[list[Recording], pd.DataFrame]:
    """Discover, load and validate everything under ``raw_dir``.

    Returns
    -------
    recordings : list of Recording
        The processed recordings.
    ledger : DataFrame
        ``LEDGER_COLUMNS``, one row per item or discovery failure.
    """
    items, rows = discover(source, raw_dir, settings, label_set)
    recordings, more = ingest_items(items, settings, progress)
    return recordings, ledger_frame(rows + more)


# --------------------------------------------------------------------------- single files


def detect_format(path: str | Path, max_file_mb: float | None = None) -> str:
    """Guess a file's source format from its first line.

    Returns
    -------
    str
        ``"canonical"``, ``"kinder-gator"``, ``"irds"`` or ``"utkinect"``.

    Raises
    ------
    InputFileError
        ``unknown_format`` (or the file-level codes of ``read_raw_text``).
    """
    path = Path(path)
    raw = read_raw_text(path, max_file_mb)
    first = raw.text.lstrip().split("\n", 1)[0]
    for name, adapter in ADAPTERS.items():
        if adapter.looks_like(first):
            return name
    raise InputFileError(
        path,
        "unknown recording format (expected a canonical CSV, a Kinder-Gator CSV, an IRDS raw "
        "file or a UTKinect joints file)",
        "unknown_format",
    )


def read_recording_file(
    path: str | Path,
    source: str | None = None,
    settings: IngestSettings | None = None,
    validate: bool = True,
) -> Recording:
    """Read one recording file of any supported format (used by ``kinect-nao predict``).

    Parameters
    ----------
    path : str or Path
        The file.
    source : str, optional
        Its format (one of ``SOURCES``); detected from the first line if omitted.
        A UTKinect joints file is read whole, as one unlabelled recording.
    settings : IngestSettings, optional
        Validation thresholds (defaults if omitted).
    validate : bool
        Run ``validate_recording`` (default True).

    Returns
    -------
    Recording

    Raises
    ------
    InputFileError
        Unreadable, unknown format, or invalid.
    """
    path = Path(path)
    settings = settings or IngestSettings()
    if source is None:
        source = detect_format(path, settings.max_file_mb)
    _check_source(source)
    rec = ADAPTERS[source].read_file(path, settings)
    settings = _settings_for(source, settings)
    return validate_recording(rec, settings) if validate else rec


# --------------------------------------------------------------------------- from the ledger


def _utkinect_segment_bounds(
    path: Path, recording_id: str, settings: IngestSettings
) -> dict[str, Any]:
    """Segment bounds of a UTKinect ledger row, from the label file beside its joints file."""
    labels = utkinect.read_action_labels(
        path.parent / utkinect.LABEL_FILES[settings.utkinect_labels]
    )
    ids = [
        utkinect.segment_recording_id(r, a)
        for r, a in zip(labels["recording"], labels["action"], strict=True)
    ]
    match = labels[[i == recording_id for i in ids]]
    if match.empty:
        raise DataContractError(
            f"{recording_id}: no such segment in {utkinect.LABEL_FILES[settings.utkinect_labels]} "
            f"beside {path} (ingest.utkinect_labels changed since ingest?)"
        )
    seg = match.iloc[0]
    return {"recording": seg["recording"], "start": float(seg["start"]), "end": float(seg["end"])}


def load_ledger_recording(
    row: Mapping[str, Any] | pd.Series,
    recording_id: str | None = None,
    settings: IngestSettings | None = None,
) -> Recording:
    """Re-read and validate the raw recording a ``processed`` ledger row describes.

    Later stages keep only the ledger and the angles; this brings back the
    human skeleton of one recording (e.g. for the library's WBF/LLF figures).

    Parameters
    ----------
    row : mapping or Series
        A ledger row (``source_path``, ``source_sha256``, ``dataset``, ``subject``,
        ``motion``, ``label``, ``repetition``, ...; ``recording_id`` may be the index).
    recording_id : str, optional
        Defaults to ``row["recording_id"]``.
    settings : IngestSettings, optional
        The settings the ledger was made with (defaults if omitted).

    Returns
    -------
    Recording
        As :func:`load_item` returns it, with the ledger's metadata.

    Raises
    ------
    DataContractError
        The raw file changed since ingest (SHA-256 differs) or its segment is gone.
    InputFileError
        The raw file cannot be read or no longer validates.
    """
    settings = settings or IngestSettings()
    rid = str(recording_id if recording_id is not None else row["recording_id"])
    path = Path(str(row["source_path"]))
    expected = str(row.get("source_sha256", "") or "")
    if expected and _safe_sha256(path) != expected:
        raise DataContractError(
            f"{path}: raw file changed since ingest (SHA-256 differs); re-run ingest"
        )
    fmt = detect_format(path, settings.max_file_mb)
    meta: dict[str, Any] = {
        "dataset": str(row.get("dataset", "")),
        "subject": str(row.get("subject", "")),
        "motion": str(row.get("motion", "")),
        "label": str(row.get("label", row.get("motion", ""))),
        "repetition": int(row.get("repetition", 0) or 0),
        "origin": str(row.get("source", "") or fmt),
    }
    meta.update(ADAPTERS[fmt].ledger_metadata(path, rid, settings))
    return load_item(RawItem(rid, fmt, str(path), meta), settings)
