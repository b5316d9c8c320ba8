"""Physics check: a MuJoCo NAO built from the project's robot tables, playback, verdict.

Public API (shapes and units in each docstring):

* model: :func:`build_nao_mjcf` (MJCF XML from :class:`~pipeline.robot.model.RobotModel`),
  :func:`~pipeline.physics.model.compiled_model`;
* playback: :func:`simulate_playback` → :class:`PlaybackResult` (falls, slip, lift,
  centre of pressure), :class:`Variant` (friction / damping / delay perturbation);
* verdict: :func:`check_trajectory` → :class:`PhysicsVerdict` over ``physics.stiffnesses``
  and the robust variant;
* parameters: :func:`physics_params` → the ``[physics]`` section,
  :class:`~pipeline.config.PhysicsSettings` (its defaults and bounds are defined there).

``mujoco`` is imported only when a model is compiled or simulated.
"""

from pipeline.physics.model import build_nao_mjcf
from pipeline.physics.params import physics_params
from pipeline.physics.playback import PlaybackResult, Variant, simulate_playback
from pipeline.physics.verdict import PhysicsVerdict, check_trajectory, run_variants

__all__ = [
    "PhysicsVerdict",
    "PlaybackResult",
    "Variant",
    "build_nao_mjcf",
    "check_trajectory",
    "physics_params",
    "run_variants",
    "simulate_playback",
]
