"""Recognition speed: CNN training throughput, inference latency and throughput, baselines.

Training speed is reported in samples/s and as a fraction of the machine's own
float32 matmul rate measured in the same run (GFLOP/s of an n × n torch matmul),
so numbers from different machines compare. The CNN's FLOPs per sample are
counted analytically from Table V (a training step ≈ 3 × the forward FLOPs).

Run: ``python -m benchmarks.bench_recognition [--device cpu|cuda|auto]
[--threads N] [--quick]``. Writes ``benchmarks/results/recognition-<device>-<time>.json``
(git-ignored) and prints it.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import torch

from benchmarks.common import result_path
from pipeline.atomic import write_json_atomic
from pipeline.layout import BENCH_RESULTS_DIR
from pipeline.options import Device, options_of
from pipeline.recognition.cnn import CNNClassifier, MotionCNN, count_parameters
from pipeline.recognition.hmm import HMMClassifier
from pipeline.recognition.mlp import MLPMotionClassifier
from pipeline.recognition.training import make_optimizer, resolve_device


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize()


def matmul_gflops(device: torch.device, n: int = 1024, repeats: int = 10) -> float:
    """Best-of-``repeats`` float32 matmul rate, GFLOP/s (2 n³ FLOPs per product)."""
    a = torch.randn(n, n, device=device)
    b = torch.randn(n, n, device=device)
    for _ in range(2):
        a @ b
    _sync(device)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        a @ b
        _sync(device)
        best = min(best, time.perf_counter() - t0)
    return 2 * n**3 / best / 1e9


def cnn_forward_flops(model: MotionCNN, n_frames: int = 120) -> int:
    """Multiply-adds × 2 of one forward pass (convolutions and the linear layer)."""
    flops, length = 0, n_frames
    for name, layer in model.features.named_children():
        if name.startswith("conv"):
            length = length - layer.kernel_size[0] + 1
            flops += 2 * length * layer.out_channels * layer.in_channels * layer.kernel_size[0]
        elif name == "pool":
            length = length // layer.kernel_size
    flops += 2 * model.fc.in_features * model.fc.out_features
    return flops


def bench_training(device: torch.device, steps: int, batch_size: int = 121) -> dict[str, Any]:
    """CNN training steps per second (Adam, cross-entropy, batch 121 × 120 × 14)."""
    torch.manual_seed(0)
    model = MotionCNN(14, 10).to(device).train()
    opt = make_optimizer("adam", model.parameters(), 1e-4)
    loss_fn = torch.nn.CrossEntropyLoss()
    x = torch.randn(batch_size, 120, 14, device=device)
    y = torch.randint(0, 10, (batch_size,), device=device)

    def step() -> None:
        opt.zero_grad(set_to_none=True)
        loss_fn(model(x), y).backward()
        opt.step()

    for _ in range(3):
        step()
    _sync(device)
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    _sync(device)
    seconds = time.perf_counter() - t0
    samples_per_s = steps * batch_size / seconds
    flops = 3 * cnn_forward_flops(model)
    return {
        "batch_size": batch_size,
        "steps": steps,
        "samples_per_s": samples_per_s,
        "step_ms": 1000 * seconds / steps,
        "train_flops_per_sample": flops,
        "achieved_gflops": samples_per_s * flops / 1e9,
    }


def bench_inference(device: torch.device, repeats: int) -> dict[str, Any]:
    """Batch-1 latency (network alone and through ``predict_proba``) and batch throughput."""
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    X = rng.standard_normal((24, 120, 14)).astype(np.float32)
    y = np.repeat(np.arange(3), 8)
    clf = CNNClassifier(epochs=1, batch_size=24, device=str(device.type), seed=0).fit(X, y)
    model = clf.network_.eval()
    x1 = torch.from_numpy(X[:1]).to(device)

    def timed(fn: Callable[[], object], n: int) -> list[float]:
        for _ in range(10):
            fn()
        _sync(device)
        out = []
        for _ in range(n):
            t0 = time.perf_counter()
            fn()
            _sync(device)
            out.append(time.perf_counter() - t0)
        return out

    with torch.inference_mode():
        net = timed(lambda: model(x1), repeats)
    api = timed(lambda: clf.predict_proba(X[:1]), repeats)
    xb = torch.from_numpy(rng.standard_normal((256, 120, 14)).astype(np.float32)).to(device)
    with torch.inference_mode():
        batch = timed(lambda: model(xb), max(5, repeats // 20))

    def q(v: list[float], p: float) -> float:
        return 1000 * float(np.quantile(v, p))

    return {
        "batch1_network_ms_p50": q(net, 0.5),
        "batch1_network_ms_p95": q(net, 0.95),
        "batch1_predict_proba_ms_p50": q(api, 0.5),
        "batch1_predict_proba_ms_p95": q(api, 0.95),
        "batch256_samples_per_s": 256 / statistics.median(batch),
    }


def random_walks(n_classes: int, per_class: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero-padded random-walk sequences: X (n, 120, 14) float32, labels y (n,), lengths (n,).

    ``per_class`` sequences of each of ``n_classes`` classes (labels in order), 40–120
    frames each.
    """
    rng = np.random.default_rng(seed)
    n = n_classes * per_class
    lengths = rng.integers(40, 121, n)
    X = np.zeros((n, 120, 14), dtype=np.float32)
    for i, length in enumerate(lengths):
        X[i, :length] = np.cumsum(0.05 * rng.standard_normal((length, 14)), axis=0)
    return X, np.repeat(np.arange(n_classes), per_class), lengths


