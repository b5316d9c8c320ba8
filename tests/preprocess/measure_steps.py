"""Max per-frame angle step of KG-10 through the preprocessing (docs/PREPROCESS.md, "Continuity").

Not a test; run from the project root::

    PYTHONPATH=. .venv/bin/python tests/preprocess/measure_steps.py            # continuity on
    PS='{"continuity": false}' PYTHONPATH=. .venv/bin/python tests/preprocess/measure_steps.py

Prints, per NAO joint, the largest step between consecutive 30 Hz frames over the 280
KG-10 trials, NAO's velocity limit × 1/30 s, and how many steps exceed it.
"""

from __future__ import annotations

import collections
import json
import os
from pathlib import Path

import numpy as np

from pipeline.config import PreprocessSettings
from pipeline.errors import InputFileError
from pipeline.ingest.sources import read_recording_file
from pipeline.joints import NAO_JOINTS, NAO_V5_VELOCITY_LIMITS
from pipeline.preprocess.run import preprocess_recording
from tests.conftest import DATASETS_DIR
from tests.preprocess.test_kinder_gator import kg10_files


def main() -> None:
    settings = PreprocessSettings(**json.loads(os.environ.get("PS", "{}")))
    biggest: dict[str, float] = collections.defaultdict(float)
    over: collections.Counter[str] = collections.Counter()
    n_steps = 0
    for paths in kg10_files(Path(DATASETS_DIR) / "kinder_gator").values():
        for path in paths:
            try:
                frames, _ = preprocess_recording(
                    read_recording_file(path, source="kinder-gator"), settings
                )
            except InputFileError:
                continue
            steps = np.abs(np.diff(frames[list(NAO_JOINTS)].to_numpy(np.float64), axis=0))
            n_steps += steps.shape[0]
            for i, j in enumerate(NAO_JOINTS):
                biggest[j] = max(biggest[j], float(steps[:, i].max()))
                over[j] += int((steps[:, i] > NAO_V5_VELOCITY_LIMITS[j] / 30.0).sum())
    print(f"{n_steps} frame steps")
    for j in NAO_JOINTS:
        print(
            f"{j:15s} max step {biggest[j]:.3f} rad  limit/30 {NAO_V5_VELOCITY_LIMITS[j] / 30:.3f}  over {over[j]}"
        )


if __name__ == "__main__":
    main()
