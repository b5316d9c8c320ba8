"""The Table V network: parameter count, layer shapes, configurable kernel/pool."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pipeline.errors import ConfigError
from pipeline.recognition.cnn import (
    CNNClassifier,
    MotionCNN,
    count_parameters,
    layer_output_shapes,
    min_input_length,
)

#: Table V: (layer, output shape, parameters).
TABLE_V = [
    ("conv1", (118, 100), 4300),
    ("conv2", (116, 100), 30100),
    ("pool", (38, 100), 0),
    ("conv3", (36, 256), 77056),
    ("conv4", (34, 256), 196864),
    ("gap", (256,), 0),
    ("fc", (10,), 2570),
]


def test_parameter_count_matches_table_v() -> None:
    model = MotionCNN(n_features=14, n_classes=10)
    assert count_parameters(model) == 310_890
    per_layer = {
        name: sum(p.numel() for p in getattr(model.features, name, None).parameters())
        for name in ("conv1", "conv2", "conv3", "conv4")
    }
    per_layer["fc"] = sum(p.numel() for p in model.fc.parameters())
    for name, _, params in TABLE_V:
        if params:
            assert per_layer[name] == params, name


def test_layer_output_shapes_match_table_v() -> None:
    shapes = layer_output_shapes(MotionCNN(14, 10), n_frames=120)
    assert shapes == [(name, shape) for name, shape, _ in TABLE_V]


def test_forward_takes_batch_frames_features() -> None:
    torch.manual_seed(0)
    model = MotionCNN(14, 10).eval()
    x = torch.randn(5, 120, 14)
    logits = model(x)
    assert logits.shape == (5, 10)
    # Channels are the feature axis: permuting frames changes the output,
    # the transpose is not a reshape.
    assert not torch.allclose(model(x.flip(1)), logits)


@pytest.mark.parametrize(("kernel", "pool"), [(5, 3), (3, 2), (10, 3), (3, 6)])
def test_kernel_and_pool_are_parameters(kernel: int, pool: int) -> None:
    shapes = dict(layer_output_shapes(MotionCNN(14, 4, kernel_size=kernel, pool_size=pool), 120))
    l1 = 120 - (kernel - 1)
    l2 = l1 - (kernel - 1)
    assert shapes["conv1"] == (l1, 100) and shapes["conv2"] == (l2, 100)
    assert shapes["pool"] == (l2 // pool, 100)
    assert shapes["conv4"] == (l2 // pool - 2 * (kernel - 1), 256)


@pytest.mark.parametrize(("kernel", "pool"), [(3, 3), (5, 2), (10, 6)])
def test_min_input_length_is_tight(kernel: int, pool: int) -> None:
    n = min_input_length(kernel, pool)
    shapes = dict(layer_output_shapes(MotionCNN(14, 3, kernel, pool), n))
    assert shapes["conv4"][0] == 1
    with pytest.raises(RuntimeError):
        layer_output_shapes(MotionCNN(14, 3, kernel, pool), n - 1)


def test_too_short_input_is_a_config_error() -> None:
    X = np.zeros((6, 30, 14), dtype=np.float32)
    clf = CNNClassifier(kernel_size=10, pool_size=6, epochs=1)
    with pytest.raises(ConfigError, match="too few"):
        clf.fit(X, np.array([0, 1] * 3))


def test_dropout_probability_is_the_setting() -> None:
    assert MotionCNN(dropout=0.2).dropout.p == pytest.approx(0.2)
