"""The bad-input corpus: one case per class of bad (or merely odd) canonical input.

Every case starts from the good canonical recording of ``tests.ingest.skeletons``
(60 frames at 30 Hz, a person raising the left arm, a few inferred / lost joints),
breaks one thing, and states the outcome the ingest stage must reach: ``processed``
(BOM, CRLF, a trailing partial line, a Kinect v1 file...) or ``quarantined`` with a
reason code and a text the reason must contain, plus *why* that is the right outcome.

``python -m tests.ingest.corpus OUT`` writes the whole corpus to ``OUT/<case>/``
(a canonical raw folder each) with ``OUT/expected.csv`` — handy to try a build on it.
The older classes live in ``tests/ingest/test_bad_inputs.py`` (``BAD_INPUTS``) and are
included here too.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.joints import JOINT_INDEX, KINECT_V2_JOINTS
from pipeline.recording import Recording
from tests.ingest.skeletons import standing_recording, with_partial_tracking

Mutation = Callable[[Path], None]
ManifestEdit = Callable[[dict[str, Any], Path], None]


@dataclass(frozen=True)
class Case:
    """One corpus class.

    Attributes
    ----------
    name : str
    status : str
        ``"processed"`` or ``"quarantined"``.
    code : str
        Expected ``reason_code`` ("" when processed).
    text : str
        Text the reason must contain ("" when processed).
    why : str
        Why this is the right outcome (docs/INGEST.md repeats it).
    mutate : callable
        Edits the written CSV in place (``path``).
    manifest : callable, optional
        Edits the manifest row (and may create files) before the manifest is written.
    settings : dict
        ``IngestSettings`` overrides.
    check : dict
        Further ledger fields the row must have.
    """

    name: str
    status: str
    code: str
    text: str
    why: str
    mutate: Mutation = lambda path: None
    manifest: ManifestEdit | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    check: dict[str, Any] = field(default_factory=dict)


def good_recording() -> Recording:
    """The corpus's starting point (passes every rule)."""
    return with_partial_tracking(standing_recording())


def recording_edit(edit: Callable[[Recording], Recording]) -> Mutation:
    """A mutation that rewrites the file from an edited good recording."""

    def mutate(path: Path) -> None:
        write_canonical_csv(edit(good_recording()), path)

    return mutate


def text_edit(edit: Callable[[str], str]) -> Mutation:
    def mutate(path: Path) -> None:
        path.write_bytes(edit(path.read_text()).encode("utf-8"))

    return mutate


def bytes_edit(edit: Callable[[bytes], bytes]) -> Mutation:
    def mutate(path: Path) -> None:
        path.write_bytes(edit(path.read_bytes()))

    return mutate


def _positions(rec: Recording, pos: np.ndarray, states: np.ndarray | None = None) -> Recording:
    states = rec.states if states is None else states
    return dataclasses.replace(rec, positions=pos, states=states)


def frozen(rec: Recording) -> Recording:
    """Every frame equal to the first (a stalled sensor), timestamps still increasing."""
    return _positions(
        rec,
        np.repeat(rec.positions[:1], rec.n_frames, 0),
        np.repeat(rec.states[:1], rec.n_frames, 0),
    )


def frozen_middle(rec: Recording, start: int = 10, stop: int = 50) -> Recording:
    """Frames ``start``..``stop`` − 1 repeat frame ``start`` (39 steps = 1.3 s at 30 Hz)."""
    pos, states = rec.positions.copy(), rec.states.copy()
    pos[start:stop], states[start:stop] = pos[start], states[start]
    return _positions(rec, pos, states)


def all_inferred(rec: Recording) -> Recording:
    states = np.where(rec.states == 0, 0, 1).astype(np.int8)
    return _positions(rec, rec.positions, states)


