"""The impute stage's robot-frame, timed as the stage runs it, part by part,
against an earlier main.

    python benchmarks/bench_impute.py [--robots 4] [--baseline-rev e99ecb0] [--main-job]
                                      [--repeats N] [--docs]

1. Split (this checkout, one process): the main job's defaults (hermes_impute on HERMES
   bo-360-090-090, H = 5, tracked and ground_truth) for the first ``--robots`` test robots,
   every robot-frame evaluated as the impute stage does it (``evaluate_robot``), ms per part:
   known agents and ties, blind spot, communities, Algorithm 1, PCF, KDE maps, MSE.
2. The impute stage of this checkout and of ``--baseline-rev`` (``git archive``, ``python -m
   pipelines.run +experiment=hermes_impute impute.max_robots=<robots>``, one process for the
   robots, upstream stages cached): wall time per robot-frame from its MLflow run, A B A B,
   each at its faster run.
3. ``--main-job``: the whole main job at its defaults (every core) of both revisions, cold
   (fresh output folder), interleaved ``--repeats`` times: wall and stage seconds, speed-up.

``--docs`` replaces the marked section of docs/imputation.md with the tables.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import sqlite3
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipelines.docsection import replace_section  # noqa: E402

DOCS = ROOT / "docs" / "imputation.md"
PARTS = ("known agents and ties", "blind spot", "communities", "algorithm 1", "pcf", "kde maps",
         "mse")


def machine() -> str:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
            f"load {load:.1f} at the start, Python {platform.python_version()}, "
            f"numpy {np.__version__}")


def split(n_robots: int) -> tuple[list[str], int]:
    """Per-part time per robot-frame (both settings) of this checkout, as markdown rows."""
    from hydra import compose, initialize_config_dir

    from crowdkit import schema as S
    from crowdkit.imputation.likelihood import StyledLookup
    from crowdkit.imputation.protocol import evaluate_robot, prepare_inputs, settings
    from crowdkit.io import read_trajectories
    from crowdkit.perception.chain import perceive_robots, perception_schedule
    from crowdkit.ties.histogram import learn_histograms, training_frames
    from crowdkit.ties.ties import compute_ties
    from pipelines.config import CONF_DIR, stage_params
    from pipelines.stages import impute as stage

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["+experiment=hermes_impute",
                                           f"impute.max_robots={n_robots}"])
    p = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "sensor"),
         "ties": stage_params(cfg, "ties"), "seed": 0,
         "perception_chain": stage_params(cfg, "perception")}
    protocol, algorithm, pcf, sensor, tie_params = stage._parse(p)
    realism = stage._perception(p)
    traj = read_trajectories(ROOT / "datasets" / "hermes" / "corridor_bidirectional" /
                             "bo-360-090-090.txt", format="hermes_txt")
    schedule = perception_schedule(traj, test_fraction=protocol.test_fraction,
                                   max_robots=n_robots)
    runs = perceive_robots(traj, schedule, sensor=sensor.sense_kwargs(), params=realism)
    import pandas as pd

    ties = compute_ties(traj, params=tie_params)
    train = training_frames(traj[S.FRAME].to_numpy())
    hist = StyledLookup(learn_histograms(ties, train_frames=train), {"style": "d43"})
    data, robots = prepare_inputs(
        traj, protocol=protocol, algorithm=algorithm, pcf=pcf, sensor=sensor,
        tie_params=tie_params, histograms=hist, train_frames=train, ties=ties,
        perceived=pd.concat([r.frames for r in runs]),
        tracks={"tracked": pd.concat([r.tracks for r in runs])}, realism=realism)
    evaluate_robot(robots[0], data)                          # compile and warm up
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    n = 0
    for r in robots:
        rows, _ = evaluate_robot(r, data, timings=timings)
        n += len({(row["perception"], row["frame"]) for row in rows})
    total = time.perf_counter() - t0
    rows = [f"| {part} | {1e3 * timings.get(part, 0.0) / n:.2f} | "
            f"{100 * timings.get(part, 0.0) / total:.0f} % |" for part in PARTS]
    rest = total - sum(timings.values())
    rows.append(f"| the rest (rows, examples) | {1e3 * rest / n:.2f} | "
                f"{100 * rest / total:.0f} % |")
    rows.append(f"| **robot-frame** | **{1e3 * total / n:.2f}** | 100 % |")
    assert settings(protocol) == ("tracked", "ground_truth")
    return rows, n


def extract(rev: str, into: Path) -> Path:
    """The tree of ``rev`` (git archive) under ``into``."""
    tar = into / f"{rev}.tar"
    with open(tar, "wb") as f:
        subprocess.run(["git", "-C", str(ROOT), "archive", rev], stdout=f, check=True)
    out = into / rev
    out.mkdir()
    with tarfile.open(tar) as t:
        t.extractall(out, filter="data")
    return out


def stage_seconds(tree: Path, out: Path, n_robots: int) -> tuple[float, float]:
    """(impute stage seconds, robot-frames scored) of one run of ``tree``'s main job."""
    if (out / "cache" / "impute").exists():
        shutil.rmtree(out / "cache" / "impute")
    env = {**os.environ, "PYTHONPATH": str(tree)}
    cmd = [sys.executable, "-m", "pipelines.run", "+experiment=hermes_impute",
           f"impute.max_robots={n_robots}", f"paths.output_dir={out}",
           f"paths.reports_dir={out / 'reports'}"]
    if (tree / "crowdkit" / "parallel.py").exists():
        cmd.append("impute.workers=1")                    # one process, as the baseline
    subprocess.run(cmd, cwd=tree, env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    db = sqlite3.connect(out / "mlflow.db")
    (run_id, start, end), = db.execute(
        "select run_uuid, start_time, end_time from runs where name like 'impute/%' "
        "order by start_time desc limit 1").fetchall()
    metric = dict(db.execute("select key, value from latest_metrics where run_uuid = ?",
                             (run_id,)).fetchall())
    frames = sum(v for k, v in metric.items() if k.endswith(".robot_frames"))
    return (end - start) / 1e3, frames


def against(rev: str, n_robots: int) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trees = {"this checkout": ROOT, f"main at {rev}": extract(rev, tmp)}
        best: dict[str, tuple[float, float]] = {}
        for k in range(3):                                # warm-up (upstream stages), A B, A B
            for name, tree in trees.items():
                sec, frames = stage_seconds(tree, tmp / f"out-{name[:4]}", n_robots)
                if k and (name not in best or sec < best[name][0]):
                    best[name] = (sec, frames)
    base = best[f"main at {rev}"][0] / best[f"main at {rev}"][1]
    return [f"| {name} | {sec:.1f} | {frames:.0f} | {1e3 * sec / frames:.1f} | "
            f"{base / (sec / frames):.2f}x |" for name, (sec, frames) in best.items()]


def main_job(tree: Path, out: Path) -> tuple[float, dict[str, float]]:
    """(wall s, {stage: s}) of one cold run of ``tree``'s main job at its defaults."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    cmd = [sys.executable, "-m", "pipelines.run", "+experiment=hermes_impute",
           f"paths.output_dir={out}", f"paths.reports_dir={out / 'reports'}"]
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=tree, env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    db = sqlite3.connect(out / "mlflow.db")
    stages = {name.split("/")[0]: (end - start) / 1e3 for name, start, end in db.execute(
        "select name, start_time, end_time from runs where end_time is not null")}
    return wall, stages


def against_main_job(rev: str, repeats: int) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trees = {"this checkout": ROOT, f"main at {rev}": extract(rev, tmp)}
        best: dict[str, tuple[float, dict[str, float]]] = {}
        for k in range(repeats):
            for name, tree in trees.items():
                wall, stages = main_job(tree, tmp / f"job-{name[:4]}-{k}")
                if name not in best or wall < best[name][0]:
                    best[name] = (wall, stages)
    base = best[f"main at {rev}"][0]
    names = ("ingest", "perception", "ties", "impute")
    return [f"| {name} | **{wall:.0f}** | " + " | ".join(f"{stages.get(s, float('nan')):.0f}"
                                                         for s in names)
            + f" | {base / wall:.2f}x |" for name, (wall, stages) in best.items()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", type=int, default=4)
    ap.add_argument("--baseline-rev", default="e99ecb0")
    ap.add_argument("--docs", action="store_true", help="write the tables into docs/imputation.md")
    ap.add_argument("--main-job", action="store_true", help="also time the whole main job, cold")
    ap.add_argument("--repeats", type=int, default=2, help="interleaved runs of each main job")
    args = ap.parse_args()
    head = f"machine: {machine()}"
    parts, n = split(args.robots)
    table1 = [f"Robot-frame of the impute stage at the main job's defaults, one process, "
              f"{n} robot-frames ({args.robots} robots, tracked + ground_truth):", "",
              "| part | ms per robot-frame | share |", "|---|---|---|", *parts]
    table2 = [f"The impute stage, {args.robots} robots, one process for the robots, best of "
              "two interleaved runs:", "",
              "| code | stage s | robot-frames | ms per robot-frame | speed-up |",
              "|---|---|---|---|---|", *against(args.baseline_rev, args.robots)]
    text = "\n".join([head, "", *table1, "", *table2])
    if args.main_job:
        text += "\n".join(["", "",
                           f"The main job at its defaults, cold (fresh output folder), every "
                            f"core, best of {args.repeats} interleaved runs:", "",
                            "| code | wall s | ingest s | perception s | ties s | impute s | "
                            "speed-up |",
                            "|---|---|---|---|---|---|---|",
                            *against_main_job(args.baseline_rev, args.repeats)])
    print(text)
    if args.docs:
        replace_section(DOCS, "bench_impute", text)


if __name__ == "__main__":
    main()
