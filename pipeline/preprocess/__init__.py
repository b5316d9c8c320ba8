"""Preprocessing: resampling, human → NAO angle mapping, smoothing, store, tensors.

Cubic-spline resampling, the human → NAO joint-angle mapping, Savitzky-Golay
smoothing, the angle store and the recogniser tensors.

Modules (each a set of pure functions; see ``docs/PREPROCESS.md`` for the rules):

* :mod:`~pipeline.preprocess.interpolate`: per-joint cubic splines onto a uniform grid.
* :mod:`~pipeline.preprocess.frames`: human body frames T and P, link vectors, mirror check.
* :mod:`~pipeline.preprocess.nao_directions`: NAO direction-only forward kinematics.
* :mod:`~pipeline.preprocess.mapping`: the GA-LVVJ-style analytical mapping (reference/mapping.md).
* :mod:`~pipeline.preprocess.holds`: vectorised "hold previous value" and gap filling.
* :mod:`~pipeline.preprocess.smoothing`: Savitzky-Golay smoothing with a short-sequence rule.
* :mod:`~pipeline.preprocess.similarity`: WBF / LLF imitation scores.
* :mod:`~pipeline.preprocess.run`: one recording → angle frames + quality.
* :mod:`~pipeline.preprocess.store`: partitioned Parquet angle tables.
* :mod:`~pipeline.preprocess.tensors`: zero-padded (N, L, F) tensors for the recognisers.
"""
