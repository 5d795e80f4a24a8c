"""Benchmark: Social-Ways training throughput and inference latency, CPU (and CUDA when present).

- training: agent-windows per second through full iterations (D step(s) + G step) on the eth
  leave-one-out training set, for the D4.3 configuration and the reference-code configuration;
- inference: latency of 20 samples for one frame of 50 agents (one window, so attention runs over
  49 neighbours), against the constant-velocity K=20 baseline measured in the same run.
Run: python benchmarks/bench_socialways.py [--iterations N]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # runnable from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from crowdkit.prediction.baselines import constant_velocity_samples  # noqa: E402
from crowdkit.prediction.socialways import SocialWays, SocialWaysConfig  # noqa: E402
from crowdkit.prediction.train import _to_tensors, _train_step, batch_indices  # noqa: E402
from crowdkit.prediction.windows import build_benchmark, neighbour_index  # noqa: E402


def _sync(dev: torch.device) -> None:
    if dev.type == "cuda":
        torch.cuda.synchronize()


def bench_training(cfg: SocialWaysConfig, ws, dev: torch.device, iterations: int) -> float:
    torch.manual_seed(0)
    model = SocialWays(cfg).to(dev)
    opt_g = torch.optim.Adam(model.generator.parameters(), lr=cfg.lr_g, betas=cfg.betas)
    opt_d = torch.optim.Adam(model.discriminator.parameters(), lr=cfg.lr_d, betas=cfg.betas)
    gen = torch.Generator().manual_seed(0)
    batches = batch_indices(ws, batch_size=cfg.batch_size, rng=np.random.default_rng(0))
    tensors = [_to_tensors(ws, b, dev) for b in batches[: iterations + 2]]
    for obs, fut, nbr in tensors[:2]:  # warm-up
        _train_step(model, opt_g, opt_d, obs, fut, nbr, gen)
    _sync(dev)
    t0 = time.perf_counter()
    n = 0
    for obs, fut, nbr in tensors[2:]:
        _train_step(model, opt_g, opt_d, obs, fut, nbr, gen)
        n += obs.shape[0]
    _sync(dev)
    return n / (time.perf_counter() - t0)


def bench_inference(cfg: SocialWaysConfig, obs: np.ndarray, dev: torch.device, repeat: int = 20) -> float:
    torch.manual_seed(0)
    model = SocialWays(cfg).to(dev).eval()
    o = torch.as_tensor(obs, dtype=torch.float32, device=dev)
    nbr = torch.as_tensor(neighbour_index(np.zeros(len(obs), np.int64)), device=dev)
    gen = torch.Generator().manual_seed(0)
    times = []
    with torch.no_grad():
        for r in range(repeat + 3):
            _sync(dev)
            t0 = time.perf_counter()
            model.sample(o, nbr, k=20, generator=gen)
            _sync(dev)
            if r >= 3:
                times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--iterations", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1, help="torch CPU threads (1 avoids oversubscription on shared machines)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    bench = build_benchmark("eth", data_dir=ROOT / "datasets" / "eth_ucy_sgan")
    # One frame with 50 agents: the largest univ test window, cut to 50 (positions are real).
    univ = build_benchmark("univ", data_dir=ROOT / "datasets" / "eth_ucy_sgan").test
    g, counts = np.unique(univ.group, return_counts=True)
    frame_obs = univ.obs[univ.group == g[counts.argmax()]][:50]
    devices = [torch.device("cpu")] + ([torch.device("cuda")] if torch.cuda.is_available() else [])
    configs = {"D4.3 (128, attention)": SocialWaysConfig(), "reference code (64, no attention)": SocialWaysConfig.reference()}

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | {os.cpu_count()} CPUs | "
          f"torch {torch.__version__} ({torch.get_num_threads()} threads)"
          + (f" | GPU {torch.cuda.get_device_name(0)}" if torch.cuda.is_available() else " | no CUDA"))
    print(f"training set: eth leave-one-out train, {len(bench.train)} agent-windows; {args.iterations} timed iterations")
    print(f"{'device':<6} {'configuration':<36} {'train (samples/s)':>18} {'20 samples, 50 agents (ms)':>27}")
    for dev in devices:
        for name, cfg in configs.items():
            sps = bench_training(cfg, bench.train, dev, args.iterations)
            lat = bench_inference(cfg, frame_obs, dev)
            print(f"{dev.type:<6} {name:<36} {sps:>18.0f} {1e3 * lat:>27.2f}")
    t = []
    for _ in range(20):
        t0 = time.perf_counter()
        constant_velocity_samples(frame_obs, k=20, seed=0)
        t.append(time.perf_counter() - t0)
    print(f"{'cpu':<6} {'baseline: constant velocity K=20':<36} {'-':>18} {1e3 * float(np.median(t)):>27.2f}")


if __name__ == "__main__":
    main()
