"""Kinect skeleton recordings → balanced NAO motions.

The library behind the Prefect flows in ``flows/``: one subpackage per stage
(``ingest``, ``synth``, ``preprocess``, ``robot``, ``recognition``, ``library``,
``report``). Every stage is a set of pure functions that can be run, tested and
benchmarked without Prefect.
"""

__version__ = "0.1.0"
