"""The shipped Social-Ways weights' KDE-NLL and best of 20 on the test splits, by observed speed:

    python benchmarks/kde_by_speed.py [--benchmarks zara2,eth] [--jobs 2] [--docs]

A diagnosis of the model card's KDE-NLL table (no choice is made from it): the same agents
(``nll_subset``, seed 0, up to ``--nll-agents``; the socialways protocol's, where the model card
counts the KDE-NLL), samples (``--nll-samples`` per agent, seed 1) and methods as the evaluate
stage (Social-Ways from models/socialways with the sampling of
``+experiment=eth_socialways_pretrained``, CV-K20 with 25 deg heading noise, ``anchors_k20``
fitted on the training split at the weights' time base), the per-agent KDE-NLL averaged within
bins of the last observed speed |p_0 - p_-1| / dt; and, on every test agent, the per-agent
best-of-20 ADE/FDE (the model card's samples: seed 0) within the same bins. An agent whose last
step is zero gets 2,000 identical CV-K20 samples: a degenerate cloud, for which Trajectron++'s
code raises LinAlgError (NaN) and ``crowdkit.metrics.kde_nll`` adds a (1 mm)^2 ridge. ``--docs``
writes the table into docs/prediction.md's section ``kde_by_speed``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.prediction import BENCHMARKS, build_benchmark, fit_anchors  # noqa: E402

SPEED_BINS_MPS = (0.0, 0.05, 0.5, 1.0, np.inf)
METHODS = ("socialways", "cv_k", "anchors_k20")


def speed_bins(ws) -> list[tuple[str, np.ndarray]]:
    """(label, mask) of each bin of the last observed speed (m/s), then ('all', every agent)."""
    speed = np.linalg.norm(ws.obs[:, -1] - ws.obs[:, -2], axis=-1) / ws.dt_s
    bins = [(f"[{lo:g}, {hi:g})" if np.isfinite(hi) else f">= {lo:g}", (speed >= lo) & (speed < hi))
            for lo, hi in zip(SPEED_BINS_MPS[:-1], SPEED_BINS_MPS[1:])]
    return [*bins, ("all", np.ones(len(ws), dtype=bool))]


def by_speed(bench: str, *, nll_samples: int, nll_agents: int, seed: int = 0
             ) -> tuple[list[list], list[list]]:
    """Rows [benchmark, speed bin, agents, NLL per method] of one benchmark, then its 'all'; and
    the same with each method's mean per-agent best-of-20 (ADE, FDE) on all test agents."""
    import torch
    from omegaconf import OmegaConf

    from crowdkit.metrics import ade_fde
    from crowdkit.prediction.evaluation import Method, baseline_methods, nll_subset, per_agent_nll
    from crowdkit.prediction.socialways import SocialWays
    from crowdkit.prediction.train import load_model, predict
    from pipelines.model_card import sampling_overrides, trained_time

    torch.set_num_threads(1)
    weights = ROOT / "models" / "socialways" / f"{bench}.pt"
    b = build_benchmark(bench, data_dir=ROOT / "datasets" / "eth_ucy_sgan",
                        time=trained_time(weights))  # the anchors fitted on its training split
    test = b.test.subset(nll_subset(b.test, n_agents=nll_agents, seed=seed))
    shipped = load_model(weights)
    model = SocialWays(shipped.cfg.with_(**sampling_overrides()))  # the model card's sampling
    model.load_state_dict(shipped.state_dict())
    model.eval()
    anchors = fit_anchors(b.train.obs, b.train.fut, k=20, n_bins=6, seed=seed)
    record = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/protocol/socialways.yaml"))
    methods = {m.name: m for m in baseline_methods(record, sigma_deg=25.0, anchors=anchors)}
    methods["socialways"] = Method("socialways", lambda ws, k, s: predict(model, ws, k=k, seed=s))
    nll = {name: per_agent_nll(methods[name], test, n_samples=nll_samples, seed=seed + 1)
           for name in METHODS}
    nll_rows = [[bench, label, int(m.sum()), *(nll[k][m].mean() if m.any() else np.nan
                                                for k in METHODS)] for label, m in speed_bins(test)]
    best = {name: ade_fde(np.asarray(methods[name].draw(b.test, 20, seed)), b.test.fut)
            for name in METHODS}  # best of 20 per agent, as the evaluate stage draws them
    best_rows = [[bench, label, int(m.sum()),
                  *((best[k].ade_per_agent[m].mean(), best[k].fde_per_agent[m].mean()) if m.any()
                    else (np.nan, np.nan) for k in METHODS)] for label, m in speed_bins(b.test)]
    return nll_rows, best_rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--benchmarks", default=",".join(BENCHMARKS))
    ap.add_argument("--nll-samples", type=int, default=2000)
    ap.add_argument("--nll-agents", type=int, default=500)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--docs", action="store_true",
                    help="write the table into docs/prediction.md (section kde_by_speed)")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    from joblib import Parallel, delayed

    tables = Parallel(n_jobs=args.jobs)(
        delayed(by_speed)(b, nll_samples=args.nll_samples, nll_agents=args.nll_agents)
        for b in args.benchmarks.split(","))
    header = ["benchmark", "speed (m/s)", "agents", *METHODS]
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for row in (r for t, _ in tables for r in t):
        lines.append(f"| {row[0]} | {row[1]} | {row[2]} | "
                     + " | ".join(f"{v:.2f}" for v in row[3:]) + " |")
    lines += ["", "Best of 20 per agent (ADE/FDE in m, every test agent):", "",
              "| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for row in (r for _, t in tables for r in t):
        lines.append(f"| {row[0]} | {row[1]} | {row[2]} | "
                     + " | ".join(f"{a:.4f}/{f:.4f}" for a, f in row[3:]) + " |")
    table = "\n".join(lines)
    print(table)
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "prediction.md", "kde_by_speed", table,
                              about="test splits; KDE-NLL in nats averaged over the agents of "
                              "each bin of observed speed, then best of 20 per agent", argv=argv)


if __name__ == "__main__":
    main()