def swap_left_right(rec: Recording, start: int = 0) -> Recording:
    """Left and right joint labels exchanged from frame ``start`` on."""
    order = [
        JOINT_INDEX[j.replace("Left", "#").replace("Right", "Left").replace("#", "Right")]
        for j in KINECT_V2_JOINTS
    ]
    pos, states = rec.positions.copy(), rec.states.copy()
    pos[start:] = rec.positions[start:, order]
    states[start:] = rec.states[start:, order]
    return _positions(rec, pos, states)


def teleport(joint: str, frames: slice, offset: tuple[float, float, float]) -> Callable:
    def edit(rec: Recording) -> Recording:
        pos = rec.positions.copy()
        idx = slice(None) if joint == "*" else JOINT_INDEX[joint]
        pos[frames, idx] += np.asarray(offset)
        return _positions(rec, pos)

    return edit


def never_tracked(joints: tuple[str, ...]) -> Callable[[Recording], Recording]:
    def edit(rec: Recording) -> Recording:
        states, pos = rec.states.copy(), rec.positions.copy()
        for j in joints:
            states[:, JOINT_INDEX[j]] = 0
            pos[:, JOINT_INDEX[j]] = np.nan
        return _positions(rec, pos, states)

    return edit


V2_ONLY = ("Neck", "HandTipLeft", "HandTipRight", "ThumbLeft", "ThumbRight")


def v1_adapter_style(rec: Recording) -> Recording:
    """As ``pipeline.ingest.kinect_v1.v2_from_v1`` writes v1 data: no tips/thumbs, Neck = SpineShoulder."""
    rec = never_tracked(V2_ONLY[1:])(rec)
    pos, states = rec.positions.copy(), rec.states.copy()
    pos[:, JOINT_INDEX["Neck"]] = pos[:, JOINT_INDEX["SpineShoulder"]]
    states[:, JOINT_INDEX["Neck"]] = states[:, JOINT_INDEX["SpineShoulder"]]
    return _positions(rec, pos, states)


def long_file(n_frames: int = 100_000) -> Mutation:
    """A 100,000-frame file written compactly (2 decimals) so that it stays under 50 MiB."""

    def mutate(path: Path) -> None:
        frame = pd.read_csv(path)
        header = ",".join(frame.columns)
        tails = [
            ",".join(f"{v:.2f}".rstrip("0") if isinstance(v, float) and v == v else
                     ("" if v != v else str(v)) for v in row[1:])
            for row in frame.itertuples(index=False)
        ]  # fmt: skip
        k = len(tails)
        body = "\n".join(f"{i / 30:.4f},{tails[i % k]}" for i in range(n_frames))
        path.write_text(header + "\n" + body + "\n")

    return mutate


