"""Episodes per hour of the challenge grid, against earlier code, in one run.

Headline, serial against serial on an identical protocol: the challenge code of ``--same-rev``
(default c8dec17, the merge after which every change to the episode loop kept its results bit
for bit) and ours, both serial, on the corridor cells of the default grid (8 cells ×
``--seeds`` seeds, all five controllers; the open-plane cells changed since: people present at
t = 0 no longer wait for a clear spot), timed before and after ours (the faster counts), with
the check that both give the same outcomes and times. The parallel rows follow separately.

The historical baseline is the challenge code of ``--baseline-rev`` (default: the commit before the
CrowdNav protocol; extracted with ``git archive`` and run in a subprocess, serial, on its own
default grid: 16 scenarios × straight/DWA/RVO, 60 s episodes), timed before and after our rows;
the faster of the two is the reference of "vs previous" (on a machine whose speed drifts, this
understates our ratio rather than overstating it). The first of our rows is the
goal's quantity: the default grid (16 cells × ``--grid-seeds`` seeds, default 20, all five
controllers under the current protocol) on a process pool of 2 workers, from the pool's start
(no files written, as in the baseline).
The other rows run ``--seeds`` seeds per cell (default 2), serial and on 2 workers (where the
workers' start and the last long corridor scenario decide much of the parallel wall time):
all five controllers; DWA and RVO at the previous loop's sizes (16 × 3 candidates, people
within 4 m / 3 m, DWA's people static, RVO's 2 s horizon without the drive's ramp), to separate
what the current baselines' sizes (≥ 180 RVO candidates, 5 s horizon, 6 m, constant-velocity
prediction) cost from the engine; and all five with the crowd's ORCA heeding only its 10
nearest neighbours (``crowd_max_neighbors=10``, RVO2's maxNeighbors; the default heeds all
within 5 m, as UMANS). Then the outcome rates of the default grid and of the 10-nearest run,
and the share of a serial run's time spent inside the compiled kernels (each call from Python
timed, its dispatch included): the floor of any change that only removes the Python around them
(one compiled episode loop), as the FLOP floor of bench_socialways.py; the grid's ratio divided
by that share bounds what such a change can give.

    python benchmarks/bench_challenge.py [--grid-seeds N] [--seeds N] [--baseline-rev REV]
                                         [--same-rev REV]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from numba.core.registry import CPUDispatcher

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a checkout

from crowdkit.challenge import ChallengeGrid, make_controller, outcome_table, run_grid  # noqa: E402

OLD = """
import time
from crowdkit.challenge import ChallengeGrid, StraightToGoal, DynamicWindow, ReciprocalVelocityObstacle, run_grid
specs = ChallengeGrid().episodes()
ctrls = [StraightToGoal(), DynamicWindow(), ReciprocalVelocityObstacle()]
run_grid(specs[:1], ctrls[:1])  # compile the kernels
t = time.perf_counter()
tab = run_grid(specs, ctrls)
print(len(tab), time.perf_counter() - t)
"""


SAME = """
import sys, time
from crowdkit.challenge import ChallengeGrid, make_controller, run_grid
specs = ChallengeGrid(layouts=("s_corridor",), n_seeds=int(sys.argv[1])).episodes()
ctrls = [make_controller(c) for c in ("straight", "dwa", "rvo", "orca", "sf")]
run_grid(specs[:1], ctrls[:1])  # compile the kernels
t = time.perf_counter()
tab = run_grid(specs, ctrls)
wall = time.perf_counter() - t
tab[["episode", "outcome", "time_to_goal_s"]].to_csv(sys.stderr, index=False)
print(len(tab), wall)
"""


def _at(rev: str, code: str, *args: str) -> subprocess.CompletedProcess:
    """``code`` run by the crowdkit of ``rev`` (git archive) in a serial subprocess."""
    with tempfile.TemporaryDirectory() as d:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "crowdkit"], check=True,
                             capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", d], input=tar, check=True)
        env = {**os.environ, "PYTHONPATH": d, "OMP_NUM_THREADS": "1"}
        return subprocess.run([sys.executable, "-c", code, *args], cwd=d, env=env, check=True,
                              capture_output=True, text=True)


def baseline(rev: str) -> tuple[int, float]:
    """(episodes, wall seconds) of the previous serial loop at ``rev``."""
    out = _at(rev, OLD).stdout.split()
    return int(out[-2]), float(out[-1])


def same_protocol(rev: str, seeds: int) -> tuple[int, float, pd.DataFrame]:
    """(episodes, wall seconds, outcomes) of the corridor cells, serial, at ``rev``."""
    import io

    res = _at(rev, SAME, str(seeds))
    out = res.stdout.split()
    return int(out[-2]), float(out[-1]), pd.read_csv(io.StringIO(res.stderr))


@contextlib.contextmanager
def kernel_clock():
    """Time every compiled kernel of crowdkit called from Python: yields {name: [seconds, calls]}.
    Kernels called from other kernels are inside their caller's time. Every kernel must already
    be compiled for the types it will see (a kernel compiled now would see the timers)."""
    acc: dict[str, list] = collections.defaultdict(lambda: [0.0, 0])
    timed: dict[int, object] = {}
    saved = []

    def timer(d):
        slot = acc[f"{d.py_func.__module__}.{d.py_func.__name__}"]

        def call(*a, **k):
            t0 = time.perf_counter()
            try:
                return d(*a, **k)
            finally:
                slot[0] += time.perf_counter() - t0
                slot[1] += 1
        return call

    for name, mod in list(sys.modules.items()):
        if name.startswith("crowdkit") and mod is not None:
            for attr, d in list(vars(mod).items()):
                if isinstance(d, CPUDispatcher):
                    saved.append((mod, attr, d))
                    setattr(mod, attr, timed.setdefault(id(d), timer(d)))
    try:
        yield acc
    finally:
        for mod, attr, d in saved:
            setattr(mod, attr, d)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid-seeds", type=int, default=20, help="seeds per cell of the grid row")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per cell of the other rows")
    ap.add_argument("--baseline-rev", default="530b1e8")
    ap.add_argument("--same-rev", default="c8dec17")
    args = ap.parse_args()
    names = ["straight", "dwa", "rvo", "orca", "sf"]
    ctrls = [make_controller(c) for c in names]
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; "
          f"python {platform.python_version()}")
    grid = ChallengeGrid(n_seeds=args.grid_seeds).episodes()
    run_grid(grid[:1], ctrls[:1])  # compile the kernels
    # the headline: serial against serial, the same protocol
    corridor = ChallengeGrid(layouts=("s_corridor",), n_seeds=args.seeds).episodes()
    n_same, same_first, same_tab = same_protocol(args.same_rev, args.seeds)
    t0 = time.perf_counter()
    ours = run_grid(corridor, ctrls)
    wall_ours = time.perf_counter() - t0
    _, same_last, _ = same_protocol(args.same_rev, args.seeds)
    wall_same = min(same_first, same_last)
    identical = ours[["episode", "outcome", "time_to_goal_s"]].reset_index(drop=True).equals(
        same_tab.reset_index(drop=True))
    head = pd.DataFrame([
        {"run": f"{args.same_rev}, serial", "episodes": n_same, "wall_s": round(wall_same, 1),
         "episodes_per_h": round(n_same / wall_same * 3600)},
        {"run": "ours, serial", "episodes": len(ours), "wall_s": round(wall_ours, 1),
         "episodes_per_h": round(len(ours) / wall_ours * 3600)}])
    head["vs " + args.same_rev] = (head["episodes_per_h"] / head["episodes_per_h"].iloc[0]).round(2)
    print(f"headline, serial against serial: corridor cells × {args.seeds} seeds × 5 controllers "
          f"(the same protocol; outcomes and times identical: {identical})")
    print(head.to_string(index=False))
    print(f"{args.same_rev}: {same_first:.1f} s before ours, {same_last:.1f} s after (the faster "
          "counts)\n")
    n_old, wall_first = baseline(args.baseline_rev)
    rows = []
    specs = ChallengeGrid(n_seeds=args.seeds).episodes()
    small = [ctrls[0], make_controller("dwa", n_speed=3, n_angle=16, range_m=4.0, predict=False),
             make_controller("rvo", n_speed=3, n_angle=16, horizon_s=2.0, range_m=3.0,
                             collision_weight=0.2, follow_drive=False)]
    capped = ChallengeGrid(n_seeds=args.seeds, crowd_max_neighbors=10).episodes()
    runs = [("ours, default grid, all five", grid, ctrls, (2,))]
    runs += [(label, sp, cs, (1, 2)) for label, sp, cs in (
        ("ours, all five", specs, ctrls),
        ("ours, straight/dwa/rvo at the previous sizes", specs, small),
        ("ours, all five, crowd heeding its 10 nearest", capped, ctrls))]
    tables = {}
    for label, sp, cs, counts in runs:
        for workers in counts:
            t0 = time.perf_counter()
            tables[label, workers] = run_grid(sp, cs, workers=workers)
            wall = time.perf_counter() - t0
            n = len(tables[label, workers])
            rows.append({"run": label, "seeds": len(sp) // 16, "workers": workers, "episodes": n,
                         "wall_s": round(wall, 1), "episodes_per_h": round(n / wall * 3600)})
    _, wall_last = baseline(args.baseline_rev)
    wall_old = min(wall_first, wall_last)
    rows.insert(0, {"run": f"previous serial loop ({args.baseline_rev}, straight/dwa/rvo, 60 s)",
                    "seeds": 1, "workers": 1, "episodes": n_old, "wall_s": round(wall_old, 1),
                    "episodes_per_h": round(n_old / wall_old * 3600)})
    tab = pd.DataFrame(rows)
    tab["vs previous"] = (tab["episodes_per_h"] / tab["episodes_per_h"].iloc[0]).round(1)
    g = ChallengeGrid()
    print("against the previous serial loop (its own protocol), serial and parallel rows:")
    print(f"grid: 16 cells × seeds (12 × 8 m, Δt 0.1 s, 3 × ideal time, end on collision, "
          f"crowd {g.policy} (open) / {g.wall_policy} (walls, τ_O {g.obstacle_horizon_s} s), "
          f"crowd sees the robot)")
    print(tab.to_string(index=False))
    print(f"previous serial loop: {wall_first:.1f} s before our rows, {wall_last:.1f} s after "
          f"(the faster is the reference)")
    a, b = tables["ours, all five", 1], tables["ours, all five", 2]
    same = a.drop(columns="wall_time_s").equals(b.drop(columns="wall_time_s"))
    print(f"serial and parallel metrics identical: {same}")
    cols = ["n", "success", "success_lo", "success_hi", "collision", "obstacle_collision",
            "timeout", "time_to_goal_s"]
    for label in ("ours, default grid, all five", "ours, all five, crowd heeding its 10 nearest"):
        key = (label, 2 if label.startswith("ours, default") else 1)
        print(f"{label}:")
        print(outcome_table(tables[key])[cols].to_string(float_format="{:.2f}".format))
    with kernel_clock() as acc:  # after every row: all kernels compiled for every layout
        t0 = time.perf_counter()
        run_grid(specs, ctrls)
        wall = time.perf_counter() - t0
    share = sum(s for s, _ in acc.values()) / wall
    grid_ratio = tab["episodes_per_h"].iloc[1] / tab["episodes_per_h"].iloc[0]
    print(f"all five, {args.seeds} seeds, serial, kernels timed: {wall:.1f} s, of which "
          f"{share:.0%} inside {sum(n for _, n in acc.values()):,} kernel calls; removing all "
          f"Python around them would give the grid at most about {grid_ratio / share:.1f}x the "
          f"previous loop")
    for name, (s, n) in sorted(acc.items(), key=lambda kv: -kv[1][0])[:6]:
        print(f"  {name:55s} {s / wall:5.1%} {n:9,d} calls")


if __name__ == "__main__":
    main()