def bench_baselines(n_classes: int = 10, per_class: int = 30) -> dict[str, Any]:
    """HMM and MLP fit time and prediction throughput on random-walk sequences."""
    X, y, lengths = random_walks(n_classes, per_class)
    n = len(y)
    out: dict[str, Any] = {"n_sequences": n, "n_frames": int(lengths.sum())}
    for name, clf in (("hmm", HMMClassifier()), ("mlp", MLPMotionClassifier(max_iter=200))):
        t0 = time.perf_counter()
        clf.fit(X, y, lengths)
        fit_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        clf.predict_proba(X, lengths)
        pred_s = time.perf_counter() - t0
        out[name] = {"fit_seconds": fit_s, "predict_sequences_per_s": n / pred_s}
    return out


def bench_fit_predict(epochs: int = 20, per_class: int = 30, n_classes: int = 10) -> dict[str, Any]:
    """MiniRocket and the CNN fitted and applied on the same random-walk sequences (s)."""
    from pipeline.recognition.minirocket import MiniRocketClassifier

    rng = np.random.default_rng(0)
    n = n_classes * per_class
    X = np.cumsum(0.05 * rng.standard_normal((n, 120, 14)), axis=1).astype(np.float32)
    y = np.repeat(np.arange(n_classes), per_class)
    out: dict[str, Any] = {"n_sequences": n, "cnn_epochs": epochs}
    for name, clf in (
        ("cnn", CNNClassifier(epochs=epochs, batch_size=121, patience=epochs, seed=0)),
        ("minirocket", MiniRocketClassifier(seed=0)),
    ):
        t0 = time.perf_counter()
        clf.fit(X, y)
        fit_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        clf.predict_proba(X)
        out[name] = {"fit_s": fit_s, "predict_s": time.perf_counter() - t0}
    return out


def bench_methods(per_class: int = 20, n_classes: int = 10, latency_repeats: int = 20) -> dict[str, Any]:
    """Every registered method, with the default settings: fit time (s) and batch-1 latency (ms).

    The same random-walk sequences for all (``per_class`` × ``n_classes`` sequences of
    40–120 frames × 14 channels); latency is the median ``predict_proba`` of one sequence.
    """
    from pipeline.config import load_settings
    from pipeline.recognition.methods import ESTIMATORS

    settings = load_settings()
    X, y, lengths = random_walks(n_classes, per_class)
    n = len(y)
    out: dict[str, Any] = {"n_sequences": n}
    for name, spec in ESTIMATORS.items():
        clf = spec.estimator_class()(**spec.params(settings), seed=0)
        t0 = time.perf_counter()
        clf.fit(X, y, lengths)
        fit_s = time.perf_counter() - t0
        times = []
        for i in range(latency_repeats):
            t0 = time.perf_counter()
            clf.predict_proba(X[i : i + 1], lengths[i : i + 1])
            times.append(1e3 * (time.perf_counter() - t0))
        out[name] = {"fit_s": fit_s, "batch1_ms_p50": statistics.median(times)}
    return out


def run(device: str = "cpu", threads: int | None = None, quick: bool = False) -> dict[str, Any]:
    """All measurements as one JSON-able dict."""
    if threads:
        torch.set_num_threads(threads)
    dev = resolve_device(device)
    gflops = matmul_gflops(dev)
    # the training batch (121) and a larger one for the roofline measurement
    sweep = [bench_training(dev, steps=3 if quick else 15, batch_size=b) for b in (121, 1024)]
    for t in sweep:
        t["fraction_of_matmul_rate"] = t["achieved_gflops"] / gflops
    train = max(sweep, key=lambda t: t["fraction_of_matmul_rate"])
    train["sweep"] = [{k: t[k] for k in ("batch_size", "samples_per_s", "fraction_of_matmul_rate")} for t in sweep]
    result = {
        "benchmark": "recognition",
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "cpu_count": os.cpu_count(),
            "torch_threads": torch.get_num_threads(),
            "device": str(dev),
            "device_name": torch.cuda.get_device_name(dev) if dev.type == "cuda" else "cpu",
            "torch": torch.__version__,
        },
        "matmul_gflops": gflops,
        "cnn_parameters": count_parameters(MotionCNN(14, 10)),
        "cnn_forward_flops_per_sample": cnn_forward_flops(MotionCNN(14, 10)),
        "cnn_training": train,
        "cnn_inference": bench_inference(dev, repeats=50 if quick else 300),
        "fit_predict": bench_fit_predict(epochs=10 if quick else 20),
        "methods": bench_methods(per_class=5 if quick else 20, latency_repeats=5 if quick else 20),
    }
    if not quick:
        result["baselines"] = bench_baselines()
    return result


