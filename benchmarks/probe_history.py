"""What an agent's observed history tells beyond constant velocity and the anchors, on the
ETH/UCY validation splits (never a test set):

    python benchmarks/probe_history.py [--benchmarks eth,zara1] [--epochs 15] [--jobs 2] [--docs]

Per leave-one-out benchmark, two supervised probes (``crowdkit.prediction.probe``) are trained on
the training split and kept at their best epoch on the validation split (favouring them):

- the mean probe, one forecast per agent, against deterministic constant velocity (ADE/FDE);
- the anchor probe, the 20 anchors of ``anchors_k20`` (fitted on the training split) each refined
  given the observation, trained on best-of-20, against the anchors (best-of-20 per agent
  ADE/FDE), on the validation split and on the training split it was fitted to.

Prints a markdown table; ``--docs`` writes it into docs/prediction.md's
section ``history_probe``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.prediction import BENCHMARKS, build_benchmark, fit_anchors  # noqa: E402

COLUMNS = ("cv", "mean probe", "anchors_k20", "anchor probe", "anchors_k20 train",
           "anchor probe train")


def probe_one(bench: str, epochs: int, seed: int) -> dict:
    """ADE/FDE (m) of each column for one benchmark, and the epochs kept."""
    import torch

    from crowdkit.metrics import ade_fde
    from crowdkit.prediction import constant_velocity
    from crowdkit.prediction.probe import ProbeParams, fit_probe

    torch.set_num_threads(1)
    b = build_benchmark(bench, data_dir=ROOT / "datasets" / "eth_ucy_sgan")
    anchors = fit_anchors(b.train.obs, b.train.fut, k=20, n_bins=6, seed=seed)
    params = ProbeParams(epochs=epochs, seed=seed)
    mean, mean_hist = fit_probe(b.train, b.val, None, params)
    refined, anchor_hist = fit_probe(b.train, b.val, anchors, params)
    preds = {"cv": (constant_velocity(b.val.obs)[None], b.val),
             "mean probe": (mean.predict(b.val.obs), b.val),
             "anchors_k20": (anchors.predict(b.val.obs), b.val),
             "anchor probe": (refined.predict(b.val.obs), b.val),
             "anchors_k20 train": (anchors.predict(b.train.obs), b.train),
             "anchor probe train": (refined.predict(b.train.obs), b.train)}
    errors = {}
    for name, (pred, ws) in preds.items():
        err = ade_fde(pred, ws.fut)  # best of K per agent (K = 1: the forecast's own error)
        errors[name] = (err.ade, err.fde)
    best = lambda h: min(range(len(h)), key=h.__getitem__)  # noqa: E731
    return {"benchmark": bench, "errors": errors,
            "epochs kept": f"{best(mean_hist)} / {best(anchor_hist)}"}


def summary(rows: list[dict]) -> str:
    """The gains the prose of docs/prediction.md cites, from the table's own numbers."""
    def gains(ours: str, base: str) -> list[float]:
        return [r["errors"][base][0] - r["errors"][ours][0] for r in rows]

    rel = [g / r["errors"]["cv"][0] for g, r in zip(gains("mean probe", "cv"), rows)]
    most = lambda g: f"{round(max(g), 3) + 0.0:.3f}"  # noqa: E731  (no "-0.000")
    return (f"The mean probe's ADE is {100 * min(rel):.1f}-{100 * max(rel):.1f} % below constant "
            f"velocity's; the anchor probe's best-of-20 ADE is at most "
            f"{most(gains('anchor probe', 'anchors_k20'))} m below the anchors' on validation "
            f"and {most(gains('anchor probe train', 'anchors_k20 train'))} m on the training "
            "split.")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--benchmarks", default=",".join(BENCHMARKS))
    ap.add_argument("--epochs", type=int, default=15)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2, help="benchmarks in parallel (one thread each)")
    ap.add_argument("--docs", action="store_true",
                    help="write the table into docs/prediction.md (section history_probe)")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    from joblib import Parallel, delayed

    rows = Parallel(n_jobs=args.jobs)(delayed(probe_one)(b, args.epochs, args.seed)
                                      for b in args.benchmarks.split(","))
    header = ["benchmark", *COLUMNS, "epochs kept"]
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for r in rows:
        cells = [f"{r['errors'][c][0]:.3f}/{r['errors'][c][1]:.3f}" for c in COLUMNS]
        lines.append(f"| {r['benchmark']} | " + " | ".join(cells) + f" | {r['epochs kept']} |")
    table = "\n".join(lines) + "\n\n" + summary(rows)
    print(table)
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "prediction.md", "history_probe", table,
                              about=f"{args.epochs} epochs, seed {args.seed}; ADE/FDE in m, "
                              "validation split unless named train; cv and mean probe: the one "
                              "forecast, anchors: best of 20 per agent; epochs kept: mean / "
                              "anchor probe (0 = untrained)", argv=argv)


if __name__ == "__main__":
    main()
