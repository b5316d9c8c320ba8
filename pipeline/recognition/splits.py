"""Train / validation / test splits shared by every method.

* :func:`random_split`: the paper's split, 60 / 20 / 20 % of the recordings chosen at
  random, stratified by class (§4: "These distributions are randomly selected").
* :func:`subject_split`: subject-independent, about 60 / 20 / 20 % of the *subjects*,
  so no subject appears in two parts (the stricter protocol: the paper's random split
  lets a subject's other repetitions of a motion sit in the training set).
* :func:`grouped_kfold` and :func:`leave_one_subject_out` (scikit-learn's ``GroupKFold``
  and ``LeaveOneGroupOut``): for small real datasets;
* :func:`fixed_split` (a named list of training subjects), :func:`odd_even_split`
  (UTKinect's cross-subject protocol) and :func:`group_transfer_split` (adults → children).

Validation parts of the subject protocols are drawn from the training subjects
(:func:`validation_subjects`), never from the test subjects.

Every function is deterministic given its seed, and evaluation computes each split
once and hands the same indices to every method.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from sklearn.model_selection import GroupKFold, LeaveOneGroupOut

from pipeline.errors import DataContractError
from pipeline.options import SplitKind, options_of

#: Evaluation protocols (``training.splits``): see :func:`pipeline.recognition.protocols.protocol_splits`.
SPLIT_KINDS = options_of(SplitKind)


@dataclass(frozen=True)
class Split:
    """Index arrays of one split.

    Attributes
    ----------
    train, val, test : ndarray of int
        Sorted, pairwise disjoint indices into the dataset.
    kind : str
        ``"random"``, ``"subject"``, ``"kfold"`` or ``"loso"``.
    seed : int
    fold : int
        Fold number for the k-fold kinds (0 otherwise).
    """

    train: np.ndarray
    val: np.ndarray
    test: np.ndarray
    kind: str
    seed: int
    fold: int = 0

    def part_of(self, n: int) -> np.ndarray:
        """Part name of each of ``n`` items: ``"train"``, ``"val"``, ``"test"`` or ``""``."""
        out = np.full(n, "", dtype=object)
        out[self.train], out[self.val], out[self.test] = "train", "val", "test"
        return out


def _counts(n: int, fractions: tuple[float, float, float]) -> tuple[int, int, int]:
    """(train, val, test) sizes of ``n`` items: round val and test, train gets the rest.

    With ≥ 3 items each part gets at least one; with fewer, train is filled first.
    """
    _, f_val, f_test = fractions
    if n >= 3:
        n_test = min(max(1, int(round(n * f_test))), n - 2)
        n_val = min(max(1, int(round(n * f_val))), n - 1 - n_test)
    else:
        n_test = 1 if n == 2 and f_test > 0 else 0
        n_val = 0
    return n - n_val - n_test, n_val, n_test


def _check_fractions(fractions: tuple[float, float, float]) -> None:
    if len(fractions) != 3 or any(f < 0 for f in fractions) or not np.isclose(sum(fractions), 1):
        raise DataContractError(
            f"split fractions must be three non-negative numbers summing to 1, got {fractions}"
        )


def random_split(
    y: np.ndarray,
    seed: int,
    fractions: tuple[float, float, float] = (0.6, 0.2, 0.2),
) -> Split:
    """Stratified random train / validation / test split (the paper's protocol).

    Each class's items are shuffled and cut by :func:`_counts`, so every part holds
    about the same class proportions.

    Parameters
    ----------
    y : array-like, shape (n,)
        Class labels.
    seed : int
    fractions : (train, val, test)

    Returns
    -------
    Split
    """
    _check_fractions(fractions)
    y = np.asarray(y)
    rng = np.random.default_rng(seed)
    parts: list[list[np.ndarray]] = [[], [], []]
    for label in np.unique(y):
        idx = rng.permutation(np.flatnonzero(y == label))
        n_tr, n_va, _ = _counts(len(idx), fractions)
        parts[0].append(idx[:n_tr])
        parts[1].append(idx[n_tr : n_tr + n_va])
        parts[2].append(idx[n_tr + n_va :])
    train, val, test = (np.sort(np.concatenate(p)).astype(np.int64) for p in parts)
    return Split(train, val, test, "random", seed)


def _class_coverage(y: np.ndarray, parts: list[np.ndarray]) -> tuple[int, ...]:
    """Count the classes present in train, val and test (train first: it matters most)."""
    return tuple(len(np.unique(y[p])) if len(p) else 0 for p in parts)


def subject_split(
    groups: np.ndarray,
    y: np.ndarray,
    seed: int,
    fractions: tuple[float, float, float] = (0.6, 0.2, 0.2),
    n_candidates: int = 50,
) -> Split:
    """Subject-independent split: each subject's recordings all go to one part.

    About ``fractions`` of the subjects go to each part. Of ``n_candidates`` seeded
    shuffles of the subjects, the first one whose parts cover the most classes
    (training set first) is kept, so a class is not lost to an unlucky draw when
    few subjects performed it.

    Parameters
    ----------
    groups : array-like, shape (n,)
        Subject id of each recording.
    y : array-like, shape (n,)
        Class labels.
    seed : int
    fractions : (train, val, test)
    n_candidates : int

    Returns
    -------
    Split

    Raises
    ------
    DataContractError
        Fewer than three subjects.
    """
    _check_fractions(fractions)
    groups, y = np.asarray(groups), np.asarray(y)
    subjects = np.unique(groups)
    if len(subjects) < 3:
        raise DataContractError(
            f"a subject-independent split needs ≥ 3 subjects, the data has {len(subjects)}"
        )
    n_tr, n_va, _ = _counts(len(subjects), fractions)
    n_classes = len(np.unique(y))
    rng = np.random.default_rng(seed)
    best, best_cov = None, None
    for _ in range(n_candidates):
        perm = rng.permutation(subjects)
        chosen = (perm[:n_tr], perm[n_tr : n_tr + n_va], perm[n_tr + n_va :])
        parts = [np.flatnonzero(np.isin(groups, s)) for s in chosen]
        cov = _class_coverage(y, parts)
        if best_cov is None or cov > best_cov:
            best, best_cov = parts, cov
        if cov == (n_classes,) * 3:
            break
    assert best is not None
    train, val, test = (p.astype(np.int64) for p in best)
    return Split(train, val, test, "subject", seed)


def make_split(kind: str, y: np.ndarray, groups: np.ndarray | None, seed: int) -> Split:
    """``random_split`` or ``subject_split`` by name (the single-split protocols)."""
    if kind == "random":
        return random_split(y, seed)
    if kind == "subject":
        if groups is None:
            raise DataContractError("a subject split needs subject groups")
        return subject_split(groups, y, seed)
    raise DataContractError(f"unknown single split kind {kind!r} (expected 'random' or 'subject')")


def validation_subjects(
    train: np.ndarray, groups: np.ndarray, seed: int, fraction: float = 0.15
) -> tuple[np.ndarray, np.ndarray]:
    """Split training indices into (train, val) by subject.

    ``fraction`` of the subjects (at least one, none when only one subject), chosen with
    ``seed``, go to validation.
    """
    subjects = np.unique(groups[train])
    n_val = 0 if len(subjects) < 2 else max(1, int(round(fraction * len(subjects))))
    val_s = np.random.default_rng(seed).permutation(subjects)[:n_val]
    in_val = np.isin(groups[train], val_s)
    return np.sort(train[~in_val]), np.sort(train[in_val])


def grouped_kfold(
    groups: np.ndarray, n_splits: int = 5, seed: int = 0, val_fraction: float = 0.15
) -> list[Split]:
    """Subject-grouped k-fold (``sklearn.model_selection.GroupKFold``, shuffled by ``seed``).

    Fold k's subjects are the test set; the validation set is ``val_fraction`` of the
    other subjects (:func:`validation_subjects`), the rest train.

    Parameters
    ----------
    groups : array-like, shape (n,)
        Subject id of each recording.
    n_splits : int
        Folds (≥ 2, ≤ number of subjects).
    seed : int
        Seeds the assignment of subjects to folds and the validation subjects.
    val_fraction : float

    Returns
    -------
    list of Split, one per fold
    """
    groups = np.asarray(groups).astype(str)
    subjects = np.unique(groups)
    if not 2 <= n_splits <= len(subjects):
        raise DataContractError(
            f"grouped k-fold needs 2 ≤ n_splits ≤ {len(subjects)} subjects, got {n_splits}"
        )
    splitter = GroupKFold(n_splits=n_splits, shuffle=True, random_state=seed)
    out = []
    for k, (train, test) in enumerate(splitter.split(groups, groups=groups)):
        tr, va = validation_subjects(train, groups, seed * 1000 + k, val_fraction)
        out.append(Split(tr, va, np.sort(test), "kfold", seed, fold=k))
    return out


def leave_one_subject_out(
    groups: np.ndarray, seed: int = 0, val_fraction: float = 0.2
) -> list[Split]:
    """One split per subject (``sklearn.model_selection.LeaveOneGroupOut``).

    The validation set is ``val_fraction`` of the remaining subjects (at least one),
    chosen with ``seed``; the rest train.

    Returns
    -------
    list of Split, one per subject (in sorted subject order)
    """
    groups = np.asarray(groups).astype(str)
    if len(np.unique(groups)) < 3:
        raise DataContractError(
            f"leave-one-subject-out needs ≥ 3 subjects, got {len(np.unique(groups))}"
        )
    out = []
    for k, (train, test) in enumerate(LeaveOneGroupOut().split(groups, groups=groups)):
        tr, va = validation_subjects(train, groups, seed * 1000 + k, val_fraction)
        out.append(Split(tr, va, np.sort(test), "loso", seed, fold=k))
    return out


def fixed_split(
    groups: np.ndarray, train_subjects: list[str], seed: int = 0, val_fraction: float = 0.15
) -> Split:
    """Train (and validate) on the named subjects, test on every other subject.

    Raises
    ------
    DataContractError
        A named subject is not in the data, or no subject is left to test on.
    """
    groups = np.asarray(groups).astype(str)
    names = [str(s) for s in train_subjects]
    unknown = sorted(set(names) - set(groups))
    if unknown:
        raise DataContractError(f"training.train_subjects {unknown} are not subjects of the data")
    in_train = np.isin(groups, names)
    if in_train.all():
        raise DataContractError("training.train_subjects leaves no subject to test on")
    tr, va = validation_subjects(np.flatnonzero(in_train), groups, seed, val_fraction)
    return Split(tr, va, np.flatnonzero(~in_train), "fixed", seed)


def odd_even_split(groups: np.ndarray, seed: int = 0, val_fraction: float = 0.15) -> Split:
    """Cross-subject protocol of UTKinect-style data: odd-numbered subjects train, even test.

    The subject number is the last run of digits in its id (``s07`` → 7).

    Raises
    ------
    DataContractError
        A subject id without a number, or no odd or no even subject.
    """
    groups = np.asarray(groups).astype(str)
    numbers = {}
    for s in np.unique(groups):
        digits = re.findall(r"\d+", s)
        if not digits:
            raise DataContractError(f"odd/even split: subject {s!r} has no number")
        numbers[s] = int(digits[-1])
    odd = [s for s, n in numbers.items() if n % 2 == 1]
    if not odd or len(odd) == len(numbers):
        raise DataContractError("odd/even split needs both odd- and even-numbered subjects")
    split = fixed_split(groups, odd, seed, val_fraction)
    return Split(split.train, split.val, split.test, "odd_even", seed)


def group_transfer_split(
    groups: np.ndarray,
    subject_group: np.ndarray,
    train_group: str,
    test_group: str,
    seed: int = 0,
    val_fraction: float = 0.15,
    kind: str = "adults_to_children",
) -> Split:
    """Train on one population, test on another (KG-10 adults → children).

    Parameters
    ----------
    groups : array-like of str, shape (n,)
        Subject of each recording.
    subject_group : array-like of str, shape (n,)
        Population of each recording (``"adult"`` / ``"child"``).
    train_group, test_group : str

    Raises
    ------
    DataContractError
        A population is absent.
    """
    groups, subject_group = np.asarray(groups).astype(str), np.asarray(subject_group).astype(str)
    tr_idx, te_idx = np.flatnonzero(subject_group == train_group), np.flatnonzero(subject_group == test_group)
    if not len(tr_idx) or not len(te_idx):
        raise DataContractError(f"no {train_group!r} or no {test_group!r} recordings to transfer between")
    tr, va = validation_subjects(tr_idx, groups, seed, val_fraction)
    return Split(tr, va, te_idx, kind, seed)
