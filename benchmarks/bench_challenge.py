"""Episodes per hour of the default challenge grid (16 scenarios × 3 controllers), serial and
with a process pool of 2 workers, in one run; then the controllers' profiles over that grid.

    python benchmarks/bench_challenge.py [--scenarios N]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from crowdkit.challenge import (  # noqa: E402
    ChallengeGrid, DynamicWindow, ReciprocalVelocityObstacle,
    StraightToGoal, profile_table, run_grid)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenarios", type=int, default=None, help="first N scenarios of the grid")
    args = ap.parse_args()
    specs = ChallengeGrid().episodes()[: args.scenarios]
    ctrls = [StraightToGoal(), DynamicWindow(), ReciprocalVelocityObstacle()]
    n = len(specs) * len(ctrls)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs; python {platform.python_version()}")
    print(f"grid: {len(specs)} scenarios × {len(ctrls)} controllers = {n} episodes "
          f"(12 × 8 m, Δt 0.1 s, ≤ 60 s, crowd policy SocialForces, crowd reacts)")
    rows, tables = [], {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            tables[workers] = run_grid(specs, ctrls, workers=workers, out_dir=d)
            wall = time.perf_counter() - t0
        rows.append({"run": "serial (baseline)" if workers == 1 else "process pool",
                     "workers": workers, "episodes": n, "wall_s": round(wall, 1),
                     "episodes_per_h": round(n / wall * 3600), "speed-up": None})
    rows[1]["speed-up"] = round(rows[0]["wall_s"] / rows[1]["wall_s"], 2)
    print(pd.DataFrame(rows).to_string(index=False))
    same = tables[1].drop(columns="wall_time_s").equals(tables[2].drop(columns="wall_time_s"))
    print(f"serial and parallel metrics identical: {same}")
    t = tables[1]
    prof = profile_table(t).xs("mean", axis=1, level=1).T
    print("\nprofiles (mean over episodes; ratios and times over successes only):")
    with pd.option_context("display.float_format", "{:.3g}".format, "display.width", 120):
        print(prof)
        print("\nsuccess by layout:")
        print(t.pivot_table(index="layout", columns="controller", values="success"))


if __name__ == "__main__":
    main()
