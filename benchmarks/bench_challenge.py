"""Episodes per hour of the challenge grid, against earlier code, in one run.

    python benchmarks/bench_challenge.py [--grid-seeds N] [--seeds N] [--baseline-rev REV]
                                         [--same-rev REV] [--docs]

Tables (each revision's code extracted with ``git archive`` and run in a subprocess; baselines
timed before and after ours, the faster counts):
- headline: serial against serial on an identical protocol, the code of ``--same-rev`` and ours
  on the corridor cells of the default grid (8 cells × ``--seeds`` seeds, the five classical
  controllers), with the count of episodes whose outcome or time differ between the two;
- serial rows: the challenge code of ``--baseline-rev`` on its own default grid, the reference
  of "vs previous"; ours at ``--seeds`` seeds per cell (default 2): all five; DWA and RVO at the
  previous loop's sizes; all five with the crowd's ORCA heeding its 10 nearest neighbours
  (``crowd_max_neighbors=10``);
- parallel rows: the same runs on a pool of 2 workers against the same run serial, and the
  default grid (16 cells × ``--grid-seeds`` seeds, default 20, the controllers of
  conf/challenge/default.yaml; no files written);
- the outcome rates of the default grid and of the 10-nearest run, and the share of a serial
  run's time inside the compiled kernels (each call timed from Python).
``--docs`` writes these tables into docs/challenge.md between its ``<!-- bench_challenge: begin
-->`` and ``<!-- bench_challenge: end -->`` lines. Why the default revisions: docs/challenge.md.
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
"""  # noqa: E501 (the old revision's script)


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


DOCS = ROOT / "docs" / "challenge.md"


def write_docs(path: Path, command: str, blocks: list[tuple[str, pd.DataFrame | None]]) -> None:
    """Replace the bench_challenge section of ``path`` by ``blocks`` (caption, table)."""
    from pipelines.compare import to_markdown
    from pipelines.docsection import replace_section

    body = [f"Written by `{command}`:", ""]
    for caption, frame in blocks:
        if frame is not None and isinstance(frame.index, pd.RangeIndex):
            frame = frame.set_index(frame.columns[0])  # the rows printed without their index
        body += [caption, ""] + ([to_markdown(frame, digits=4)] if frame is not None else [])
    replace_section(path, "bench_challenge", "\n".join(body))


