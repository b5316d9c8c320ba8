"""Motion library: the best balanced exemplar of each motion, exported for NAOqi, Webots and ROS.

Modules: :mod:`~pipeline.library.dtw` (DTW, medoid, typicality), :mod:`~pipeline.library.select`
(the scoring rule of docs/LIBRARY.md), :mod:`~pipeline.library.fidelity` (WBF / LLF before and
after balancing), :mod:`~pipeline.library.exports` and :mod:`~pipeline.library.parsers` (the
file formats), :mod:`~pipeline.library.build` (``build_library``: writes ``models/motion_library``).
"""

from pipeline.library.build import build_library
from pipeline.library.select import score_candidates, select_exemplars

__all__ = ["build_library", "score_candidates", "select_exemplars"]
