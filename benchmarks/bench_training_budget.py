"""Benchmark: wall time of training Social-Ways on all five ETH/UCY benchmarks with the shipped
recipe, by the pipeline's own command on a fresh output folder (nothing cached):

    python -m pipelines.run -m +experiment=eth_socialways prediction.benchmark=eth,hotel,univ,zara1,zara2

(joblib: the five jobs in parallel processes, one per core, one torch thread each; each job
trains, then evaluates). Prints the machine, the load average before and after, a machine-speed
reference measured before and after (one thread's fp32 GEMM rate, 416 x 128 x 512, the decoder's
shape), each benchmark's training time (its epochs and validation, from history.json) and the
wall time of the whole command. The budget is met when the training wall time (first job start to
the last train stage's end) is under 30 minutes on a quiet 2-core machine; the load columns say
how quiet it was.

Run: python benchmarks/bench_training_budget.py [--out DIR] [--docs] [override ...]
(``--docs`` writes the printout into docs/prediction.md's section ``training_budget``).
"""  # noqa: E501 (a command line)

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from machine import cpu_model  # noqa: E402  (benchmarks/machine.py)

BENCHMARKS = ("eth", "hotel", "univ", "zara1", "zara2")


def gemm_gflops(seconds: float = 2.0) -> float:
    import torch

    torch.set_num_threads(1)
    a, w = torch.randn(416, 128), torch.randn(128, 512)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        a @ w
        n += 1
    return n * 2 * 416 * 128 * 512 / (time.perf_counter() - t0) / 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None,
                    help="output folder (default: a fresh temporary one)")
    ap.add_argument("--docs", action="store_true",
                    help="write the printout into docs/prediction.md (section training_budget)")
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_training_budget_"))
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "+experiment=eth_socialways",
           "prediction.benchmark=" + ",".join(BENCHMARKS), f"paths.output_dir={out}",
           f"paths.reports_dir={out / 'reports'}",
           f"mlflow.tracking_uri=sqlite:///{out / 'mlflow.db'}", *args.overrides]
    load0, speed0 = os.getloadavg(), gemm_gflops()
    t0 = time.time()
    proc = subprocess.run(cmd, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                          capture_output=True, text=True)
    wall = time.time() - t0
    load1, speed1 = os.getloadavg(), gemm_gflops()
    if proc.returncode != 0:
        print(proc.stdout[-4000:], proc.stderr[-4000:], sep="\n")
        raise SystemExit(f"the command failed ({proc.returncode})")
    rows, train_end = [], t0
    for bench in BENCHMARKS:
        (history,) = (out / "cache" / "train" / bench).glob("*/history.json")
        h = json.loads(history.read_text())
        train_end = max(train_end, history.stat().st_mtime)
        rows.append((bench, len(h), sum(e["seconds"] for e in h)))
    lines = [f"machine: {cpu_model()}, {os.cpu_count()} cores, torch threads 1 per job, "
             f"{platform.python_version()}",
             f"load average (1/5/15 min) before: {load0[0]:.1f}/{load0[1]:.1f}/{load0[2]:.1f}, "
             f"after: {load1[0]:.1f}/{load1[1]:.1f}/{load1[2]:.1f}",
             f"one-thread fp32 GEMM (machine-speed reference) before: {speed0:.1f} GFLOP/s, "
             f"after: {speed1:.1f} GFLOP/s",
             f"command: {' '.join(cmd[1:])}",
             f"{'benchmark':10s} {'epochs':>6s} {'training s':>11s}"]
    lines += [f"{bench:10s} {epochs:6d} {seconds:11.0f}" for bench, epochs, seconds in rows]
    lines.append(f"training wall time (start to the last train stage's end): "
                 f"{(train_end - t0) / 60:.1f} min (budget 30 min); whole command with "
                 f"evaluation: {wall / 60:.1f} min")
    print("\n".join(lines))
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "prediction.md", "training_budget",
                              "```\n" + "\n".join(lines).replace(str(out), "OUT") + "\n```",
                              about="the output folder's path left out",
                              argv=[a.replace(str(out), "OUT") for a in sys.argv[1:]])


if __name__ == "__main__":
    main()
