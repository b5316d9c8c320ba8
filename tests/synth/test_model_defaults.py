"""The synth models' own defaults agree with the [synth] section they are built from."""

from __future__ import annotations

import dataclasses

import pytest

from pipeline.config import SynthSettings
from pipeline.synth.camera import CameraModel
from pipeline.synth.sensor import SensorModel
from pipeline.synth.subjects import PopulationModel


@pytest.mark.parametrize(("model", "prefix"), [(SensorModel, ""), (PopulationModel, ""), (CameraModel, "camera_")])
def test_model_defaults_equal_the_synth_settings(model, prefix):
    settings = SynthSettings()
    shared = []
    for f in dataclasses.fields(model):
        key = next((k for k in (prefix + f.name, f.name) if k in SynthSettings.model_fields), None)
        if key is not None:
            shared.append(f.name)
            assert f.default == getattr(settings, key), f"{model.__name__}.{f.name} != synth.{key}"
    assert len(shared) >= 3