def default_controllers() -> list[str]:
    """The controllers of conf/challenge/default.yaml (the default grid's rows)."""
    from omegaconf import OmegaConf

    return list(OmegaConf.load(ROOT / "conf" / "challenge" / "default.yaml").controllers)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid-seeds", type=int, default=20, help="seeds per cell of the grid row")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per cell of the other rows")
    ap.add_argument("--baseline-rev", default="530b1e8")
    ap.add_argument("--same-rev", default="c8dec17")
    ap.add_argument("--docs", action="store_true",
                    help="also write the tables into docs/challenge.md")
    args = ap.parse_args()
    blocks: list[tuple[str, pd.DataFrame | None]] = []

    def emit(caption: str, frame: pd.DataFrame | None = None, **to_string) -> None:
        print(caption)
        if frame is not None:
            print(frame.to_string(**to_string))
        blocks.append((caption, frame))

    names = ["straight", "dwa", "rvo", "orca", "sf"]
    ctrls = [make_controller(c) for c in names]
    emit(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
         f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; "
         f"python {platform.python_version()}")
    grid = ChallengeGrid(n_seeds=args.grid_seeds).episodes()
    grid_ctrls = [make_controller(c) for c in default_controllers()]
    run_grid(grid[:1], grid_ctrls)  # compile the kernels
    # the headline: serial against serial, the same protocol
    corridor = ChallengeGrid(layouts=("s_corridor",), n_seeds=args.seeds).episodes()
    n_same, same_first, same_tab = same_protocol(args.same_rev, args.seeds)
    t0 = time.perf_counter()
    ours = run_grid(corridor, ctrls)
    wall_ours = time.perf_counter() - t0
    _, same_last, _ = same_protocol(args.same_rev, args.seeds)
    wall_same = min(same_first, same_last)
    mine = ours[["episode", "outcome", "time_to_goal_s"]].reset_index(drop=True)
    then = same_tab.reset_index(drop=True)
    differ = len(mine) if mine.shape != then.shape or not mine.episode.equals(then.episode) else \
        int((mine.ne(then) & ~(mine.isna() & then.isna())).any(axis=1).sum())
    head = pd.DataFrame([
        {"run": f"{args.same_rev}, serial", "episodes": n_same, "wall_s": round(wall_same, 1),
         "episodes_per_h": round(n_same / wall_same * 3600)},
        {"run": "ours, serial", "episodes": len(ours), "wall_s": round(wall_ours, 1),
         "episodes_per_h": round(len(ours) / wall_ours * 3600)}])
    head["vs " + args.same_rev] = (head["episodes_per_h"] / head["episodes_per_h"].iloc[0]).round(2)
    emit(f"Headline, serial against serial: corridor cells × {args.seeds} seeds × 5 controllers "
         f"(the same protocol; outcome or time different in {differ} of {len(mine)} episodes; "
         f"{args.same_rev}: "
         f"{same_first:.1f} s before ours, {same_last:.1f} s after, the faster counts)", head,
         index=False)
    n_old, wall_first = baseline(args.baseline_rev)
    rows = []
    specs = ChallengeGrid(n_seeds=args.seeds).episodes()
    small = [ctrls[0], make_controller("dwa", n_speed=3, n_angle=16, range_m=4.0, predict=False),
             make_controller("rvo", n_speed=3, n_angle=16, horizon_s=2.0, range_m=3.0,
                             collision_weight=0.2, follow_drive=False)]
    capped = ChallengeGrid(n_seeds=args.seeds, crowd_max_neighbors=10).episodes()
    runs = [("ours, all five", specs, ctrls),
            ("ours, straight/dwa/rvo at the previous sizes", specs, small),
            ("ours, all five, crowd heeding its 10 nearest", capped, ctrls)]
    tables = {}
    for label, sp, cs in runs:
        for workers in (1, 2):
            t0 = time.perf_counter()
            tables[label, workers] = run_grid(sp, cs, workers=workers)
            wall = time.perf_counter() - t0
            n = len(tables[label, workers])
            rows.append({"run": label, "seeds": len(sp) // 16, "workers": workers, "episodes": n,
                         "wall_s": round(wall, 1), "episodes_per_h": round(n / wall * 3600)})
    label = f"ours, default grid, {'/'.join(c.name for c in grid_ctrls)}"
    t0 = time.perf_counter()
    tables["grid"] = run_grid(grid, grid_ctrls, workers=2)
    wall = time.perf_counter() - t0
    rows.append({"run": label, "seeds": args.grid_seeds, "workers": 2,
                 "episodes": len(tables["grid"]), "wall_s": round(wall, 1),
                 "episodes_per_h": round(len(tables["grid"]) / wall * 3600)})
    _, wall_last = baseline(args.baseline_rev)
    wall_old = min(wall_first, wall_last)
    tab = pd.DataFrame(rows)
    serial = pd.concat([pd.DataFrame([{
        "run": f"previous serial loop ({args.baseline_rev}, straight/dwa/rvo, 60 s)", "seeds": 1,
        "workers": 1, "episodes": n_old, "wall_s": round(wall_old, 1),
        "episodes_per_h": round(n_old / wall_old * 3600)}]), tab[tab.workers == 1]],
        ignore_index=True)
    serial["vs previous"] = (serial["episodes_per_h"] / serial["episodes_per_h"].iloc[0]).round(1)
    g = ChallengeGrid()
    emit(f"Serial rows against the previous serial loop (its own protocol; {wall_first:.1f} s "
         f"before our rows, {wall_last:.1f} s after, the faster is the reference). Grid: 16 cells "
         f"× seeds (12 × 8 m, Δt 0.1 s, 3 × ideal time, end on collision, crowd {g.policy} "
         f"(open) / {g.wall_policy} (walls, τ_O {g.obstacle_horizon_s} s), crowd sees the robot)",
         serial, index=False)
    parallel = tab[tab.workers == 2].reset_index(drop=True)
    by_run = tab[tab.workers == 1].set_index("run")["episodes_per_h"]
    parallel["vs serial"] = (parallel["episodes_per_h"] / parallel["run"].map(by_run)).round(2)
    a, b = tables["ours, all five", 1], tables["ours, all five", 2]
    same = a.drop(columns="wall_time_s").equals(b.drop(columns="wall_time_s"))
    emit("Parallel rows, 2 worker processes, against the same run serial (the default grid "
         f"runs on 2 workers only; serial and parallel metrics identical: {same})", parallel,
         index=False)
    cols = ["n", "success", "success_lo", "success_hi", "collision", "obstacle_collision",
            "timeout", "time_to_goal_s"]
    grid_caption = (f"Outcomes of the default grid ({args.grid_seeds} seeds per cell, the "
                    "controllers of conf/challenge/default.yaml):")
    capped_caption = (f"Outcomes, all five, crowd heeding its 10 nearest ({args.seeds} seeds "
                      "per cell):")
    for caption, key in ((grid_caption, "grid"),
                         (capped_caption, ("ours, all five, crowd heeding its 10 nearest", 1))):
        emit(caption, outcome_table(tables[key])[cols].round(2).sort_values(
            "success", ascending=False, kind="stable"), float_format="{:.2f}".format)
    with kernel_clock() as acc:  # after every row: all kernels compiled for every layout
        t0 = time.perf_counter()
        run_grid(specs, ctrls)
        wall = time.perf_counter() - t0
    share = sum(s for s, _ in acc.values()) / wall
    ratio = serial.loc[serial.run == "ours, all five", "vs previous"].iloc[0]
    print(f"all five, {args.seeds} seeds, serial, kernels timed: {wall:.1f} s, of which "
          f"{share:.0%} inside {sum(n for _, n in acc.values()):,} kernel calls; removing all "
          f"Python around them would give the serial run at most about {ratio / share:.1f}x "
          "the previous loop")
    for name, (s, n) in sorted(acc.items(), key=lambda kv: -kv[1][0])[:6]:
        print(f"  {name:55s} {s / wall:5.1%} {n:9,d} calls")
    if args.docs:
        write_docs(DOCS, "python benchmarks/bench_challenge.py " + " ".join(sys.argv[1:]), blocks)
        print(f"wrote {DOCS}")


if __name__ == "__main__":
    main()
