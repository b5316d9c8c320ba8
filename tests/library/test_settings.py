"""The [library] settings section."""

from __future__ import annotations

import pytest

from pipeline.config import load_settings
from pipeline.errors import ConfigError


def test_defaults_from_pipeline_toml():
    lib = load_settings().library
    assert (lib.weight_confidence, lib.weight_typicality, lib.weight_stability) == (0.4, 0.3, 0.3)
    assert lib.dtw_band == 0.1 and lib.dtw_feature_set == "paper14"
    assert lib.stability_scale_m == 0.015 and lib.lead_in_s == 0.5


@pytest.mark.parametrize(
    "override, match",
    [
        ("library.dtw_band=0", "dtw_band"),
        ("library.dtw_band=1.5", "dtw_band"),
        ("library.dtw_feature_set='elbows'", "dtw_feature_set"),
        ("library.stability_scale_m=0", "stability_scale_m"),
        ("library.lead_in_s=0", "lead_in_s"),
        ("library.weight_confidence=-1", "weight_confidence"),
    ],
)
def test_impossible_values_are_rejected(override, match):
    with pytest.raises(ConfigError, match=match):
        load_settings(overrides=[override])


def test_all_joints_feature_set_is_allowed():
    assert (
        load_settings(overrides=["library.dtw_feature_set='all'"]).library.dtw_feature_set == "all"
    )
