"""Every closed option set of the settings, defined once as a ``Literal`` alias.

The settings models (:mod:`pipeline.config`) type their fields with these aliases, so
pydantic rejects anything else; code that lists or checks an option (CLI ``choices``,
dispatch tables, docstrings) takes the values from here with :func:`options_of`
(``typing.get_args``) instead of repeating them.

Feature-set names are the keys of :data:`pipeline.joints.FEATURE_SETS`, so that table
stays the one place a feature set is defined.
"""

from __future__ import annotations

from typing import Any, Literal

from pipeline.joints import FEATURE_SETS

#: Raw input formats (one adapter each in ``pipeline.ingest.sources``).
SourceFormat = Literal["canonical", "kinder-gator", "utkinect", "irds"]
#: UTKinect label file: actionLabel.txt ("original") or actionLabel_modified.txt.
UTKinectLabels = Literal["original", "modified"]
#: Inferred (Kinect state 1) samples: spline knots ("use") or dropped ("drop").
InferredRule = Literal["use", "drop"]
#: Savitzky-Golay on sequences shorter than the window.
ShortRule = Literal["shrink", "skip"]
#: HipYawPitch: held at zero or estimated from the thigh directions.
HipYawPitchMode = Literal["zero", "estimate"]
#: Ankles: flat feet or measured from the Kinect foot joints.
AnkleMode = Literal["flat", "foot"]
#: Joint that gives the pelvis frame's up axis from SpineBase (mapping.md §1.4).
PelvisUp = Literal["SpineMid", "SpineShoulder"]
#: Where the zeros go when a sequence is padded to ``pad_length``.
PadMode = Literal["post", "pre", "centre"]
#: Sequences longer than ``pad_length``: time-normalised down, or the length grows.
LongRule = Literal["resample", "extend"]
#: Named joint subsets the recognisers learn from (keys of ``FEATURE_SETS``).
FeatureSet = Literal[tuple(FEATURE_SETS)]  # type: ignore[valid-type]
#: Joints of the typicality DTW: a feature set or "all" (NAO_JOINTS).
DtwFeatureSet = Literal[("all", *FEATURE_SETS)]  # type: ignore[valid-type]
#: Optimisers of the 1D-CNN (paper Table VI).
Optimizer = Literal["adam", "adamax", "nadam", "rmsprop", "sgd"]
#: Torch device choice.
Device = Literal["auto", "cpu", "cuda"]
#: Evaluation protocols (``pipeline.recognition.protocols``): stratified random 60/20/20,
#: ~60/20/20 % of the subjects, subject-grouped k-fold, leave one subject out, a fixed list
#: of training subjects, odd/even subjects (UTKinect), adults → children (Kinder-Gator).
SplitKind = Literal["random", "subject", "kfold", "loso", "fixed", "odd_even", "adults_to_children"]
#: Recognition methods (``pipeline.recognition.methods.ESTIMATORS``).
Method = Literal["cnn", "hmm", "mlp", "minirocket", "cnn_plus"]
#: Fig. 10 / Table VI grid: a few values per factor, or the paper's ranges.
ExperimentGrid = Literal["reduced", "full"]
#: MLP inputs: per-channel statistics or the flattened padded sequence.
MLPFeatures = Literal["stats", "flat"]
#: NAO hardware version of the robot model.
RobotVersion = Literal["V5", "V4"]
#: How the balance stage decides the support phase: the human's foot contacts (the
#: angle store's contact columns), the paper's hip-roll rule, foot heights, or both.
SupportRule = Literal["contacts", "hip_roll", "feet", "both"]
#: Balance method: the planned CoM trajectory or the paper's ABTN (Algorithms 1-2).
BalanceMethod = Literal["planned", "abtn"]
#: What a retimed export does after the motion: return to StandInit or hold the last pose.
EndPose = Literal["return", "hold"]
#: Prefect task runner of the flows.
TaskRunner = Literal["thread", "dask"]
#: Global time pooling of the own model (cnn_plus): masked average, or average and max.
CNNPooling = Literal["avg", "avgmax"]
#: The own model's readout: its networks' softmax layers or a ridge classifier on their features.
CNNReadout = Literal["softmax", "ridge"]


def options_of(alias: Any) -> tuple[str, ...]:
    """Return the values of a ``Literal`` alias, in declaration order.

    Parameters
    ----------
    alias : typing.Literal
        One of this module's aliases, e.g. ``PadMode``.

    Returns
    -------
    tuple of str
        ``typing.get_args(alias)``, e.g. ``("post", "pre", "centre")``.
    """
    from typing import get_args

    return tuple(get_args(alias))
