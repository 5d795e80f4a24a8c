"""Benchmark: EMD (POT) and leave-one-out 1-NN accuracy for 1,000 vs 1,000 trajectories of 12 steps.

Baselines in the same run: scipy's Hungarian solver (linear_sum_assignment) on the same cost
matrix (the reference code's EMD), and a 1-NN computed from one broadcast (n, n, T) array.
Run: python benchmarks/bench_metrics.py
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

# run from a checkout without installing
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from crowdkit.metrics import emd, nn_two_sample_accuracy, pairwise_distances  # noqa: E402


def _best_of(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _naive_nn(real: np.ndarray, fake: np.ndarray) -> float:
    pooled = np.concatenate([real, fake])
    d = np.linalg.norm(pooled[:, None] - pooled[None], axis=-1).mean(-1)
    np.fill_diagonal(d, np.inf)
    nn = d.argmin(1)
    n = len(real)
    return float(((nn[:n] < n).sum() + (nn[n:] >= n).sum()) / len(pooled))


def main() -> None:
    rng = np.random.default_rng(0)
    n, t = 1000, 12
    real = rng.normal(size=(n, t, 2)).cumsum(axis=1) * 0.3
    fake = rng.normal(size=(n, t, 2)).cumsum(axis=1) * 0.3 + 0.05
    emd(real[:5], fake[:5])  # import POT outside the timing
    rows = []
    dt, cost = _best_of(lambda: pairwise_distances(real, fake))
    rows.append(("cost matrix (mean Euclidean), 1000x1000", dt, ""))
    dt, e = _best_of(lambda: emd(real, fake))
    rows.append(("emd (POT ot.emd2, incl. cost matrix)", dt, f"{e.value:.6f} m [{e.metric}]"))

    def lsa():
        r, c = linear_sum_assignment(pairwise_distances(real, fake))
        return cost[r, c].mean()

    dt, v = _best_of(lsa)
    rows.append(("baseline: scipy linear_sum_assignment", dt, f"{v:.6f} m"))
    dt, acc = _best_of(lambda: nn_two_sample_accuracy(real, fake))
    rows.append(("1-NN LOO accuracy (cdist per step)", dt, f"{acc.overall:.4f}"))
    dt, acc2 = _best_of(lambda: nn_two_sample_accuracy(real, fake, metric="flat_euclidean"))
    rows.append(("1-NN LOO accuracy, flat metric (cKDTree)", dt, f"{acc2.overall:.4f}"))
    dt, v = _best_of(lambda: _naive_nn(real, fake), repeat=1)
    rows.append(("baseline: 1-NN from one (2n, 2n, T) broadcast", dt, f"{v:.4f}"))

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"{os.cpu_count()} CPUs | python {platform.python_version()}")
    print(f"sets: {n} real vs {n} fake trajectories, T = {t} predicted points; best of 3 runs")
    print(f"{'what':<48} {'time (s)':>9}  result")
    for name, dt, res in rows:
        print(f"{name:<48} {dt:>9.3f}  {res}")


if __name__ == "__main__":
    main()