def figures(result: dict[str, Any]) -> list[Any]:
    """The ``make bench`` figures: training roofline share, inference vs the FLOP floor, MiniRocket vs CNN."""
    from benchmarks.common import Figure

    gflops, fwd = result["matmul_gflops"], result["cnn_forward_flops_per_sample"]
    train, inf, fp = result["cnn_training"], result["cnn_inference"], result["fit_predict"]
    floor1_ms = 1e3 * fwd / (gflops * 1e9)
    floor256 = gflops * 1e9 / fwd  # samples/s at the matmul rate
    sweep = ", ".join(f"batch {t['batch_size']}: {t['fraction_of_matmul_rate']:.2f}" for t in train["sweep"])
    met = train["fraction_of_matmul_rate"] >= 0.5
    return [
        Figure(
            name="cnn_training_roofline_share",
            what=f"CNN training step (Adam), batch {train['batch_size']}, {result['machine']['torch_threads']} threads",
            value=train["achieved_gflops"], unit="GFLOP/s",
            anchor="float32 1024² torch matmul, same threads", anchor_value=gflops,
            ratio=train["fraction_of_matmul_rate"], ratio_meaning="achieved / matmul GFLOP/s",
            target=">= 0.5", met=met,
            note=f"{sweep}" + ("" if met else "; Table V's convolutions are narrow (14-64 channels, "
                               "120 frames): oneDNN runs them memory-bound, far from matmul peak"),
        ),
        Figure(
            name="cnn_batch1_vs_flop_floor",
            what="CNN forward, batch 1 (network alone), p50", value=inf["batch1_network_ms_p50"], unit="ms",
            anchor="FLOP floor: forward FLOPs / matmul rate", anchor_value=floor1_ms,
            ratio=floor1_ms / inf["batch1_network_ms_p50"], ratio_meaning="floor time / measured time (1 = at the floor)",
            note="batch 1 is dominated by per-layer dispatch, not FLOPs",
        ),
        Figure(
            name="cnn_batch256_vs_flop_floor",
            what="CNN forward, batch 256", value=inf["batch256_samples_per_s"], unit="samples/s",
            anchor="FLOP floor: matmul rate / forward FLOPs", anchor_value=floor256,
            ratio=inf["batch256_samples_per_s"] / floor256, ratio_meaning="measured / floor throughput",
        ),
        Figure(
            name="minirocket_fit_vs_cnn",
            what=f"MiniRocket fit, {fp['n_sequences']} sequences × 120 × 14", value=fp["minirocket"]["fit_s"], unit="s",
            anchor=f"CNN fit, {fp['cnn_epochs']} epochs, same data", anchor_value=fp["cnn"]["fit_s"],
            ratio=fp["cnn"]["fit_s"] / fp["minirocket"]["fit_s"], ratio_meaning="CNN time / MiniRocket time",
        ),
        Figure(
            name="minirocket_predict_vs_cnn",
            what=f"MiniRocket predict_proba, {fp['n_sequences']} sequences", value=fp["minirocket"]["predict_s"], unit="s",
            anchor="CNN predict_proba, same data", anchor_value=fp["cnn"]["predict_s"],
            ratio=fp["cnn"]["predict_s"] / fp["minirocket"]["predict_s"], ratio_meaning="CNN time / MiniRocket time",
        ),
        *_method_figures(result["methods"]),
    ]


def _method_figures(methods: dict[str, Any]) -> list[Any]:
    """Per method: fit time and batch-1 latency, each against the paper's CNN in the same run."""
    from benchmarks.common import Figure

    cnn = methods["cnn"]
    out = []
    for name, m in methods.items():
        if name in ("cnn", "n_sequences"):
            continue
        out.append(Figure(
            name=f"method_{name}_fit_vs_cnn",
            what=f"{name} fit, default settings, {methods['n_sequences']} sequences × ≤120 × 14",
            value=m["fit_s"], unit="s", anchor="the paper's CNN fit, same data", anchor_value=cnn["fit_s"],
            ratio=cnn["fit_s"] / m["fit_s"], ratio_meaning="CNN time / this method's time",
        ))
        out.append(Figure(
            name=f"method_{name}_batch1_latency_vs_cnn",
            what=f"{name} predict_proba of one sequence, p50", value=m["batch1_ms_p50"], unit="ms",
            anchor="the paper's CNN, same call", anchor_value=cnn["batch1_ms_p50"],
            ratio=cnn["batch1_ms_p50"] / m["batch1_ms_p50"], ratio_meaning="CNN latency / this method's latency",
        ))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cpu", choices=options_of(Device))
    parser.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no baselines")
    parser.add_argument("--out", default=None, help=f"output JSON (default benchmarks/{BENCH_RESULTS_DIR}/...)")
    args = parser.parse_args(argv)
    result = run(args.device, args.threads, args.quick)
    device = result["machine"]["device"].split(":")[0]
    out = Path(args.out) if args.out else result_path(f"recognition-{device}")
    write_json_atomic(out, result)
    print(json.dumps(result, indent=2))
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
