"""Benchmark: social ties + polar histograms (crowdkit.ties) against a per-pair Python loop.

    python benchmarks/bench_ties.py [--loop-frames 40] [--no-workload]

1. The largest shipped HERMES run (by rows): vectorised compute_ties on all frames, then
   histogram_ties; a per-pair Python loop (the reference code's O(N^2) double loop per frame,
   written here) on a subset of frames from the middle of the run, because it is too slow for
   the whole run. Both are reported in directed ties classified per second; the loop's ties on
   its subset are checked to equal the vectorised ones.
2. The library part of the ``tie_patterns`` experiment: read + ties + histograms (70 % split)
   + entropies for ETH-Univ, Hotel, Zara01, Zara02 and every shipped HERMES uni-directional,
   bi-directional and bottleneck run; the goal is well under 2 minutes.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.ties import TieParams, compute_ties, histogram_ties, learn_histograms  # noqa: E402

DATA = ROOT / "datasets"
ETH_UCY = [("ETH-Univ", "eth/seq_eth/obsmat.txt"), ("Hotel", "eth/seq_hotel/obsmat.txt"),
           ("Zara01", "ucy/zara01/obsmat.txt"), ("Zara02", "ucy/zara02/obsmat.txt")]
HERMES_DIRS = ["corridor_unidirectional", "corridor_bidirectional", "bottleneck"]


def loop_ties(traj, params: TieParams, frames: set[int]) -> list[tuple]:
    """Per-pair Python loop (D4.3 window rules), frame by frame, pair by pair."""
    rate = 1.0 / traj.attrs["dt_s"]
    lag = params.lag_samples(rate)
    step = traj.attrs["fps"] * traj.attrs["dt_s"]
    rec, by_sample = {}, {}
    for f, a, x, y, vx, vy in zip(traj.frame, traj.agent_id, traj.x, traj.y, traj.vx, traj.vy):
        s = int(round(f / step))
        rec[(a, s)] = (x, y, vx, vy)
        by_sample.setdefault(s, []).append(a)
    eps_th = math.radians(params.eps_theta_deg)

    def heading(a, s):
        for k in range(lag + 1):
            v = rec.get((a, s - k))
            if v is None:
                return None
            if v[2] == v[2] and math.hypot(v[2], v[3]) > params.min_speed_mps:
                return math.atan2(v[3], v[2])
        return None

    out = []
    for s in sorted(by_sample):
        if int(round(s * step)) not in frames:
            continue
        ids = by_sample[s]
        for i in ids:
            ti = heading(i, s)
            if ti is None or any((i, s - k) not in rec for k in range(lag + 1)):
                continue
            for j in ids:
                if j == i or any((j, s - k) not in rec for k in range(lag + 1)):
                    continue
                tj = heading(j, s)
                if tj is None:
                    continue
                rh = [math.dist(rec[(i, s - k)][:2], rec[(j, s - k)][:2]) for k in range(lag + 1)]
                if max(rh) >= params.r_max_m:
                    continue
                dth = (ti - tj + math.pi) % (2 * math.pi) - math.pi
                strong = (max(rh) - min(rh) < params.eps_l_m) and abs(dth) < eps_th
                out.append((int(round(s * step)), int(i), int(j), strong))
    return out


def timed(fn, *a, **k):
    t0 = time.perf_counter()
    r = fn(*a, **k)
    return r, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--loop-frames", type=int, default=40, help="frames for the Python loop")
    ap.add_argument("--no-workload", action="store_true", help="skip the tie_patterns workload")
    args = ap.parse_args()

    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, python {platform.python_version()}, numpy {np.__version__}")
    runs = sorted((p for d in HERMES_DIRS for p in (DATA / "hermes" / d).glob("*.txt")),
                  key=lambda p: sum(1 for _ in open(p)))
    big = runs[-1]
    traj = read_trajectories(big, format="hermes_txt")
    params = TieParams()
    compute_ties(traj.iloc[:2000].copy())  # warm-up (imports, first allocations)
    ties, t_vec = timed(compute_ties, traj, params=params)
    hist, t_hist = timed(histogram_ties, ties)
    n_frames = traj.frame.nunique()
    print(f"\nlargest HERMES run: {big.relative_to(ROOT)} ({len(traj)} rows, {n_frames} frames, "
          f"{traj.agent_id.nunique()} agents, 16 Hz, W = {params.lag_samples(16.0) + 1} samples)")

    frames_all = np.unique(traj.frame)
    mid = frames_all[len(frames_all) // 2: len(frames_all) // 2 + args.loop_frames]
    loop, t_loop = timed(loop_ties, traj, params, set(int(f) for f in mid))
    vec_sub = ties[ties.frame.isin(mid)]
    same = sorted(loop) == sorted(zip(vec_sub.frame.astype(int), vec_sub.i.astype(int),
                                      vec_sub.j.astype(int), vec_sub.tie == "strong"))
    t_vec_sub = timed(compute_ties, traj, params=params, frames=mid)[1]

    rows = [
        ("vectorised compute_ties, all frames", n_frames, len(ties), t_vec),
        ("  + histogram_ties (20 x 36 bins)", n_frames, len(ties), t_hist),
        (f"vectorised compute_ties, {len(mid)} frames", len(mid), len(vec_sub), t_vec_sub),
        (f"per-pair Python loop, same {len(mid)} frames", len(mid), len(loop), t_loop),
    ]
    print(f"\n{'method':48s} {'frames':>7s} {'ties':>10s} {'time s':>9s} {'ties/s':>12s}")
    for name, nf, nt, t in rows:
        print(f"{name:48s} {nf:7d} {nt:10d} {t:9.3f} {nt / t:12.3g}")
    print(f"speed-up of the vectorised code on the subset: {t_loop / t_vec_sub:.0f}x "
          f"(per tie: {(t_loop / max(len(loop), 1)) / (t_vec / len(ties)):.0f}x vs the full run); "
          f"loop == vectorised on the subset: {same}")
    print(f"strong / absent ties: {hist.n_strong} / {hist.n_absent}")

    if args.no_workload:
        return
    print("\ntie_patterns workload (library part): read + ties + 70 % histograms + entropies")
    items = [(name, DATA / rel, "eth_obsmat") for name, rel in ETH_UCY]
    items += [(p.stem, p, "hermes_txt") for p in sorted(runs)]
    t0 = time.perf_counter()
    print(f"{'dataset':18s} {'rows':>7s} {'ties':>9s} {'strong':>7s} {'H_S':>6s} {'H_A':>6s} "
          f"{'s':>6s}")
    for name, path, fmt in items:
        t1 = time.perf_counter()
        tr = read_trajectories(path, format=fmt)
        ti = compute_ties(tr)
        h = learn_histograms(ti)
        print(f"{name:18s} {len(tr):7d} {len(ti):9d} {np.mean(ti.tie == 'strong'):7.2f} "
              f"{h.entropy('strong'):6.3f} {h.entropy('absent'):6.3f} "
              f"{time.perf_counter() - t1:6.2f}")
    print(f"total: {len(items)} recordings in {time.perf_counter() - t0:.1f} s (goal < 120 s)")


if __name__ == "__main__":
    main()
