"""Saved models and tables load without running code; a bad file gives one clear error."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.errors import DataContractError
from pipeline.recognition.base import file_sha256, load_classifier
from pipeline.recognition.mlp import MLPMotionClassifier
from pipeline.safe_io import ArrayMLP, load_arrays, mlp_to_arrays, read_parquet


def _data(seed: int = 0, n: int = 24, frames: int = 20, features: int = 4):
    rng = np.random.default_rng(seed)
    y = np.repeat(np.array(["a", "b", "c"]), n // 3)
    X = rng.normal(0, 0.3, (n, frames, features)).astype(np.float32)
    X += (np.searchsorted(["a", "b", "c"], y)[:, None, None]).astype(np.float32)
    return X, y


@pytest.fixture(scope="module")
def mlp_dir(tmp_path_factory):
    X, y = _data()
    model = MLPMotionClassifier(hidden_layers=(8,), max_iter=200, seed=0).fit(X, y)
    out = tmp_path_factory.mktemp("mlp")
    model.save(out)
    return out, model, X


class _Bomb:
    """Unpickling this creates a marker file: proof that a load executed code (no joblib)."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (Path(self.marker),))


def test_mlp_saves_plain_arrays_and_predicts_identically(mlp_dir):
    out, model, X = mlp_dir
    assert (out / "model.npz").is_file() and not list(out.glob("*.joblib"))
    back = load_classifier(out)
    assert isinstance(back.pipeline_, ArrayMLP)
    np.testing.assert_allclose(back.predict_proba(X), model.predict_proba(X), atol=1e-10)
    assert (back.predict(X) == model.predict(X)).all()


def test_array_mlp_matches_sklearn_for_two_classes():
    from sklearn.neural_network import MLPClassifier as SkMLP
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    rng = np.random.default_rng(1)
    X = rng.normal(size=(40, 5))
    y = (X[:, 0] > 0).astype(int)
    pipe = make_pipeline(
        StandardScaler(), SkMLP((6, 4), activation="tanh", max_iter=300, random_state=0)
    )
    pipe.fit(X, y)
    np.testing.assert_allclose(
        ArrayMLP(mlp_to_arrays(pipe)).predict_proba(X), pipe.predict_proba(X), atol=1e-10
    )


def _resign(out: Path) -> None:
    """What an attacker who can write the folder does: fix the sidecar's hash."""
    sidecar = out / "model.json"
    meta = json.loads(sidecar.read_text())
    meta["model_sha256"] = file_sha256(out / meta["model_file"])
    sidecar.write_text(json.dumps(meta))


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.iterdir():
        (dst / f.name).write_bytes(f.read_bytes())
    return dst


def test_tampered_pickle_model_is_refused_without_running_it(mlp_dir, tmp_path):
    out = _copy(mlp_dir[0], tmp_path / "m")
    marker = tmp_path / "executed"
    (out / "model.npz").write_bytes(pickle.dumps(_Bomb(str(marker))))
    _resign(out)
    with pytest.raises(DataContractError) as info:
        load_classifier(out)
    assert str(out / "model.npz") in str(info.value)
    assert not marker.exists(), "loading a model must never execute code"


def test_object_array_in_npz_is_refused_without_running_it(mlp_dir, tmp_path):
    out = _copy(mlp_dir[0], tmp_path / "m")
    marker = tmp_path / "executed"
    arrays = dict(load_arrays(out / "model.npz"))
    arrays["mean"] = np.array([_Bomb(str(marker))], dtype=object)
    with open(out / "model.npz", "wb") as fh:
        np.savez(fh, **arrays)
    _resign(out)
    with pytest.raises(DataContractError, match="pickled objects; refused"):
        load_classifier(out)
    assert not marker.exists()


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_damaged_mlp_file_gives_one_clear_error(mlp_dir, tmp_path, damage):
    out = _copy(mlp_dir[0], tmp_path / "m")
    path = out / "model.npz"
    data = path.read_bytes()
    path.write_bytes(
        {"truncate": data[: len(data) // 2], "garbage": b"\x00junk" * 50, "empty": b""}[damage]
    )
    with pytest.raises(DataContractError) as info:
        load_classifier(out)  # the sidecar hash catches it first
    assert str(path) in str(info.value) and "\n" not in str(info.value)
    _resign(out)  # and with a matching hash, the reader itself refuses it
    with pytest.raises(DataContractError) as info:
        load_classifier(out)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_incompatible_mlp_arrays_give_a_clear_error(mlp_dir, tmp_path):
    out = _copy(mlp_dir[0], tmp_path / "m")
    arrays = dict(load_arrays(out / "model.npz"))
    arrays["W0"] = arrays["W0"][:-1]  # one input fewer: layers no longer chain
    with open(out / "model.npz", "wb") as fh:
        np.savez(fh, **arrays)
    _resign(out)
    with pytest.raises(DataContractError, match="incompatible MLP model file"):
        load_classifier(out)


@pytest.mark.parametrize("damage", ["truncate", "garbage"])
def test_damaged_parquet_gives_one_clear_error(tmp_path, damage):
    path = tmp_path / "t.parquet"
    pd.DataFrame({"a": np.arange(100), "b": np.linspace(0, 1, 100)}).to_parquet(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2] if damage == "truncate" else b"PAR1" + b"x" * 100)
    with pytest.raises(DataContractError) as info:
        read_parquet(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_damaged_ledger_names_the_file(tmp_path):
    from pipeline.ingest.ledger import read_ledger

    path = tmp_path / "recordings.parquet"
    path.write_bytes(b"PAR1 truncated")
    with pytest.raises(DataContractError) as info:
        read_ledger(path)
    assert str(path) in str(info.value)


def test_torch_weights_loader_refuses_pickled_code(tmp_path):
    torch = pytest.importorskip("torch")
    from pipeline.safe_io import load_torch_weights

    marker = tmp_path / "executed"
    path = tmp_path / "model.pt"
    torch.save({"w": torch.zeros(2), "bomb": _Bomb(str(marker))}, path)
    with pytest.raises(DataContractError, match="refused"):
        load_torch_weights(path)
    assert not marker.exists()
    path.write_bytes(b"not a zip")
    with pytest.raises(DataContractError, match=str(path)):
        load_torch_weights(path)


def test_incompatible_cnn_weights_give_one_clear_error(tmp_path):
    torch = pytest.importorskip("torch")
    from pipeline.recognition.cnn import CNNClassifier

    X, y = _data(n=12, frames=24)
    model = CNNClassifier(epochs=1, seed=0).fit(X, y)
    out = tmp_path / "cnn"
    model.save(out)
    weights = torch.load(out / "model.pt", weights_only=True)
    torch.save({k: v[..., :1] for k, v in weights.items()}, out / "model.pt")  # wrong shapes
    _resign(out)
    with pytest.raises(DataContractError) as info:
        load_classifier(out)
    assert str(out / "model.pt") in str(info.value) and "\n" not in str(info.value)
