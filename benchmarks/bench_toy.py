"""Training cost of each toy GAN variant (ms per iteration, one torch thread) and one evaluation.

    python benchmarks/bench_toy.py [iterations]

Baseline: Vanilla-GAN, measured in the same run. The last column extrapolates the
paper_figures toy budget (conf/experiment/paper_figures.yaml: 10,000 iterations x 1 seed) for
the variant.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import torch  # noqa: E402

from crowdkit.prediction.toy import (  # noqa: E402
    TOY_VARIANTS,
    evaluate_toy,
    generate_toy,
    train_toy,
    variant_config,
)

DEFAULT_ITERATIONS, DEFAULT_SEEDS = 10_000, 1


def main(iterations: int = 40) -> None:
    torch.set_num_threads(1)
    toy = generate_toy()
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, torch {torch.__version__}, 1 thread")
    print(f"{'variant':18s} {'ms/iter':>8s} {'x vanilla':>9s} {'paper budget (s)':>19s}")
    # warm-up: imports, allocator
    train_toy(variant_config("vanilla_gan"), toy, iterations=5, eval_every=5, seed=0)
    rows = {}
    for v in TOY_VARIANTS:
        cfg = variant_config(v)
        t0 = time.perf_counter()
        train_toy(cfg, toy, iterations=iterations, eval_every=iterations, seed=0)
        rows[v] = (time.perf_counter() - t0) / iterations * 1e3
    base = rows["vanilla_gan"]
    for v, ms in rows.items():
        print(f"{v:18s} {ms:8.1f} {ms / base:9.2f} "
              f"{ms * DEFAULT_ITERATIONS * DEFAULT_SEEDS / 1e3:19.0f}")
    total = sum(rows.values()) * DEFAULT_ITERATIONS * DEFAULT_SEEDS / 1e3
    print(f"paper_figures toy training, all variants: {total:.0f} s")
    run = train_toy(variant_config("infogan"), toy, iterations=1, eval_every=1, seed=0)
    t0 = time.perf_counter()
    for _ in range(10):
        evaluate_toy(run.model, toy, seed=0)
    print("one evaluation (6 conditions x 20 vs 20, 1-NN + EMD): "
          f"{(time.perf_counter() - t0) / 10 * 1e3:.1f} ms")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 40)
