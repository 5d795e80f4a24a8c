"""Benchmark: CLEAR-MOT counts of crowdkit.perception.mot.count_mot against motmetrics 1.4.0.

    python benchmarks/bench_mot.py [--robots 6]

The perception stage's chain (``perceive_robot``, conf/perception's realism, legs) for the
first ``--robots`` test robots of HERMES bo-360-090-090 (not timed). Then per robot and
ground-truth setting (visible, in_range), interleaved (the order alternates by robot), each
timed once:

- overall: ``mot_counts(mot_accumulator(...))`` (the baseline) against ``count_mot(...)``;
- overall + density bins (the work of ``mot_by_density``): one motmetrics accumulator for the
  robot and one per density bin, against one ``count_mot(..., frame_groups=bins)``.

Both must give identical dicts (every count and ``sum_distance_m``, compared with ==). The first
call of count_mot (numba compile, or loading its cache) is timed apart.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a checkout without installing

from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.perception.chain import (  # noqa: E402
    PerceptionParams,
    mot_sequences,
    perceive_robot,
    perception_schedule,
)
from crowdkit.perception.evaluation import COUNTINGS, mot_accumulator, mot_counts  # noqa: E402
from crowdkit.perception.mot import count_mot  # noqa: E402

RECORDING = ROOT / "datasets" / "hermes" / "corridor_bidirectional" / "bo-360-090-090.txt"
STAGE = yaml.safe_load((ROOT / "conf" / "perception" / "default.yaml").read_text())
MATCH_M = STAGE["match_m"]


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _motmetrics(seqs_of, bins, with_bins: bool):
    """mot_counts of the robot's accumulator, and (with_bins) of one per density bin."""
    overall = mot_counts(mot_accumulator(*seqs_of(None), match_m=MATCH_M))
    if not with_bins:
        return overall
    return overall, {int(k): mot_counts(mot_accumulator(*seqs_of(bins == k), match_m=MATCH_M))
                     for k in np.unique(bins)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=6)
    args = ap.parse_args()
    traj = read_trajectories(RECORDING, format="hermes_txt")
    schedule = perception_schedule(traj, robots="test", test_fraction=0.3)
    params = PerceptionParams(range_noise_m=STAGE["range_noise_m"], dropout=STAGE["dropout"])
    runs = [perceive_robot(traj, robot_id=rid, frames=fr, sensor={"body": "legs"},
                           params=params, seed=0) for rid, fr in schedule[:args.robots]]
    first, _ = _timed(lambda: count_mot([np.array([1])], [np.zeros((1, 2))], [np.array([1])],
                                        [np.zeros((1, 2))], match_m=MATCH_M))
    rows = {"overall": False, "overall + density bins": True}
    tot = {name: {"motmetrics": 0.0, "count_mot": 0.0, "frames": 0, "identical": True}
           for name in rows}
    for k, run in enumerate(runs):
        bins = np.digitize(run.frames["density"].to_numpy(), STAGE["density_edges_per_m2"]) - 1
        for counting in COUNTINGS:
            def seqs_of(mask, run=run, counting=counting):
                return mot_sequences(run, counting=counting, match_m=MATCH_M, frames_mask=mask)
            seqs = seqs_of(None)
            for name, with_bins in rows.items():
                groups = bins if with_bins else None
                calls = {"motmetrics": lambda s=seqs_of, b=bins, w=with_bins: _motmetrics(s, b, w),
                         "count_mot": lambda s=seqs, g=groups: count_mot(*s, match_m=MATCH_M,
                                                                         frame_groups=g)}
                out = {}
                for who in sorted(calls, reverse=k % 2 == 1):      # alternate the order
                    dt, out[who] = _timed(calls[who])
                    tot[name][who] += dt
                tot[name]["frames"] += len(run.frames)
                tot[name]["identical"] &= out["motmetrics"] == out["count_mot"]
    n_all = sum(len(fr) for _, fr in schedule)
    import motmetrics
    import numba
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; python "
          f"{platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
          f"motmetrics {motmetrics.__version__}")
    print(f"data: {RECORDING.name}, {len(runs)} test robots x {len(COUNTINGS)} countings "
          f"({', '.join(COUNTINGS)}); count_mot's first call (compile or cache load) {first:.2f} s")
    print()
    print("| case | frames scored | motmetrics ms/frame | count_mot ms/frame | ratio | identical |")
    print("|---|---|---|---|---|---|")
    for name, t in tot.items():
        print(f"| {name} | {t['frames']} | {1e3 * t['motmetrics'] / t['frames']:.3f} | "
              f"{1e3 * t['count_mot'] / t['frames']:.4f} | {t['motmetrics'] / t['count_mot']:.0f}x "
              f"| {'yes' if t['identical'] else 'NO'} |")
    t = tot["overall + density bins"]
    print()
    print(f"all {len(schedule)} test robots ({n_all} robot-frames), overall + density bins, per "
          f"ground-truth setting: motmetrics ~{t['motmetrics'] / t['frames'] * n_all:.0f} s, "
          f"count_mot ~{t['count_mot'] / t['frames'] * n_all:.1f} s (extrapolated from the rows "
          "above)")
    if not all(t["identical"] for t in tot.values()):
        sys.exit("count_mot differs from motmetrics")


if __name__ == "__main__":
    main()
