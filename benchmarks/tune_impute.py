"""The imputation protocol's choices compared on HERMES runs that the main job's table does not judge.

    python benchmarks/tune_impute.py [--runs bot-360-075-075 boa-300-080-120] [--robots 12] [--docs]

Each run is perceived once as the main job does (its defaults: leg detector + tracker on the
perceived scan), its ties and histograms learned on its first 70 % of frames; then every
variant below (impute overrides of ``+experiment=hermes_impute``) scores the same robot-frames
in the tracked and ground_truth settings. The table gives the paired relative improvements
with 95 % bootstrap intervals over robots (pipelines.stages.impute.metrics_of). The judged
runs (the README sweep's bo-360-*) are never used here. With ``--docs`` the table replaces the
marked section of docs/imputation.md.
"""  # noqa: E501 (the first line is --help's description)

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipelines.docsection import replace_section  # noqa: E402

DOCS = ROOT / "docs" / "imputation.md"
VARIANTS = {
    "defaults": [],
    "P0 from a body's disk": ["impute.prior_occupancy=density"],
    "unknown ties: own community": ["impute.unknown_ties=own_community"],
    "ours starts from the kept tracks": ["+impute.track_memory=true"],
    "stop at max q < eps_s x its initial max": ["+impute.algorithm.eps_scale=relative"],
    "stop after rho_bar A agents": ["impute.stop_rule=expected_count"],
}


def compose(overrides: list[str]):
    from hydra import compose as hydra_compose, initialize_config_dir

    from pipelines.config import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose("config", overrides=["+experiment=hermes_impute", *overrides])


def run_variants(stem: str, n_robots: int, workers: int) -> list[str]:
    from crowdkit import schema as S
    from crowdkit.imputation.likelihood import StyledLookup
    from crowdkit.imputation.protocol import evaluate_robots, prepare_inputs
    from crowdkit.io import read_trajectories
    from crowdkit.perception.chain import perceive_robots, perception_schedule
    from crowdkit.ties.histogram import learn_histograms, training_frames
    from crowdkit.ties.ties import compute_ties
    from pipelines.config import stage_params
    from pipelines.stages import impute as stage

    path = next((ROOT / "datasets" / "hermes").glob(f"*/{stem}.txt"))
    traj = read_trajectories(path, format="hermes_txt")
    rows, perceived = [], None
    for name, overrides in VARIANTS.items():
        cfg = compose([f"impute.max_robots={n_robots}", f"impute.workers={workers}", *overrides])
        p = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "sensor"),
             "ties": stage_params(cfg, "ties"), "seed": int(cfg.seed),
             "perception_chain": stage_params(cfg, "perception")}
        protocol, algorithm, pcf, sensor, tie_params = stage._parse(p)
        realism = stage._perception(p)
        if perceived is None:
            schedule = perception_schedule(traj, test_fraction=protocol.test_fraction,
                                           max_robots=n_robots)
            runs = perceive_robots(traj, schedule, sensor=sensor.sense_kwargs(), params=realism,
                                   workers=workers)
            ties = compute_ties(traj, params=tie_params)
            train = training_frames(traj[S.FRAME].to_numpy())
            perceived = (pd.concat([r.frames for r in runs]),
                         {"tracked": pd.concat([r.tracks for r in runs])}, ties, train,
                         learn_histograms(ties, train_frames=train))
        frames, tracks, ties, train, hist = perceived
        data, robots = prepare_inputs(
            traj, protocol=protocol, algorithm=algorithm, pcf=pcf, sensor=sensor,
            tie_params=tie_params, histograms=StyledLookup(hist, {"style": protocol.pdf_style}),
            train_frames=train, ties=ties, perceived=frames, tracks=tracks, realism=realism)
        out = evaluate_robots(robots, data, workers=workers)
        res = pd.DataFrame([r for part, _ in out for r in part])
        for setting, part in res.groupby("perception", sort=False):
            m = stage.metrics_of(part, n_bootstrap=2000, seed=int(cfg.seed))

            def gain(key, m=m):
                return (f"{100 * m[f'improvement_{key}']:+.1f} "
                        f"[{100 * m[f'improvement_{key}_lo']:+.1f}, "
                        f"{100 * m[f'improvement_{key}_hi']:+.1f}]")
            rows.append(f"| {stem} | {name} | {setting} | {gain('ours_over_vanilla')} | "
                        f"{gain('pcf_over_vanilla')} | {gain('ours_over_pcf')} | "
                        f"{m['imputed_per_frame_ours']:.1f} / {m['imputed_per_frame_pcf']:.1f} | "
                        f"{100 * m['hit_rate_ours']:.0f} / {100 * m['hit_rate_pcf']:.0f} % | "
                        f"{int(m['robots'])} / {int(m['robot_frames'])} |")
        print(*rows[-2:], sep="\n", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", default=["bot-360-075-075", "boa-300-080-120"])
    ap.add_argument("--robots", type=int, default=12)
    ap.add_argument("--workers", type=int, default=0)
    ap.add_argument("--docs", action="store_true")
    args = ap.parse_args()
    head = (f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
            f"`python benchmarks/tune_impute.py --runs {' '.join(args.runs)} --robots "
            f"{args.robots}`; improvements in % [95 % bootstrap interval over robots]")
    rows = [r for stem in args.runs for r in run_variants(stem, args.robots, args.workers)]
    text = "\n".join([head, "",
                      "| run | variant | setting | ours vs Vanilla-MOT | PCF vs Vanilla-MOT"
                      " | ours vs PCF | imputed per frame (ours / PCF) | hit rate (ours / PCF) |"
                      " robots / robot-frames |", "|---|---|---|---|---|---|---|---|---|", *rows])
    print(text)
    if args.docs:
        replace_section(DOCS, "tune_impute", text)


if __name__ == "__main__":
    main()
