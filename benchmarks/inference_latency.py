"""TSS decision latency: encoding S_v, S_m, S_p and scoring all K candidates, per decision.

One decision is a batch of one: the visual, mesh and proprio encoders, the fusion, and the
scorer over the whole library (with the fall and gain heads of ``experiment=closed_loop``).
Measured side by side in one run at the default image size (3 x 72 x 128 RGB + depth) and at
the paper's 4 x 360 x 640, with one torch thread and with all of them; plus training
throughput (forward, backward and an Adam step on batches of ``data.batch_size``).
Writes benchmarks/results/inference_latency.json; ``p95_ms_default`` / ``p95_ms_paper`` are the
whole decision's p95 with the better of the two thread counts (named beside them); targets:
p95 <= 10 ms (default size) and <= 60 ms (paper size).

    python benchmarks/inference_latency.py [--repeats 200] [--warmup 20] [--train-steps 20]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch
from command_line import rerun_command
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import cart.config.store  # noqa: F401
from cart.modules.build import build_model
from cart.tss import build_library

ROOT = Path(__file__).resolve().parents[1]
TARGET_MS = {"default": 10.0, "paper": 60.0}
SIZES = {"default": (72, 128), "paper": (360, 640)}


def model_for(height: int, width: int, device: torch.device):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["experiment=closed_loop", f"task.image_height={height}",
                                          f"task.image_width={width}"])
    library = build_library(OmegaConf.to_object(cfg.tss))
    return cfg, build_model(cfg, library).to(device)


def observation(cfg, batch: int, gen: torch.Generator, device: torch.device) -> dict[str, torch.Tensor]:
    """A batch shaped exactly as the DataModule and the live policy give it (values random)."""
    h, w = int(cfg.task.image_height), int(cfg.task.image_width)
    proprio_width = int(cfg.model.proprio.in_dim)
    out = {"rgbd": torch.rand(batch, 4, h, w, generator=gen),
           "height_scan": torch.randn(batch, int(cfg.model.mesh.in_dim), generator=gen) * 0.05 - 0.5,
           "proprio": torch.randn(batch, int(cfg.task.proprio_window), proprio_width, generator=gen)}
    return {k: v.to(device) for k, v in out.items()}


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize()


def stage_times(model, batch: dict[str, torch.Tensor], repeats: int, warmup: int, device: torch.device) -> dict:
    """p50 / p95 (ms) of each stage of one decision and of the whole decision."""
    stages = {
        "visual": lambda: model.visual.embed(batch),
        "mesh": lambda: model.mesh.embed(batch),
        "proprio": lambda: model.proprio.embed(batch),
        "decision": lambda: model.decide(model.context(batch)),
    }
    context = model.context(batch)
    stages["score_all_k"] = lambda: model.predict(context)
    out = {}
    with torch.no_grad():
        for name, fn in stages.items():
            for _ in range(warmup):
                fn()
            times = []
            for _ in range(repeats):
                _sync(device)
                t0 = time.perf_counter()
                fn()
                _sync(device)
                times.append((time.perf_counter() - t0) * 1000.0)
            out[name] = {"p50_ms": float(np.percentile(times, 50)), "p95_ms": float(np.percentile(times, 95))}
    return out


def train_throughput(cfg, model, steps: int, gen: torch.Generator, device: torch.device) -> float:
    """Samples per second through forward, loss, backward and an optimizer step."""
    batch_size, k = int(cfg.data.batch_size), int(model.sequences.shape[0])
    batch = observation(cfg, batch_size, gen, device)
    batch.update(costs=torch.rand(batch_size, k, generator=gen).to(device),
                 fell=(torch.rand(batch_size, k, generator=gen) < 0.02).to(device))
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    model.train()
    for i in range(steps + 2):  # two warm-up steps
        if i == 2:
            _sync(device)
            t0 = time.perf_counter()
        optimizer.zero_grad()
        loss = model._loss(model.predict(model.context(batch)), batch)
        loss.backward()
        optimizer.step()
    _sync(device)
    model.eval()
    return steps * batch_size / (time.perf_counter() - t0)


def main(argv: list[str]) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--train-steps", type=int, default=20)
    args = parser.parse_args(argv)
    if args.repeats < 20 or args.warmup < 0 or args.train_steps < 1:
        parser.error("--repeats must be >= 20 (a p95 needs them), --warmup >= 0, --train-steps >= 1")
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    all_threads = torch.get_num_threads()
    gen = torch.Generator().manual_seed(0)
    result: dict = {"command": rerun_command(__file__, argv),
                    "device": str(device), "cpu": platform.processor() or platform.machine(),
                    "cores": os.cpu_count(), "torch": torch.__version__, "threads_all": all_threads,
                    "latency": {}}
    for size, (h, w) in SIZES.items():
        cfg, model = model_for(h, w, device)
        model.eval()
        batch = observation(cfg, 1, gen, device)
        result["library_size"] = int(model.sequences.shape[0])
        for threads in sorted({1, all_threads}):
            torch.set_num_threads(threads)
            result["latency"][f"{size}/threads_{threads}"] = stage_times(model, batch, args.repeats, args.warmup,
                                                                         device)
        torch.set_num_threads(all_threads)
        # the headline: the thread count a deployment would pick (on a loaded 2-core machine one
        # thread can beat two); both are in "latency"
        p95 = {n: result["latency"][f"{size}/threads_{n}"]["decision"]["p95_ms"] for n in sorted({1, all_threads})}
        best = min(p95, key=p95.get)
        result[f"p95_ms_{size}"] = p95[best]
        result[f"threads_for_p95_{size}"] = best
        result[f"target_met_{size}"] = result[f"p95_ms_{size}"] <= TARGET_MS[size]
        if size == "default":
            result["train_samples_per_s"] = train_throughput(cfg, model, args.train_steps, gen, device)
    result["targets_ms"] = TARGET_MS
    (ROOT / "benchmarks" / "results" / "inference_latency.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    out = main(sys.argv[1:])
    print(json.dumps({k: out[k] for k in ("p95_ms_default", "p95_ms_paper", "train_samples_per_s",
                                          "target_met_default", "target_met_paper")}))
