"""Named label sets: raw motion names → recognition classes.

``kg10`` is the 10-class whole-body Kinder-Gator subset the project reports on
(datasets README): 14 motion names → 10 classes, 280 trials from 20
participants. "One side" / "other side" motions do not name a side
(participants chose it), so each such pair is merged into one class.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

_KG10: dict[str, str] = {
    "Raise-your-arm-to-one-side": "arm_side_raise",
    "Raise-your-arm-to-the-other-side": "arm_side_raise",
    "Lift-your-leg-to-one-side": "leg_side_lift",
    "Lift-your-leg-to-the-other-side": "leg_side_lift",
    "Bend-your-knee-while-raising-your-leg": "knee_raise",
    "Bend-your-other-knee-while-raising-your-leg": "knee_raise",
    "Raise-your-hand": "hand_raise",
    "Raise-your-other-hand": "hand_raise",
    "Bow": "bow",
    "Do-a-forward-lunge": "forward_lunge",
    "Touch-your-toes": "touch_toes",
    "Do-two-jumping-jacks": "jumping_jacks",
    "Make-the-letter-T": "letter_t",
    "Make-the-letter-Y": "letter_y",
}

#: Label set name → {raw motion name → class}. Read-only.
LABEL_SETS: Mapping[str, Mapping[str, str]] = MappingProxyType({"kg10": MappingProxyType(_KG10)})

#: The dataset each label set belongs to.
LABEL_SET_DATASET: Mapping[str, str] = MappingProxyType({"kg10": "kinder-gator"})


def label_for(motion: str, label_set: str | None) -> str:
    """Return the recognition class of ``motion`` under ``label_set``.

    Parameters
    ----------
    motion : str
        Raw motion name.
    label_set : str or None
        A key of ``LABEL_SETS``; ``None`` means the motion is its own class.

    Returns
    -------
    str
        The class, or ``""`` when ``motion`` is outside the label set.

    Raises
    ------
    KeyError
        Unknown label set (callers turn it into a ``ConfigError``).
    """
    if label_set is None:
        return motion
    return LABEL_SETS[label_set].get(motion, "")


def label_set_classes(label_set: str) -> list[str]:
    """Return the sorted class names of a label set."""
    return sorted(set(LABEL_SETS[label_set].values()))
