"""The figures the paper reports, for side-by-side comparison only.

Source: "Motion recognition using deep convolutional neural network for
Kinect-based NAO teleoperation" (the paper in ``shared/paper/``), §4.2 (recognition
results, Fig. 8, Fig. 9, Fig. 10) and Table VI. These numbers are **reported by the
paper** on the authors' own (unpublished) dataset; they are never mixed with the
values this pipeline measures, and the report labels them "paper (reported)".
Values are percentages (accuracy) or plain numbers (loss), as printed in the paper.
"""

from __future__ import annotations

#: How the report labels every number taken from this module.
PAPER_LABEL = "paper (reported)"

#: Citation shown next to the paper's numbers.
PAPER_CITATION = (
    "“Motion recognition using deep convolutional neural network for Kinect-based NAO "
    "teleoperation”, §4.2 and Table VI"
)

#: Test accuracy, %, per method (§4.2): 1D-CNN 95 %, NN (Jawed et al.) 92.3 %,
#: HMM (Ajili et al.) 89.7 %. Keys are canonical method keys (see ``method_key``).
PAPER_ACCURACY_PCT: dict[str, float] = {"cnn": 95.0, "mlp": 92.3, "hmm": 89.7}

#: Paper's display names of the methods.
PAPER_METHOD_NAMES: dict[str, str] = {"cnn": "1D-CNN", "mlp": "NN", "hmm": "HMM"}

#: Table VI: 1D-CNN accuracy, %, per optimiser (keys as in ``training.optimizer``).
PAPER_OPTIMISER_ACCURACY_PCT: dict[str, float] = {
    "adamax": 94.54,
    "nadam": 92.72,
    "rmsprop": 89.09,
    "adam": 95.0,
    "sgd": 89.0,
}

#: Table VI's optimiser names.
PAPER_OPTIMISER_NAMES: dict[str, str] = {
    "adamax": "AdaMax",
    "nadam": "Nadam",
    "rmsprop": "RMSProp",
    "adam": "Adam",
    "sgd": "SGD + momentum",
}

#: Epochs of the paper's Fig. 8 training run (§4.2).
PAPER_FIG8_EPOCHS = 1000

#: Fig. 8: final training / validation accuracy (%) and loss.
PAPER_FIG8_FINAL: dict[str, float] = {
    "accuracy": 98.30,
    "val_accuracy": 95.0,
    "loss": 0.0170,
    "val_loss": 0.760,
}

#: Fig. 10 / Table V: the best hyper-parameter values the paper found.
PAPER_BEST_HYPERPARAMETERS: dict[str, float] = {
    "kernel_size": 3.0,
    "pool_size": 3.0,
    "learning_rate": 1e-4,
}


def method_key(method: str) -> str:
    """Canonical key of a method name: ``"cnn"``, ``"mlp"``, ``"hmm"`` or the lower-cased name.

    Parameters
    ----------
    method : str
        A method name as written in the metric files (``"cnn"``, ``"1D-CNN"``, ``"MLP"``, ``"nn"``...).

    Returns
    -------
    str
        The key used in :data:`PAPER_ACCURACY_PCT`.
    """
    m = method.strip().lower().replace("_", "-")
    if m in ("cnn", "1d-cnn", "1dcnn", "cnn-paper"):  # the paper's Table V network only
        return "cnn"
    if m in ("mlp", "nn", "ann") or m.startswith("mlp"):
        return "mlp"
    if m.startswith("hmm"):
        return "hmm"
    return m


def optimiser_key(name: str) -> str:
    """Canonical optimiser key (``"SGD + momentum"`` → ``"sgd"``, ``"AdaMax"`` → ``"adamax"``)."""
    n = name.strip().lower()
    if n.startswith("sgd"):
        return "sgd"
    return n.replace(" ", "")
