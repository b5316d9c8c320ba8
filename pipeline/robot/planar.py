"""The paper's planar balance models (§3.2, equations 3-18), vectorised and resolved.

Sagittal plane (Fig. 2, pitch control). With the stance foot flat, the vectors of
equation (3) are, in the paper's complex notation (real part = x forward, imaginary
part = z up), ``AK = L1∠(90° + α_p)``, ``KH = L2∠(90° + α_p + k_p)``,
``HT = L3∠(90° + α_p + k_p + h_p)`` and ``TCoM = L4∠(90° + α_p + k_p + h_p + t_p)``.
This matches NAO's joint signs: a pitch joint turns about +y, and with the foot flat a
positive ankle pitch leans the shank backwards, so ``Real(AK) = −L1 sin α_p``. Hence

    RealZ = Real(ACoM) = −[L1 sin α + L2 sin(α+k) + L3 sin(α+k+h) + L4 sin(α+k+h+t)]

is the horizontal (x, forward-positive) offset of the whole-body CoM from the stance
ankle, the quantity Algorithm 1 keeps in [−3, 9] cm (the sole spans −5…+11 cm about the
ankle, so this is the sole less about 2 cm at each end). Resolutions of the printed
equations, each checked by the outcome in ``tests/robot``:

* **L1…L4, t_p** (eqs. 5-6): L1 = TibiaLength, L2 = ThighLength, L3 = HipOffsetZ (hip
  to torso origin), L4 = |(x, z)| of the whole-body CoM in the torso frame (from the FK
  of :mod:`pipeline.robot.kinematics`). The printed ``t_p = tan⁻¹(x/z)`` loses the
  quadrant (the CoM is below the torso origin, z < 0); the angle consistent with
  ``TCoM = L4∠(90° + … + t_p)`` is ``t_p = atan2(−x, z)``.
* **Ankle pitch** (eq. 8, Algorithm 1 line 9): ``α = atan2(−S, C)`` with
  ``S = L2 sin k + L3 sin(k+h) + L4 sin(k+h+t)``, ``C = L1 + L2 cos k + …``: the root of
  RealZ = 0 with the CoM above the ankle (the printed ``−tan⁻¹(S/C)`` when C > 0).
* **Knee pitch** (eqs. 9-11): ``A sin k + B cos k = C`` has the two roots
  ``±cos⁻¹(C/√(A²+B²)) + atan2(A, B)`` (+2πn); Algorithm 1 line 14 prints one root and
  ``tan⁻¹(A/B)``. Both roots (and their 2π shifts) are tried; the one inside the knee
  limits closest to the motion's knee is kept; with no root inside (or |C| > √(A²+B²))
  the nearest value is constrained to the limits, as Algorithm 1 does.
* **Hip pitch** (eqs. 12-13): equation (13) drops ``α + k + h`` from the L4 term
  (``L4 sin t_p``), which is exact only when the torso is upright. Solved exactly here:
  ``L3 sin φ + L4 sin(φ + t) = −(L1 sin α + L2 sin(α+k))`` with ``φ = α + k + h``, the same
  two-root rule as the knee.

Frontal plane (Figs. 3-4, roll control), stance leg on side s. With the stance foot
flat, the ankle-to-hip vector is ``L_HA∠(90° + α_r)`` in the same notation (y outward
for the left leg; ``L_HA = L1 cos α_p + L2 cos(α_p + k_p)`` = Img(Z1)), and the torso is
rolled by ``α_r + h_r``. So, with y in the stance sole frame (left positive):

    RealY = L_HA sin α_r + L6 sin(α_r + h_r + τ6) + L5 sin(α_r + h_r + t_r)

* **L5, t_r, L6**: L5 = |(y, z)| of the CoM in the torso frame, ``t_r = atan2(y, z)``
  (the printed ``tan⁻¹(y/z)`` again loses the quadrant); L6 = |HT| =
  √(HipOffsetY² + HipOffsetZ²) with its direction τ6 = atan2(∓HipOffsetY, HipOffsetZ)
  (the torso origin lies HipOffsetY towards the body's midline from the stance hip).
  Equation (15) writes ``L6 sin h_r + L5 sin t_r``: read as the absolute angles of HT and
  TCoM, which is this expression (it reduces to the printed one for α_r = 0, τ6 = 0).
* **Ankle roll** (eqs. 16-17, Algorithm 2 line 15): RealY = 0 solved exactly for α_r,
  ``α_r = atan2(−S, C)`` as for the ankle pitch (the printed ``−sin⁻¹(… / L_HA)`` ignores
  that the torso terms turn with α_r).
* **Hip roll** (eq. 18, Algorithm 2 line 20): RealY = 0 solved exactly for h_r with the
  two-root rule inside the hip-roll limits.
* **Range**: Algorithm 2 reuses "[−3, 9] cm" for RealY, which does not fit the sole
  laterally (inner edge 38 mm, outer 48-50 mm). RealY is checked instead against
  ``[realy_min_m, realy_max_m]`` (``BalanceSettings``), measured OUTWARD from the stance
  ankle; the default [−1.8, 2.9] cm is the sole less 2 cm each side, as [−3, 9] is in x.

The model is quasi-static and planar: the CoM is treated as fixed in the torso frame
while a joint is solved (it is recomputed by FK between iterations), and pitch and roll
are decoupled. :mod:`pipeline.robot.abtn` checks every result with the full FK CoM
against the true support polygon.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pipeline.robot.model import RobotModel


class SagittalModel(NamedTuple):
    """Planar pitch model (Fig. 2): lengths in metres, angle in radians, arrays (n,)."""

    l1: np.ndarray
    l2: np.ndarray
    l3: np.ndarray
    l4: np.ndarray
    t_p: np.ndarray


class FrontalModel(NamedTuple):
    """Planar roll model (Figs. 3-4): lengths in metres, angles in radians, arrays (n,)."""

    l_ha: np.ndarray
    l5: np.ndarray
    t_r: np.ndarray
    l6: np.ndarray
    tau6: np.ndarray


def sagittal_model(com_torso: np.ndarray, model: RobotModel) -> SagittalModel:
    """L1…L4 and t_p (eqs. 5-6) from the robot's geometry and the current CoM.

    Parameters
    ----------
    com_torso : ndarray, shape (n, 3), metres
        Whole-body CoM in the torso frame.
    model : RobotModel
    """
    x, z = com_torso[:, 0], com_torso[:, 2]
    n = len(com_torso)
    d = model.dims
    return SagittalModel(
        np.full(n, d.tibia_length), np.full(n, d.thigh_length), np.full(n, d.hip_offset_z),
        np.hypot(x, z), np.arctan2(-x, z),
    )  # fmt: skip


def hip_ankle_height(
    ankle_pitch: np.ndarray, knee_pitch: np.ndarray, model: RobotModel
) -> np.ndarray:
    """``L_HA = Img(Z1) = L1 cos α_p + L2 cos(α_p + k_p)``, metres, shape (n,)."""
    d = model.dims
    return d.tibia_length * np.cos(ankle_pitch) + d.thigh_length * np.cos(ankle_pitch + knee_pitch)


def frontal_model(
    com_torso: np.ndarray,
    side: str,
    ankle_pitch: np.ndarray,
    knee_pitch: np.ndarray,
    model: RobotModel,
) -> FrontalModel:
    """L_HA, L5, t_r, L6 and τ6 (eqs. 15-17) for a stance leg.

    Parameters
    ----------
    com_torso : ndarray, shape (n, 3), metres
    side : {"L", "R"}
        The stance leg.
    ankle_pitch, knee_pitch : ndarray, shape (n,), radians
        The stance leg's pitch angles (after pitch control).
    model : RobotModel
    """
    y, z = com_torso[:, 1], com_torso[:, 2]
    d = model.dims
    hip_y = d.hip_offset_y if side == "L" else -d.hip_offset_y
    n = len(com_torso)
    return FrontalModel(
        hip_ankle_height(ankle_pitch, knee_pitch, model),
        np.hypot(y, z), np.arctan2(y, z),
        np.full(n, np.hypot(d.hip_offset_y, d.hip_offset_z)), np.full(n, np.arctan2(-hip_y, d.hip_offset_z)),
    )  # fmt: skip


# --------------------------------------------------------------------------- pitch


def sagittal_com_offset(
    ankle_pitch: np.ndarray, knee_pitch: np.ndarray, hip_pitch: np.ndarray, m: SagittalModel
) -> np.ndarray:
    """RealZ (eq. 7): forward offset of the CoM from the stance ankle, metres, shape (n,).

    Parameters
    ----------
    ankle_pitch, knee_pitch, hip_pitch : ndarray, shape (n,), radians
        The stance leg's pitch angles.
    m : SagittalModel
    """
    a, k, h = ankle_pitch, knee_pitch, hip_pitch
    return -(
        m.l1 * np.sin(a)
        + m.l2 * np.sin(a + k)
        + m.l3 * np.sin(a + k + h)
        + m.l4 * np.sin(a + k + h + m.t_p)
    )


def ankle_pitch_for_balance(
    hip_pitch: np.ndarray, knee_pitch: np.ndarray, m: SagittalModel
) -> np.ndarray:
    """Ankle pitch that puts the CoM over the ankle (eq. 8, resolved), radians, shape (n,).

    Parameters
    ----------
    hip_pitch, knee_pitch : ndarray, shape (n,), radians
    m : SagittalModel
    """
    k, h = knee_pitch, hip_pitch
    s = m.l2 * np.sin(k) + m.l3 * np.sin(k + h) + m.l4 * np.sin(k + h + m.t_p)
    c = m.l1 + m.l2 * np.cos(k) + m.l3 * np.cos(k + h) + m.l4 * np.cos(k + h + m.t_p)
    return np.arctan2(-s, c)


def solve_sinusoid(
    A: np.ndarray | float,
    B: np.ndarray | float,
    C: np.ndarray | float,
    current: np.ndarray | float,
    lo: np.ndarray | float,
    hi: np.ndarray | float,
) -> np.ndarray:
    """Return the root of ``A sin x + B cos x = C`` inside [lo, hi] closest to ``current``.

    ``A sin x + B cos x = R sin(x + ψ)`` with ``R = √(A² + B²)``, ``ψ = atan2(B, A)``; the
    roots are ``sin⁻¹(C/R) − ψ`` and ``π − sin⁻¹(C/R) − ψ`` plus 2πn. When no root lies in
    [lo, hi], or |C| > R (no exact root: the extremum is taken), the candidate nearest
    to the interval is clipped into it (the paper's ``constrain``).

    Parameters
    ----------
    A, B, C, current, lo, hi : array-like, shape (n,)

    Returns
    -------
    ndarray, shape (n,), always finite and inside [lo, hi].
    """
    A, B, C, current, lo, hi = np.broadcast_arrays(*map(np.asarray, (A, B, C, current, lo, hi)))
    R = np.hypot(A, B)
    psi = np.arctan2(B, A)
    r = np.clip(np.divide(C, R, out=np.zeros(R.shape), where=R > 1e-12), -1.0, 1.0)
    base = np.arcsin(r)
    roots = np.stack([base - psi, np.pi - base - psi], axis=-1)
    # wrap near `current`, then also try ±2π
    roots = current[..., None] + np.mod(roots - current[..., None] + np.pi, 2 * np.pi) - np.pi
    cands = np.concatenate([roots, roots - 2 * np.pi, roots + 2 * np.pi], axis=-1)
    clipped = np.clip(cands, lo[..., None], hi[..., None])
    violation = np.abs(cands - clipped)
    score = violation * 1e6 + np.abs(clipped - current[..., None])
    best = np.argmin(score, axis=-1)
    return np.take_along_axis(clipped, best[..., None], axis=-1)[..., 0]


def knee_pitch_for_balance(
    ankle_pitch: np.ndarray,
    hip_pitch: np.ndarray,
    knee_now: np.ndarray,
    lo: np.ndarray | float,
    hi: np.ndarray | float,
    m: SagittalModel,
) -> np.ndarray:
    """Knee pitch that puts the CoM over the ankle (eqs. 9-11, resolved), radians.

    Parameters
    ----------
    ankle_pitch, hip_pitch : array, shape (n,), radians
    knee_now : array, shape (n,), radians
        The motion's knee pitch (picks among the roots).
    lo, hi : array or float, radians
        Knee limits.
    m : SagittalModel

    Returns
    -------
    ndarray, shape (n,), radians, inside [lo, hi].
    """
    a, h = ankle_pitch, hip_pitch
    A = m.l2 * np.cos(a) + m.l3 * np.cos(a + h) + m.l4 * np.cos(a + h + m.t_p)
    B = m.l2 * np.sin(a) + m.l3 * np.sin(a + h) + m.l4 * np.sin(a + h + m.t_p)
    C = -m.l1 * np.sin(a)
    return solve_sinusoid(A, B, C, knee_now, lo, hi)


def hip_pitch_for_balance(
    ankle_pitch: np.ndarray,
    knee_pitch: np.ndarray,
    hip_now: np.ndarray,
    lo: np.ndarray | float,
    hi: np.ndarray | float,
    m: SagittalModel,
) -> np.ndarray:
    """Hip pitch that puts the CoM over the ankle (eqs. 12-13, solved exactly), radians.

    ``L3 sin φ + L4 sin(φ + t_p) = −(L1 sin α + L2 sin(α + k))`` for ``φ = α + k + h``;
    the limits [lo, hi] of h become [lo + α + k, hi + α + k] for φ.

    Parameters
    ----------
    ankle_pitch, knee_pitch : ndarray, shape (n,), radians
    hip_now : ndarray, shape (n,), radians
        The motion's hip pitch (picks among the roots).
    lo, hi : ndarray or float, radians
        Hip-pitch limits.
    m : SagittalModel

    Returns
    -------
    ndarray, shape (n,), radians, inside [lo, hi].
    """
    a, k = ankle_pitch, knee_pitch
    A = m.l3 + m.l4 * np.cos(m.t_p)
    B = m.l4 * np.sin(m.t_p)
    C = -(m.l1 * np.sin(a) + m.l2 * np.sin(a + k))
    phi = solve_sinusoid(A, B, C, a + k + hip_now, lo + a + k, hi + a + k)
    return phi - a - k


# --------------------------------------------------------------------------- roll


def frontal_com_offset(ankle_roll: np.ndarray, hip_roll: np.ndarray, m: FrontalModel) -> np.ndarray:
    """RealY (eq. 15, resolved): lateral CoM offset from the stance ankle, metres (+y left).

    Parameters
    ----------
    ankle_roll, hip_roll : ndarray, shape (n,), radians
        The stance leg's roll angles.
    m : FrontalModel

    Returns
    -------
    ndarray, shape (n,), metres.
    """
    phi = ankle_roll + hip_roll
    return m.l_ha * np.sin(ankle_roll) + m.l6 * np.sin(phi + m.tau6) + m.l5 * np.sin(phi + m.t_r)


def ankle_roll_for_balance(hip_roll: np.ndarray, m: FrontalModel) -> np.ndarray:
    """Ankle roll that puts the CoM over the stance ankle (eqs. 16-17, resolved), radians.

    Parameters
    ----------
    hip_roll : ndarray, shape (n,), radians
    m : FrontalModel

    Returns
    -------
    ndarray, shape (n,), radians.
    """
    h = hip_roll
    s = m.l6 * np.sin(h + m.tau6) + m.l5 * np.sin(h + m.t_r)
    c = m.l_ha + m.l6 * np.cos(h + m.tau6) + m.l5 * np.cos(h + m.t_r)
    return np.arctan2(-s, c)


def hip_roll_for_balance(
    ankle_roll: np.ndarray,
    hip_now: np.ndarray,
    lo: np.ndarray | float,
    hi: np.ndarray | float,
    m: FrontalModel,
) -> np.ndarray:
    """Hip roll that puts the CoM over the stance ankle (eq. 18, solved exactly), radians.

    ``(L6 cos τ6 + L5 cos t_r) sin φ + (L6 sin τ6 + L5 sin t_r) cos φ = −L_HA sin α_r`` for
    ``φ = α_r + h_r``; the root inside the hip-roll limits closest to the motion's.

    Parameters
    ----------
    ankle_roll : ndarray, shape (n,), radians
    hip_now : ndarray, shape (n,), radians
        The motion's hip roll (picks among the roots).
    lo, hi : ndarray or float, radians
        Hip-roll limits.
    m : FrontalModel

    Returns
    -------
    ndarray, shape (n,), radians, inside [lo, hi].
    """
    a = ankle_roll
    A = m.l6 * np.cos(m.tau6) + m.l5 * np.cos(m.t_r)
    B = m.l6 * np.sin(m.tau6) + m.l5 * np.sin(m.t_r)
    C = -m.l_ha * np.sin(a)
    phi = solve_sinusoid(A, B, C, a + hip_now, lo + a, hi + a)
    return phi - a
