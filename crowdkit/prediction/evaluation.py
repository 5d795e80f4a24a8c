"""Trajectory predictors scored on a benchmark's test windows, as the field counts (one table).

A protocol record (conf/protocol/) says which windows count (``min_agents``), the number of
samples K and the constant-velocity lag. Under every record each method gets:

- best-of-K per agent (``best_of_k``: min_k ADE and, independently, min_k FDE per pedestrian; the
  Social-Ways code, Trajectron++, AgentFormer) and per window (``best_of_k_window``: the sample
  that minimises the window's summed error, Social-GAN's ``evaluate_model``);
- mean-of-K (``mean_of_k``); a deterministic method counts as K = 1 in all three;
- the KDE-NLL (``kde_nll``, Trajectron++'s ``compute_kde_nll``, crowdkit.metrics.kde_nll) from
  ``nll_samples`` fresh samples of each method that can draw them (Social-Ways, CV-K), from its
  K members for a fixed set (``anchors_k<K>``), none for a deterministic method (NaN). It is
  counted on the agents of whole windows drawn once (seeded) until ``nll_agents`` are reached,
  the same agents for every method (None: all, as Trajectron++).

``benchmark_table`` and ``goals`` turn the per-benchmark tables (``results.csv``) into the
five-benchmark tables of docs/prediction.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from crowdkit.errors import InputError
from crowdkit.metrics import ade_fde, kde_nll
from crowdkit.prediction.baselines import (
    ResidualAnchors,
    constant_velocity,
    constant_velocity_samples,
    linear_fit,
)
from crowdkit.prediction.windows import BENCHMARKS, WindowSet, batch_indices

REDUCES = ("best_of_k", "best_of_k_window", "mean_of_k", "kde_nll")
COLUMNS = ("protocol", "method", "reduce", "scene", "ade", "fde", "nll", "agents", "samples")
Sampler = Callable[[WindowSet, int, int], np.ndarray]  # (windows, K, seed) -> (K, N, T, 2) in m


@dataclass(frozen=True)
class Method:
    """A predictor: ``draw(ws, k, seed)`` gives (K, N, T, 2) samples (K ignored when ``fixed_k``, a
    set of that many members, or when ``deterministic``, one prediction (N, T, 2))."""

    name: str
    draw: Sampler
    fixed_k: int | None = None
    deterministic: bool = False


def baseline_methods(record: Mapping, *, sigma_deg: float, anchors: ResidualAnchors
                     | None = None) -> list[Method]:
    """Constant velocity (the record's lag), CV-K (heading noise ``sigma_deg``), a linear fit and,
    with ``anchors`` (fitted on the training split), ``anchors_k<K>``."""
    n_pred = lambda ws: ws.fut.shape[1]  # noqa: E731
    methods = [
        Method("cv", lambda ws, k, s: constant_velocity(ws.obs, n_pred=n_pred(ws),
                                                        lag=int(record["cv_lag"])),
               deterministic=True),
        Method("cv_k", lambda ws, k, s: constant_velocity_samples(ws.obs, n_pred=n_pred(ws), k=k,
                                                                    sigma_deg=sigma_deg, seed=s)),
        Method("linear", lambda ws, k, s: linear_fit(ws.obs, n_pred=n_pred(ws)),
               deterministic=True),
    ]
    if anchors is not None:
        size = anchors.anchors.shape[1]
        methods.append(Method(f"anchors_k{size}", lambda ws, k, s: anchors.predict(ws.obs),
                              fixed_k=size))
    return methods


def nll_subset(ws: WindowSet, *, n_agents: int | None, seed: int) -> np.ndarray:
    """(N,) mask of the agents of whole windows taken in a seeded random order until ``n_agents``
    agents are reached (all agents when None or when the set is smaller)."""
    if n_agents is None or n_agents >= len(ws):
        return np.ones(len(ws), bool)
    if n_agents < 1:
        raise InputError(f"nll_agents={n_agents} must be >= 1 or None", argument="nll_agents")
    ids, size = np.unique(ws.group, return_counts=True)
    order = np.random.default_rng(seed).permutation(ids.size)
    take = order[: int(np.searchsorted(np.cumsum(size[order]), n_agents)) + 1]
    return np.isin(ws.group, ids[take])


def per_agent_nll(method: Method, ws: WindowSet, *, n_samples: int, seed: int,
                  chunk_agents: int = 64) -> np.ndarray:
    """(N,) KDE-NLL of each agent under ``n_samples`` samples of ``method`` (its K members for a
    fixed set), drawn window chunk by window chunk (chunk i with seed
    ``seed + i``) to bound memory."""
    if method.deterministic:
        return np.full(len(ws), np.nan)
    out = np.empty(len(ws))
    for i, idx in enumerate(batch_indices(ws, batch_size=chunk_agents, rng=None)):
        chunk = ws.subset(np.isin(np.arange(len(ws)), idx))
        out[idx] = kde_nll(method.draw(chunk, n_samples, seed + i), chunk.fut).per_agent
    return out


def _rows(protocol: str, method: str, reduce: str, samples: int, sub: WindowSet, ade: np.ndarray,
          fde: np.ndarray | None = None) -> list[dict]:
    """The 'all' row and one row per scene; ``fde`` None: ``ade`` holds
    NLLs (NaN where not counted)."""
    def values(m):
        if fde is None:
            v = ade[m][np.isfinite(ade[m])]
            return {"ade": np.nan, "fde": np.nan, "nll": float(v.mean()) if v.size else np.nan,
                    "agents": int(v.size)}
        return {"ade": float(ade[m].mean()), "fde": float(fde[m].mean()), "nll": np.nan,
                "agents": int(m.sum())}

    base = {"protocol": protocol, "method": method, "reduce": reduce, "samples": samples}
    scenes = [("all", np.ones(len(sub), bool))] + [(str(s), sub.scene == s)
                                                   for s in np.unique(sub.scene)]
    return [{**base, "scene": name, **values(m)} for name, m in scenes]


def evaluate_benchmark(test: WindowSet, protocols: Mapping[str, Mapping], methods: list[Method]
                       | Callable,
                       *, nll_samples: int = 2000, nll_agents: int | None = None,
                       seed: int = 0) -> pd.DataFrame:
    """The table (``COLUMNS``) of every method under every protocol record, on the same samples.

    ``methods``: a list, or ``methods(record)`` giving the list of a record (the CV lag differs).
    Each Method object's K = max(record k) samples are drawn once on all test windows and each
    record takes its first k on its windows; the KDE-NLL samples are drawn once on ``nll_subset``.
    Samples are shared between records only by the same object: a method built from a record is
    drawn for that record.
    """
    if nll_samples < 2:
        raise InputError(f"nll_samples={nll_samples} must be >= 2", argument="nll_samples")
    k_max = max(int(r["k"]) for r in protocols.values())
    _, inverse, size = np.unique(test.group, return_inverse=True, return_counts=True)
    counted = nll_subset(test, n_agents=nll_agents, seed=seed)
    nll_ws = test.subset(counted)
    cache: dict[Method, tuple[np.ndarray, np.ndarray]] = {}  # the key holds the object: no id reuse
    rows: list[dict] = []
    for name, record in protocols.items():
        keep = size[inverse] >= int(record["min_agents"])
        sub, k = test.subset(keep), int(record["k"])
        for m in methods(record) if callable(methods) else methods:
            if m not in cache:
                pred = np.asarray(m.draw(test, k_max, seed))
                nll = np.full(len(test), np.nan)
                nll[counted] = per_agent_nll(m, nll_ws, n_samples=nll_samples, seed=seed + 1)
                cache[m] = (pred, nll)
            pred, nll = cache[m]
            pred = pred[None, keep] if m.deterministic else pred[:k, keep]
            n = 1 if m.deterministic else pred.shape[0]
            for reduce in REDUCES[:3]:
                err = ade_fde(pred, sub.fut, reduce=reduce, group=sub.group)
                rows += _rows(name, m.name, reduce, n, sub, err.ade_per_agent, err.fde_per_agent)
            rows += _rows(name, m.name, "kde_nll", 0 if m.deterministic
                          else (m.fixed_k or nll_samples), sub, nll[keep])
    return pd.DataFrame(rows, columns=list(COLUMNS))


# --------------------------------------------------------------------------- tables over benchmarks

def benchmark_table(results: Mapping[str, pd.DataFrame], *, protocol: str, reduce: str,
                    methods: list[str] | None = None) -> pd.DataFrame:
    """One measure over benchmarks: rows = methods, columns = benchmarks and ``avg`` (the mean over
    benchmarks, as the published tables average); cells are (ADE, FDE) pairs in m or the NLL."""
    order = [b for b in BENCHMARKS if b in results] + sorted(set(results) - set(BENCHMARKS))
    cells: dict[str, dict[str, object]] = {}
    for bench in order:
        t = results[bench]
        t = t[(t["protocol"] == protocol) & (t["reduce"] == reduce) & (t["scene"] == "all")]
        for r in t.itertuples():
            cells.setdefault(r.method, {})[bench] = (
                float(r.nll) if reduce == "kde_nll" else (float(r.ade), float(r.fde)))
    names = methods or list(cells)
    table = pd.DataFrame({b: [cells.get(m, {}).get(b) for m in names] for b in order}, index=names)
    if len(order) > 1:
        table["avg"] = [_mean(list(row)) for row in table.itertuples(index=False)]
    table.index.name = "method"
    return table


def _mean(cells: list):
    if any(c is None for c in cells):
        return None
    if isinstance(cells[0], tuple):
        return tuple(float(np.mean([c[i] for c in cells])) for i in range(2))
    return float(np.mean(cells))


def _below(ours, other) -> bool:
    """Ours lower on every component (ADE and FDE, or the NLL)."""
    a, b = np.atleast_1d(ours), np.atleast_1d(other)
    return bool(np.all(a < b))


def goals(results: Mapping[str, pd.DataFrame], *, model: str = "socialways", k: int = 20,
          per_agent: str = "socialways", per_window: str = "sgan",
          avg_target: tuple[float, float] = (0.21, 0.37)) -> pd.DataFrame:
    """The acceptance goals of the learned model (docs/prediction.md), each measured and judged:
    best-of-K below both ``anchors_k<K>`` and ``cv_k`` per agent and per window on 4/5 of the
    benchmarks, rounded up (4 of 5; ADE and FDE both lower), the per-agent average <=
    ``avg_target``, the mean-of-K average below deterministic CV (each protocol), the KDE-NLL
    below both on 4/5 of the benchmarks."""
    anchors = f"anchors_k{k}"
    rows = []

    def wins(protocol, reduce, rivals):
        t = benchmark_table(results, protocol=protocol, reduce=reduce)
        benches = [b for b in t.columns if b != "avg"]
        won = [b for b in benches if all(_below(t.loc[model, b], t.loc[r, b]) for r in rivals)]
        return won, benches

    for label, protocol, reduce in (("best-of-K per agent", per_agent, "best_of_k"),
                                    ("best-of-K per window", per_window, "best_of_k_window"),
                                    ("KDE-NLL", per_agent, "kde_nll")):
        won, benches = wins(protocol, reduce, ["cv_k", anchors])
        need = math.ceil(0.8 * len(benches))  # 4 of the 5 benchmarks
        rows.append({"goal": f"{label} below cv_k and {anchors} on >= {need} of {len(benches)}",
                     "measured": f"{len(won)} of {len(benches)} ({', '.join(won) or 'none'})",
                     "met": len(won) >= need})
    avg = benchmark_table(results, protocol=per_agent, reduce="best_of_k").loc[model, "avg"]
    rows.append({"goal": "best-of-K per agent average <= "
                         f"{avg_target[0]:.2f}/{avg_target[1]:.2f} m",
                 "measured": f"{avg[0]:.3f}/{avg[1]:.3f}",
                 "met": bool(avg[0] <= avg_target[0] and avg[1] <= avg_target[1])})
    for protocol in (per_agent, per_window):
        mean = benchmark_table(results, protocol=protocol, reduce="mean_of_k").loc[model, "avg"]
        cv = benchmark_table(results, protocol=protocol, reduce="best_of_k").loc["cv", "avg"]
        rows.append({"goal": f"mean-of-K average below deterministic cv ({protocol} protocol)",
                     "measured": f"{mean[0]:.3f}/{mean[1]:.3f} vs {cv[0]:.3f}/{cv[1]:.3f}",
                     "met": _below(mean, cv)})
    return pd.DataFrame(rows)


def format_cells(table: pd.DataFrame, *, digits: int = 2) -> pd.DataFrame:
    """Cells as text: 'ADE/FDE' pairs and NLLs rounded to ``digits``; '' where missing."""
    def fmt(c):
        if c is None or (isinstance(c, float) and not np.isfinite(c)):
            return ""
        if isinstance(c, tuple):
            return f"{c[0]:.{digits}f}/{c[1]:.{digits}f}"
        return f"{c:.{digits}f}"

    return table.map(fmt)


def published_table(results: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """crowdkit.prediction.published beside our five-benchmark average on the same counting."""
    from crowdkit.prediction.published import PUBLISHED

    rows = []
    for p in PUBLISHED:
        protocol, method, reduce = p.ours
        table = benchmark_table(results, protocol=protocol, reduce=reduce)
        ours = table.loc[method, "avg"] if method in table.index and "avg" in table else None
        rows.append({"published": p.method, "counting": f"best of {p.k} per {p.counting}",
                     "published avg": p.average,
                     "ours": method, "ours avg": ours, "protocol difference": p.difference,
                     "source": p.source, "checked": p.checked})
    return pd.DataFrame(rows)
