"""physics_params: the [physics] section (PhysicsSettings) is the one source of the defaults and bounds."""

from __future__ import annotations

import pytest

from pipeline.config import PhysicsSettings, Settings
from pipeline.errors import ConfigError
from pipeline.physics.params import physics_params


def test_defaults_and_sections_are_the_pydantic_section():
    settings = Settings()
    assert physics_params() == PhysicsSettings()
    assert physics_params(settings) is settings.physics
    assert physics_params(settings.physics) is settings.physics


def test_a_mapping_is_validated_by_the_section_bounds():
    p = physics_params({"stiffnesses": (40, 80), "robust_variant": False, "unknown": 1})
    assert p.stiffnesses == [40.0, 80.0] and p.robust_variant is False
    with pytest.raises(ConfigError, match="physics.timestep_s"):
        physics_params({"timestep_s": 0.5})
