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


def test_toml_quoted_in_recognition_doc_matches_pipeline_toml() -> None:
    import re
    import textwrap
    import tomllib

    doc = (DEFAULT_CONFIG_PATH.parent / "docs" / "RECOGNITION.md").read_text(encoding="utf-8")
    block = re.search(r"```toml\n(.*?)```", doc, re.S)
    assert block is not None
    quoted = tomllib.loads(textwrap.dedent(block.group(1)))["training"]
    actual = tomllib.loads(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))["training"]
    assert quoted == {k: actual[k] for k in quoted}


def test_pipeline_toml_base_values_are_the_model_defaults() -> None:
    import tomllib

    from pipeline.config import Settings

    table = tomllib.loads(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))
    defaults = Settings().to_dict()
    for section, values in table.items():
        if section == "profiles":
            continue
        if not isinstance(values, dict):
            assert defaults[section] == values, section
            continue
        for key, value in values.items():
            assert defaults[section][key] == value, f"{section}.{key}"


def test_cnn_defaults_come_from_training_settings() -> None:
    pytest.importorskip("torch")
    from pipeline.config import TrainingSettings
    from pipeline.recognition.cnn import CNNClassifier

    est, ts = CNNClassifier(), TrainingSettings()
    for key in ("epochs", "batch_size", "learning_rate", "optimizer", "patience", "dropout"):
        assert getattr(est, key) == getattr(ts, key), key


def test_assignment_is_validated_and_rolled_back() -> None:
    s = load_settings()
    with pytest.raises(ConfigError, match="ingest.source"):
        s.ingest.source = "bogus"  # type: ignore[assignment]
    with pytest.raises(ConfigError, match="savgol_window"):
        s.preprocess.savgol_window = 3
    assert s.ingest.source == "canonical" and s.preprocess.savgol_window == 13
    s.training.epochs = 4
    assert s.training.epochs == 4


def test_settings_pickle_and_dict_round_trip() -> None:
    import pickle

    from pipeline.config import settings_from_dict

    s = load_settings(overrides=["training.seeds=[1, 2]"])
    assert pickle.loads(pickle.dumps(s)) == s
    assert settings_from_dict(s.to_dict()) == s


def test_messages_name_the_key_and_bound() -> None:
    with pytest.raises(ConfigError, match=r"^training\.epochs must be ≥ 1, got 0$"):
        load_settings(overrides=["training.epochs=0"])
    with pytest.raises(ConfigError, match=r"^mlp\.hidden_layers\[1\] must be ≥ 1"):
        load_settings(overrides=["mlp.hidden_layers=[3, 0]"])
    with pytest.raises(ConfigError, match="ingest.z_min_m must be < ingest.z_max_m"):
        load_settings(overrides=["ingest.z_min_m=9.0"])
    with pytest.raises(ConfigError, match="true or false"):
        load_settings(overrides=["ingest.mirror_check=1"])


def test_option_sets_defined_once() -> None:
    from typing import get_args

    from flows.commands._common import SOURCES as CLI_SOURCES
    from pipeline.ingest.sources import SOURCES
    from pipeline.options import Optimizer, PadMode, SourceFormat
    from pipeline.recognition.sequences import PAD_MODES
    from pipeline.recognition.training import OPTIMIZERS

    assert SOURCES == CLI_SOURCES == get_args(SourceFormat)
    assert OPTIMIZERS == get_args(Optimizer) and PAD_MODES == get_args(PadMode)
