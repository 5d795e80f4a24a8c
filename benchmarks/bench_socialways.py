"""Benchmark: Social-Ways training throughput (new engine vs the previous loop)
and inference latency.

- training: agent-windows per second through full iterations (D step(s) + G step) on the eth
  leave-one-out training set, at the D4.3 and the reference-code sizes, each with the D4.3
  pure-GAN objective and with the default recipe (variety loss, K = 8, heading frame). "engine"
  is ``crowdkit.prediction.train.train_step`` with ``make_optimizers``; "previous loop" is the
  loop of revision ``LEGACY_REV`` (its model code read from git); both run the same batches in
  the same process, in alternating chunks of 5 iterations. The row "batch 256" runs the recipe
  with 256-agent batches in both (a hyper-parameter, not an engine speed-up).
- FLOP floor: matmul and LSTM FLOPs per training sample of each engine (torch's FlopCounterMode,
  the LSTM sequence kernel counted as 2 T N (in + H) 4H forward and twice that backward), and
  the samples/s they would allow at the fp32 GEMM rate of one thread measured in the same run
  (416 x 128 x 512, the K = 8 rollout's shape): a bound no engine doing these FLOPs passes.
- inference: latency of 20 samples for one frame of 50 agents (one window, attention over 49
  neighbours), against the constant-velocity K=20 baseline measured in the same run.
What the engine does differently: docs/prediction.md, section The model.
Run: python benchmarks/bench_socialways.py [--iterations N] [--threads T]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # runnable from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from crowdkit.prediction.baselines import constant_velocity_samples  # noqa: E402
from crowdkit.prediction.socialways import SocialWays, SocialWaysConfig  # noqa: E402
from crowdkit.prediction.train import FrameTensors, make_optimizers, train_step  # noqa: E402
from crowdkit.prediction.windows import (  # noqa: E402
    batch_indices,
    build_benchmark,
    neighbour_index,
)

LEGACY_REV = "530b1e8"  # the last revision with the previous training loop


def _legacy_module():
    """The previous revision's socialways module (from git), or None outside a git checkout."""
    try:
        src = subprocess.run(["git", "show", f"{LEGACY_REV}:crowdkit/prediction/socialways.py"],
                             cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    mod = types.ModuleType("legacy_socialways")
    sys.modules[mod.__name__] = mod  # dataclasses look their module up
    # exec of our own history
    exec(compile(src, f"{LEGACY_REV}:socialways.py", "exec"), mod.__dict__)  # noqa: S102
    return mod


def _legacy_step(mod, model, opt_g, opt_d, obs, fut, nbr, gen) -> None:
    """The previous loop (``_train_step`` of LEGACY_REV), without unrolling."""
    cfg = model.cfg
    with torch.no_grad():
        fake0, c0 = model.sample(obs, nbr, k=1, generator=gen, return_codes=True)
    opt_d.zero_grad(set_to_none=True)
    ld = mod.discriminator_loss(model, obs, fut, fake0[0], c0[0], generator=gen)
    ld["loss_d"].backward()
    opt_d.step()
    {key: v.detach().item() for key, v in ld.items()}
    opt_g.zero_grad(set_to_none=True)
    samples, codes = model.sample(obs, nbr, k=max(cfg.variety_k, 1), generator=gen,
                                  return_codes=True)
    lg = mod.generator_loss(model, obs, fut, samples[0], codes[0], generator=gen,
                            samples=samples if cfg.variety_k else None)
    lg["loss_g"].backward()
    opt_g.step()
    {key: v.detach().item() for key, v in lg.items()}


def _sync(dev: torch.device) -> None:
    if dev.type == "cuda":
        torch.cuda.synchronize()


def _lstm_flops(x, w_ih, w_hh, *args, out_shape=None, **kwargs) -> int:
    """One LSTM sequence kernel call (mkldnn_rnn_layer): 2 T N (in + H) 4H
    (x (T, N, in) or (N, T, in))."""
    return 2 * x[0] * x[1] * (w_ih[1] + w_hh[1]) * w_ih[0]


def _lstm_backward_flops(x, w_ih, w_hh, *args, out_shape=None, **kwargs) -> int:
    """Its backward: input and weight gradients, twice the forward."""
    return 2 * _lstm_flops(x, w_ih, w_hh)


_LSTM_FLOPS = {torch.ops.aten.mkldnn_rnn_layer: _lstm_flops,
               torch.ops.aten.mkldnn_rnn_layer_backward: _lstm_backward_flops}


def gemm_rate(dev: torch.device) -> float:
    """fp32 GEMM FLOP/s of this thread at the K = 8 rollout's shape (416 x
    128 @ 128 x 512), best of 5."""
    a, b, c = (torch.randn(*s, device=dev) for s in ((416, 128), (128, 512), (416, 512)))
    best = math.inf
    for _ in range(5):
        _sync(dev)
        t0 = time.perf_counter()
        for _ in range(50):
            torch.addmm(c, a, b)
        _sync(dev)
        best = min(best, (time.perf_counter() - t0) / 50)
    return 2 * 416 * 128 * 512 / best


def _runner(cfg: SocialWaysConfig, ws, dev: torch.device, legacy=None):
    """step(idx) -> agents: one training iteration of the engine (``legacy=None``: ``train_step``
    with ``make_optimizers``, as ``train`` and the toy run it) or of the previous loop."""
    torch.manual_seed(0)
    if legacy is None:
        model = SocialWays(cfg).to(dev)
        opt_g, opt_d = make_optimizers(model)
    else:
        lcfg = legacy.SocialWaysConfig(**{k: v for k, v in cfg.to_dict().items()
                                          if k in legacy.SocialWaysConfig.__dataclass_fields__})
        model = legacy.SocialWays(lcfg).to(dev)
        opt_g = torch.optim.Adam(model.generator.parameters(), lr=cfg.lr_g, betas=cfg.betas)
        opt_d = torch.optim.Adam(model.discriminator.parameters(), lr=cfg.lr_d, betas=cfg.betas)
    gen = torch.Generator().manual_seed(0)
    frames = FrameTensors(ws, dev)

    def step(idx):
        if legacy is None:
            obs, fut, nbr, _ = frames.batch(idx)
            train_step(model, opt_g, opt_d, obs, fut, nbr, gen)
        else:  # the previous per-batch conversion from numpy
            g = ws.group[idx]
            local = np.concatenate([[0], np.cumsum(g[1:] != g[:-1])])
            nbr = torch.as_tensor(neighbour_index(local), device=dev)
            obs = torch.as_tensor(ws.obs[idx], dtype=torch.float32, device=dev)
            fut = torch.as_tensor(ws.fut[idx], dtype=torch.float32, device=dev)
            _legacy_step(legacy, model, opt_g, opt_d, obs, fut, nbr, gen)
        return len(idx)

    return step


def bench_training(cfg: SocialWaysConfig, ws, dev: torch.device, iterations: int, legacy=None,
                   chunk: int = 5) -> tuple[float, float]:
    """Training samples/s of the engine and of the previous loop (nan without ``legacy``), run in
    alternating chunks of ``chunk`` iterations on the same batches, so that a change of load on
    a shared machine hits both."""
    steps = [_runner(cfg, ws, dev)] + (
        [_runner(cfg, ws, dev, legacy)] if legacy is not None else [])
    batches = batch_indices(ws, batch_size=cfg.batch_size,
                            rng=np.random.default_rng(0))[: iterations + 2]
    for step in steps:  # warm-up
        for idx in batches[:2]:
            step(idx)
    seconds, agents = [0.0] * len(steps), [0] * len(steps)
    for c, start in enumerate(range(2, len(batches), chunk)):
        for r in (range(len(steps)) if c % 2 == 0 else reversed(range(len(steps)))):
            _sync(dev)
            t0 = time.perf_counter()
            agents[r] += sum(steps[r](idx) for idx in batches[start: start + chunk])
            _sync(dev)
            seconds[r] += time.perf_counter() - t0
    rates = [a / t for a, t in zip(agents, seconds)]
    return rates[0], (rates[1] if len(rates) > 1 else float("nan"))


def flops_per_sample(cfg: SocialWaysConfig, ws, legacy=None, iterations: int = 5) -> float:
    """Matmul + LSTM FLOPs per training sample on the CPU (torch's counter with ``_LSTM_FLOPS``)."""
    step = _runner(cfg, ws, torch.device("cpu"), legacy)
    batches = batch_indices(ws, batch_size=cfg.batch_size,
                            rng=np.random.default_rng(0))[:iterations]
    with FlopCounterMode(display=False, custom_mapping=_LSTM_FLOPS) as counter:
        n = sum(step(idx) for idx in batches)
    return counter.get_total_flops() / n


def bench_inference(cfg: SocialWaysConfig, obs: np.ndarray, dev: torch.device,
                    repeat: int = 20) -> float:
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
    ap.add_argument("--threads", type=int, default=1,
                    help="torch CPU threads (1 avoids oversubscription on shared machines)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    bench = build_benchmark("eth", data_dir=ROOT / "datasets" / "eth_ucy_sgan")
    # One frame with 50 agents: the largest univ test window, cut to 50 (positions are real).
    univ = build_benchmark("univ", data_dir=ROOT / "datasets" / "eth_ucy_sgan").test
    g, counts = np.unique(univ.group, return_counts=True)
    frame_obs = univ.obs[univ.group == g[counts.argmax()]][:50]
    devices = [torch.device("cpu")] + ([torch.device("cuda")] if torch.cuda.is_available() else [])
    recipe = dict(variety_k=8, frame="heading", residual=True)
    configs = {
        "D4.3 (128, attention), pure GAN": SocialWaysConfig(),
        "D4.3 (128, attention), recipe K=8": SocialWaysConfig(**recipe),
        "reference (64, no attention), GAN": SocialWaysConfig.reference(unroll_steps=0),
        "D4.3 recipe K=8, batch 256 (*)": SocialWaysConfig(**recipe, batch_size=256),
    }
    legacy = _legacy_module()

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"{os.cpu_count()} CPUs | torch {torch.__version__} ({torch.get_num_threads()} threads) "
          f"| load average {os.getloadavg()[0]:.1f}"
          + (f" | GPU {torch.cuda.get_device_name(0)}" if torch.cuda.is_available()
             else " | no CUDA"))
    print(f"training set: eth leave-one-out train, {len(bench.train)} agent-windows; "
          f"{args.iterations} timed iterations; previous loop = revision {LEGACY_REV}"
          + ("" if legacy else " (unavailable: no git)"))
    print(f"{'device':<6} {'configuration':<36} {'engine (samples/s)':>19} "
          f"{'previous (samples/s)':>21} {'ratio':>6} {'20 samples, 50 agents (ms)':>27}")
    measured = {}  # previous loop's samples/s on the CPU, for the FLOP floor table
    for dev in devices:
        for name, cfg in configs.items():
            new, old = bench_training(cfg, bench.train, dev, args.iterations, legacy)
            if dev.type == "cpu":
                measured[name] = old
            lat = bench_inference(cfg, frame_obs, dev)
            print(f"{dev.type:<6} {name:<36} {new:>19.0f} {old:>21.0f} {new / old:>6.2f} "
                  f"{1e3 * lat:>27.2f}")
    t = []
    for _ in range(20):
        t0 = time.perf_counter()
        constant_velocity_samples(frame_obs, k=20, seed=0)
        t.append(time.perf_counter() - t0)
    print(f"{'cpu':<6} {'baseline: constant velocity K=20':<36} {'-':>19} {'-':>21} {'-':>6} "
          f"{1e3 * float(np.median(t)):>27.2f}")
    print("(*) a larger batch is a training hyper-parameter (the reference code's 256), not an "
          "engine speed-up")
    if legacy is None:
        return
    cpu = torch.device("cpu")
    rate = gemm_rate(cpu)
    print(f"FLOP floor, cpu: fp32 GEMM 416x128x512 at {rate / 1e9:.0f} GFLOP/s on this thread; "
          "matmul + LSTM FLOPs per training sample (FlopCounterMode); 'bound' = samples/s at that "
          "GEMM rate with zero overhead")
    print(f"{'configuration':<36} {'engine (MFLOP)':>15} {'previous (MFLOP)':>17} "
          f"{'engine bound (samples/s)':>25} {'5 x previous (samples/s)':>25}")
    for name, cfg in configs.items():
        f_new, f_old = (flops_per_sample(cfg, bench.train),
                        flops_per_sample(cfg, bench.train, legacy))
        print(f"{name:<36} {f_new / 1e6:>15.0f} {f_old / 1e6:>17.0f} {rate / f_new:>25.0f} "
              f"{5 * measured[name]:>25.0f}")


if __name__ == "__main__":
    main()
