"""Parameters of the physics check (the ``[physics]`` section of ``pipeline.toml``).

:class:`PhysicsParams` holds the defaults; :func:`physics_params` accepts the project's
``Settings`` (uses ``settings.physics``), its ``physics`` section, this dataclass or None
(defaults), so the physics functions work before and after the section exists.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from pipeline.errors import ConfigError


@dataclass(frozen=True)
class PhysicsParams:
    """Simulation, servo, contact and verdict parameters (units in the names)."""

    #: Leg (and every other joint's) servo stiffness, N·m/rad; the check runs each one.
    stiffnesses: tuple[float, ...] = (50.0, 100.0)
    #: Servo damping (position actuator kv), N·m·s/rad.
    servo_damping_nms_per_rad: float = 1.0
    #: Reflected rotor inertia added to every joint (MuJoCo armature), kg·m².
    armature_kgm2: float = 0.01
    #: Passive joint friction loss, N·m (gear friction).
    frictionloss_nm: float = 0.02
    #: Sole–floor sliding friction coefficient.
    friction: float = 1.0
    #: Simulation time step, seconds (implicitfast integrator).
    timestep_s: float = 0.002
    #: Settling time in the first pose before playback, seconds.
    settle_s: float = 1.0
    #: Hold of the last pose after playback, seconds.
    hold_s: float = 1.0
    #: Record every n-th simulation step (10 ms at the defaults).
    record_every: int = 5
    #: A fall: torso below this share of its pose's standing height ...
    fall_height_ratio: float = 0.6
    #: ... or torso tilted more than this from its pose's upright, degrees.
    fall_tilt_deg: float = 45.0
    #: Also the issue's literal criterion: the same thresholds against the vertical and
    #: the settled StandInit height (what an outside check applies to the exported files).
    literal_fall: bool = True
    #: Verdict margins: a pass needs the torso above this height share and below this tilt.
    pass_height_ratio: float = 0.75
    pass_tilt_deg: float = 25.0
    #: Verdict: stance-foot slip at most this, millimetres.
    max_slip_mm: float = 20.0
    #: Verdict: a lifted foot carries no load on at least this share of its lifted frames.
    min_lift_unloaded: float = 0.5
    #: A foot bears load when its normal contact force exceeds this, newtons.
    contact_force_n: float = 1.0
    #: A trajectory lifts a foot where its lowest sole point is this far above the other
    #: sole's plane (used when the trajectory has no contact columns), metres.
    lift_threshold_m: float = 0.02
    #: Shorter lifts are not planned steps (retiming / IK artefacts), seconds.
    min_lift_s: float = 0.2
    #: Robustness variant (run at the lowest stiffness): friction scale, damping scale and
    #: a servo command delay, so a pass does not hinge on this simulator's parameters.
    robust_variant: bool = True
    robust_friction_scale: float = 0.7
    robust_damping_scale: float = 0.5
    robust_delay_s: float = 0.02
    robust_stiffness_scale: float = 0.8
    robust_sole_scale: float = 0.95
    #: Physics flow: recordings simulated per motion and version in the default flow
    #: (0 = all), the sampling seed, and whether the library gates on the verdict.
    sample_per_motion: int = 3
    sample_seed: int = 0
    gate_library: bool = True
    #: Library: at most this many candidates per motion are simulated, best-ranked first.
    max_checks_per_motion: int = 8

    def validate(self) -> None:
        """Raise :class:`~pipeline.errors.ConfigError` on impossible values."""
        if not self.stiffnesses or min(self.stiffnesses) <= 0:
            raise ConfigError("physics.stiffnesses must be a non-empty list of positive N·m/rad")
        if not 0 < self.timestep_s <= 0.01:
            raise ConfigError("physics.timestep_s must be in (0, 0.01] s")
        if self.record_every < 1:
            raise ConfigError("physics.record_every must be ≥ 1")
        if not 0 < self.fall_height_ratio < 1 or not 0 < self.fall_tilt_deg < 90:
            raise ConfigError(
                "physics.fall_height_ratio must be in (0, 1), fall_tilt_deg in (0, 90)"
            )
        if min(self.settle_s, self.hold_s, self.robust_delay_s, self.friction) < 0:
            raise ConfigError("physics durations, delay and friction must be ≥ 0")
        if self.sample_per_motion < 0:
            raise ConfigError("physics.sample_per_motion must be ≥ 0 (0 = all)")


_FIELDS = tuple(f.name for f in fields(PhysicsParams))


def physics_params(settings: Any = None) -> PhysicsParams:
    """Return the physics parameters from ``Settings``, its ``physics`` section, or defaults.

    Parameters
    ----------
    settings : Settings, section object, PhysicsParams, mapping or None
        Attributes named like :class:`PhysicsParams` fields are read; missing ones keep
        their defaults.
    """
    if isinstance(settings, PhysicsParams):
        return settings
    if settings is None:
        return PhysicsParams()
    section = getattr(settings, "physics", settings)
    if isinstance(section, dict):
        values = {k: v for k, v in section.items() if k in _FIELDS}
    else:
        values = {k: getattr(section, k) for k in _FIELDS if hasattr(section, k)}
    if "stiffnesses" in values:
        values["stiffnesses"] = tuple(float(s) for s in values["stiffnesses"])
    out = PhysicsParams(**values)
    out.validate()
    return out


__all__ = ["PhysicsParams", "physics_params"]
