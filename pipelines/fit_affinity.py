"""``python -m pipelines.fit_affinity [--runs RUN ...] [--max-pairs K] [--write]``:
the learned association affinity of the tracker (crowdkit.perception.affinity), fitted and
written to models/affinity/.

The perception chain of the stage (legs, 2 cm range noise, 1 % dropped returns, seed 0) runs on
HERMES runs that no judged experiment uses (``RUNS``: the tracker's tuning run bot-360-075-075
and three more bi-directional ones); every gated pair (track, detection) whose track has
followed someone is labelled by the truth: is the detection that person's (the person of a
detection: the one it matched)? The detections are tracked with joint association. The
classifier is fitted on the pairs of each run's training robots (the first 70 % of its agents),
at most ``--max-pairs`` per run (a seeded sample, so that no run outweighs the others), and
scored (log-loss, AUC) on all pairs of the runs' test robots, the robots on which tracking is
then judged (docs/perception.md). ``--write`` saves it as models/affinity/hermes.npz with
models/affinity/README.md, both naming this command and its revision.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from crowdkit.io import read_trajectories
from crowdkit.perception import PerceptionParams, TrackerParams
from crowdkit.perception.affinity import FEATURES, fit_affinity
from crowdkit.perception.chain import perceive_robot, perception_schedule
from crowdkit.perception.detect import SINGLE
from crowdkit.perception.track import PairRecorder
from crowdkit.sensing.robot import LidarSensor

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "models" / "affinity"
RUNS = ("bot-360-075-075", "bot-300-065-065", "boa-300-050-085", "boa-300-080-120")


def robot_pairs(r, params: TrackerParams) -> tuple[np.ndarray, np.ndarray]:
    """Features and labels of one perceived robot's gated pairs (module docstring)."""
    det, t = r.detections, r.frames["t"].to_numpy(float)
    groups = dict(tuple(det.groupby("frame")))
    tracker = PairRecorder(params)
    for k, f in enumerate(r.frames["frame"].to_numpy()):
        g = groups.get(f)
        z = np.zeros((0, 2)) if g is None else g[["x", "y"]].to_numpy(float)
        lab = np.zeros(0, np.int64) if g is None else \
            np.where(g["matched"], g["gt_agent"], -1).astype(np.int64)
        one = np.zeros(0, bool) if g is None else g["kind"].to_numpy() == SINGLE
        tracker.step(z, dt=float(np.median(np.diff(t))) if k == 0 else t[k] - t[k - 1],
                     single=one, labels=lab)
    return tracker.recorded()


def perceived(run: str) -> tuple[list, list]:
    """The perceived training and test robots of one run (module docstring)."""
    traj = read_trajectories(ROOT / f"datasets/hermes/corridor_bidirectional/{run}.txt",
                             format="hermes_txt")
    params = PerceptionParams(range_noise_m=0.02, dropout=0.01)
    test = perception_schedule(traj, robots="test")
    held = {rid for rid, _ in test}
    train = [(rid, f) for rid, f in perception_schedule(traj, robots="all") if rid not in held]
    return tuple([perceive_robot(traj, robot_id=rid, frames=frames,
                                 sensor=LidarSensor().sense_kwargs(), params=params)
                  for rid, frames in schedule] for schedule in (train, test))


def pairs(robots, params: TrackerParams, max_pairs: int | None = None, seed: int = 0):
    """The robots' pairs, at most ``max_pairs`` of them (a seeded sample, in order)."""
    X, y = (np.concatenate(a) for a in zip(*(robot_pairs(r, params) for r in robots)))
    if max_pairs is not None and y.size > max_pairs:
        keep = np.sort(np.random.default_rng(seed).permutation(y.size)[:max_pairs])
        X, y = X[keep], y[keep]
    return X, y


def main() -> None:
    from sklearn.metrics import log_loss, roc_auc_score

    from pipelines.tracking import git_revision

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", nargs="+", default=list(RUNS))
    ap.add_argument("--max-pairs", type=int, default=350_000, help="per run")
    ap.add_argument("--write", action="store_true", help="write models/affinity/")
    args = ap.parse_args()
    rev = git_revision(ROOT)      # of the code that fits, before anything is written
    robots = {run: perceived(run) for run in args.runs}
    joint = TrackerParams(association="joint")
    X, y = (np.concatenate(a) for a in zip(*(pairs(train, joint, args.max_pairs)
                                             for train, _ in robots.values())))
    affinity = fit_affinity(X, y)
    Xt, yt = (np.concatenate(a) for a in zip(*(pairs(test, joint)
                                               for _, test in robots.values())))
    held = affinity.probability(Xt)
    facts = {"runs": list(args.runs), "max_pairs": args.max_pairs,
             "robots": sum(len(tr) for tr, _ in robots.values()), "pairs": int(y.size),
             "same_share": round(float(y.mean()), 4),
             "held_out": {"robots": sum(len(te) for _, te in robots.values()),
                          "pairs": int(yt.size),
                          "log_loss": round(float(log_loss(yt, held)), 4),
                          "auc": round(float(roc_auc_score(yt, held)), 4)}}
    print(json.dumps(facts, indent=1))
    if not args.write:
        return
    command = (f"python -m pipelines.fit_affinity --runs {' '.join(args.runs)} --max-pairs "
               f"{args.max_pairs} --write")
    affinity = dataclasses.replace(affinity, about={**facts, "command": command, "revision": rev})
    OUT.mkdir(parents=True, exist_ok=True)
    affinity.save(OUT / "hermes.npz")
    ho = facts["held_out"]
    rows = "\n".join(f"| {k} | {v} |" for k, v in (
        ("runs (training robots)", f"{', '.join(args.runs)} ({facts['robots']})"),
        ("pairs per run at most", f"{args.max_pairs}"),
        ("gated pairs (share of the track's own person)",
         f"{facts['pairs']} ({facts['same_share']})"),
        ("held out (the runs' test robots): robots, pairs",
         f"{ho['robots']}, {ho['pairs']}"),
        ("held out: log-loss, AUC", f"{ho['log_loss']}, {ho['auc']}"),
        ("trees", f"{affinity.roots.size - 1}")))
    (OUT / "README.md").write_text(
        "# Learned association affinity of the tracker\n\n"
        f"Written by `{command}` at revision `{rev}`; do not edit by hand. `hermes.npz` is a "
        "`crowdkit.perception.affinity.Affinity` (trees as arrays, no pickles), read by "
        "`perception.tracker.association=learned` (`affinity_path`). Features and method: "
        "crowdkit/perception/affinity.py and pipelines/fit_affinity.py; measured: "
        "docs/perception.md.\n\n"
        "| fact | value |\n|---|---|\n" + rows + "\n\nFeatures: "
        + ", ".join(f"`{f}`" for f in FEATURES) + ".\n")
    print(f"wrote {OUT / 'hermes.npz'} and README.md")


if __name__ == "__main__":
    main()