def cut_last_line(text: str) -> str:
    lines = text.rstrip("\n").split("\n")
    return "\n".join(lines[:-1] + [lines[-1][: len(lines[-1]) // 2]])


def duplicate_column(text: str) -> str:
    lines = text.rstrip("\n").split("\n")
    head = lines[0].split(",")
    col = head.index("Head_x")
    out = [lines[0] + ",Head_x"] + [ln + "," + ln.split(",")[col] for ln in lines[1:]]
    return "\n".join(out) + "\n"


def to_delimiter(sep: str) -> Callable[[str], str]:
    return lambda text: text.replace(",", sep)


def set_manifest(**values: Any) -> ManifestEdit:
    def edit(row: dict[str, Any], raw: Path) -> None:
        row.update(values)

    return edit


def outside_file(kind: str) -> ManifestEdit:
    """Point the manifest row outside the raw folder (``../``, a symlink, an absolute path)."""

    def edit(row: dict[str, Any], raw: Path) -> None:
        secret = raw.parent / "secret.csv"
        (raw / row["path"]).rename(secret)
        if kind == "dotdot":
            row["path"] = "../secret.csv"
        elif kind == "symlink":
            link = raw / "link.csv"
            os.symlink(secret, link)
            row["path"] = "link.csv"
        else:
            row["path"] = str(secret)

    return edit


def _drop_file(row: dict[str, Any], raw: Path) -> None:
    (raw / row["path"]).unlink()


NEW_CASES: list[Case] = [
    Case("frozen", "quarantined", "frozen", "frozen skeleton",
         "a stalled sensor repeats one skeleton; its angles are a constant, not a motion",
         recording_edit(frozen)),
    Case("frozen_middle", "quarantined", "frozen", "skeleton frozen for 1.30 s (frames 11–50)",
         "a real skeleton jitters by millimetres every frame; 1 s of exact repeats is a stall",
         recording_edit(frozen_middle)),
    Case("all_inferred", "quarantined", "mostly_inferred", "only 0% of the mapping joints",
         "inferred joints are the SDK's guesses; a file of guesses says nothing about the motion",
         recording_edit(all_inferred)),
    Case("left_right_swapped_part_way", "quarantined", "mirrored", "left/right swapped part-way",
         "a mid-recording label swap flips every arm and leg angle from that frame on",
         recording_edit(lambda r: swap_left_right(r, 30))),
    Case("teleporting_joint", "quarantined", "teleport", "teleporting joint: WristRight",
         "a wrist cannot move 2 m in 33 ms (60 m/s); human limbs peak near 20 m/s",
         recording_edit(teleport("WristRight", slice(20, 23), (2.0, 0.0, 0.0)))),
    Case("teleporting_body", "quarantined", "teleport", "teleporting joint",
         "the whole skeleton jumping 1.5 m in one frame is a different body or a glitch",
         recording_edit(teleport("*", slice(30, None), (1.5, 0.0, 0.0)))),
    Case("hundred_thousand_frames", "quarantined", "too_long", "more than 36000 frames",
         "55 minutes is a session, not one motion; refused before parsing (cheap line count)",
         long_file()),
    Case("over_max_file_mb", "quarantined", "too_large", "over the 0.01 MiB limit",
         "files over ingest.max_file_mb are refused before they are read",
         settings={"max_file_mb": 0.01}),
    Case("non_utf8_bytes", "quarantined", "binary", "not UTF-8",
         "Latin-1 bytes in a cell: the text cannot be decoded safely",
         bytes_edit(lambda b: b.replace(b"\n0.1", b"\n0.1\xe9", 1))),
    Case("utf16", "quarantined", "binary", "UTF-16 text",
         "UTF-16 (Excel's 'Unicode text'): say so rather than 'binary'",
         bytes_edit(lambda b: b.decode().encode("utf-16"))),
    Case("bom", "processed", "", "", "a UTF-8 byte-order mark (Excel) is dropped on reading",
         bytes_edit(lambda b: b"\xef\xbb\xbf" + b)),
    Case("crlf", "processed", "", "", "Windows line endings are line endings",
         bytes_edit(lambda b: b.replace(b"\n", b"\r\n"))),
    Case("bom_crlf", "processed", "", "", "both at once (a CSV saved by Excel on Windows)",
         bytes_edit(lambda b: b"\xef\xbb\xbf" + b.replace(b"\n", b"\r\n"))),
    Case("trailing_partial_line", "processed", "", "",
         "a file cut while written: the partial last line is dropped and counted",
         text_edit(cut_last_line), check={"n_partial_rows_dropped": 1, "n_frames_raw": 59}),
    Case("no_final_newline", "processed", "", "", "a complete last line without a newline is whole",
         text_edit(lambda t: t.rstrip("\n")), check={"n_partial_rows_dropped": 0}),
    Case("duplicate_column", "quarantined", "bad_columns", "repeated columns: Head_x",
         "two Head_x columns: which one is the head?", text_edit(duplicate_column)),
    Case("semicolon_delimited", "quarantined", "wrong_delimiter",
         "semicolon-delimited; this format is comma-separated",
         "a European-locale export; the reason says what to change, in one line",
         text_edit(to_delimiter(";"))),
    Case("tab_delimited", "quarantined", "wrong_delimiter", "tab-delimited; this format is comma-separated",
         "a TSV saved as .csv", text_edit(to_delimiter("\t"))),
    Case("label_not_in_class_list", "quarantined", "unknown_label", "'moonwalk' is not in the class list",
         "with ingest.classes set, an unknown label would become a class of its own",
         manifest=set_manifest(motion="moonwalk"), settings={"classes": ["arm_raise", "wave"]}),
    Case("empty_label", "quarantined", "missing_label", "empty motion",
         "a recording without a class cannot be trained on or scored", manifest=set_manifest(motion="")),
    Case("empty_subject", "quarantined", "missing_subject", "empty subject id",
         "subject-wise splits need the subject; an empty one would merge strangers",
         manifest=set_manifest(subject="")),
    Case("bad_sensor", "quarantined", "bad_sensor", "sensor 'kinect_v3'",
         "the sensor column decides the pelvis frame; an unknown value is refused",
         manifest=set_manifest(sensor="kinect_v3")),
    Case("path_dotdot", "quarantined", "path_outside_raw", "points outside the raw folder",
         "a manifest must not read files outside its raw folder", manifest=outside_file("dotdot")),
    Case("path_symlink_outside", "quarantined", "path_outside_raw", "resolves to",
         "a link inside the raw folder to a file outside it, after resolving links",
         manifest=outside_file("symlink")),
    Case("path_absolute", "quarantined", "path_outside_raw", "points outside the raw folder",
         "an absolute path elsewhere (think /etc/passwd)", manifest=outside_file("absolute")),
    Case("path_outside_allowed", "processed", "", "", "--allow-outside-raw lifts the rule",
         manifest=outside_file("dotdot"), settings={"allow_outside_raw": True}),
    Case("kinect_v1_detected", "processed", "", "",
         "a v1 recording in the canonical format: the five v2-only joints are never tracked",
         recording_edit(never_tracked(V2_ONLY)), check={"kinect_version": 1, "sensor": "kinect_v1"}),
    Case("kinect_v1_from_v1_adapter", "processed", "", "",
         "a v1 recording written by this project's v1 adapters: Neck copies SpineShoulder",
         recording_edit(v1_adapter_style), check={"kinect_version": 1, "sensor": "kinect_v1"}),
    Case("kinect_v1_declared", "processed", "", "", "the manifest's sensor column says kinect_v1",
         manifest=set_manifest(sensor="kinect_v1"), check={"kinect_version": 1, "sensor": "kinect_v1"}),
    Case("file_missing", "quarantined", "file_missing", "points at a missing file",
         "the manifest lists a file that is not there", manifest=_drop_file),
]  # fmt: skip


def all_cases() -> list[Case]:
    """``NEW_CASES`` plus the older ``BAD_INPUTS`` classes (all quarantined)."""
    from tests.ingest.test_bad_inputs import BAD_INPUTS

    old = [
        Case(name, "quarantined", code, text, "see tests/ingest/test_bad_inputs.py", mutate)
        for name, mutate, code, text in BAD_INPUTS
    ]
    return old + NEW_CASES


def write_case(case: Case, raw: Path) -> Path:
    """Write ``case`` as a canonical raw folder ``raw`` (one CSV + manifest); returns ``raw``."""
    raw.mkdir(parents=True, exist_ok=True)
    rec = good_recording()
    path = write_canonical_csv(rec, raw / "rec001.csv")
    case.mutate(path)
    row = manifest_row(rec, "rec001.csv")
    if case.manifest is not None:
        case.manifest(row, raw)
    columns = list(row)
    pd.DataFrame([row], columns=columns).to_csv(raw / "manifest.csv", index=False)
    return raw


def main(out: str) -> None:
    """Write every case under ``out`` with ``expected.csv``."""
    base = Path(out)
    rows = []
    for case in all_cases():
        write_case(case, base / case.name / "raw")
        rows.append({"case": case.name, "status": case.status, "reason_code": case.code,
                     "reason_contains": case.text, "settings": case.settings, "why": case.why})  # fmt: skip
    pd.DataFrame(rows).to_csv(base / "expected.csv", index=False)


__all__ = ["Case", "NEW_CASES", "all_cases", "write_case", "write_manifest"]

if __name__ == "__main__":
    main(sys.argv[1])
