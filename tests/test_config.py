"""Settings: defaults, TOML loading, overrides and rejection of bad values."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.config import DEFAULT_CONFIG_PATH, load_settings, parse_override
from pipeline.errors import ConfigError


def test_default_file_matches_paper_parameters() -> None:
    s = load_settings()
    assert DEFAULT_CONFIG_PATH.is_file()
    assert s.preprocess.sample_rate_hz == 30.0
    assert (s.preprocess.savgol_order, s.preprocess.savgol_window) == (5, 13)
    assert s.tensors.pad_length == 120
    assert s.training.batch_size == 121
    paper = load_settings(profile="paper")
    assert paper.training.learning_rate == 1e-4 and paper.training.epochs == 1000


def test_override_and_profile() -> None:
    s = load_settings(overrides=["training.epochs=7", "tensors.pad_mode=centre", "seed=3"])
    assert s.training.epochs == 7 and s.tensors.pad_mode == "centre" and s.seed == 3
    paper = load_settings(profile="paper")
    assert paper.training.epochs == 1000 and paper.training.patience == 0
    assert paper.profile == "paper"


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("preprocess.savgol_window=12", "must be odd"),
        ("preprocess.savgol_window=5", "greater than"),
        ("tensors.pad_length=0", "pad_length"),
        ("training.epochs=ten", "integer"),
        ("training.bogus=1", "unknown key training.bogus"),
        ("nosuchsection.x=1", "unknown key"),
        ("tensors.pad_mode=middle", "pad_mode"),
    ],
)
def test_bad_values_rejected(override: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_settings(overrides=[override])


def test_unknown_key_in_file(tmp_path: Path) -> None:
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[preprocess]\nsavgol_windw = 13\n")
    with pytest.raises(ConfigError, match="savgol_windw"):
        load_settings(cfg)


def test_missing_file_and_profile(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not found"):
        load_settings(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="unknown profile"):
        load_settings(profile="nonexistent")


def test_parse_override_types() -> None:
    assert parse_override("a.b=3") == ("a.b", 3)
    assert parse_override("a.b=[1, 2]") == ("a.b", [1, 2])
    assert parse_override("a.b=word") == ("a.b", "word")
