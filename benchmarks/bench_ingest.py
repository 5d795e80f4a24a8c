"""Ingest throughput: crowdkit.io.read_trajectories versus plain pandas.read_csv, same run.

    python benchmarks/bench_ingest.py [--repeat N]

For every shipped trajectory file, the baseline is the floor any reader pays: one
``pandas.read_csv`` of the same file with its delimiter and comment rules and nothing else (no
validation, no units, no sorting, no velocities, no hash): ``sep=r"\\s+"`` (what PedPy and most
loaders call), and, stricter, the file's own single tab/space separator where it has one
(the C parser's fast mode, which read_trajectories itself uses when it can). For the vsp
splines, whose lines are not a table, the baseline reads the same file with the C parser into 4
columns, ignoring the comment text (``sep=r"\\s+", usecols=range(4)``). Each measurement is the
best of ``--repeat`` runs (default 5), the three alternating. Goal: total read_trajectories time
within 2x of the total read_csv time.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # runnable from a checkout without `pip install -e .`
    sys.path.insert(0, str(ROOT))

from crowdkit.io import read_trajectories  # noqa: E402

DATA = ROOT / "datasets"

# (glob under datasets/, format, extra read_trajectories arguments)
FILES: list[tuple[str, str, dict]] = [
    ("eth/*/obsmat.txt", "eth_obsmat", {}),
    ("ucy/*/obsmat.txt", "eth_obsmat", {}),
    ("ucy/[!a]*/annotation.vsp", "ucy_vsp", {}),  # arxiepiskopi has no homography
    ("eth_ucy_sgan/*/*.txt", "sgan_txt", {}),
    ("hermes/[!j]*/*.txt", "hermes_txt", {}),
    ("hermes/juelich_25fps/traj_UNI_CORR_500_01.txt", "petrack_txt", {"unit": "m"}),
    ("hermes/juelich_25fps/[!t]*.txt", "petrack_txt", {}),
]


def _baseline(path: Path, fmt: str, sep: str = r"\s+") -> pd.DataFrame:
    if fmt == "ucy_vsp":
        return pd.read_csv(path, sep=r"\s+", header=None, usecols=range(4), names=range(4),
                           index_col=False, engine="c", on_bad_lines="skip")
    return pd.read_csv(path, sep=sep, header=None, comment="#", engine="c")


def _exact_separator(path: Path) -> str:
    r"""The file's own single separator (tab or space) when it has one, else r"\s+"."""
    with path.open("rb") as fh:
        for raw in fh:
            line = raw.rstrip(b"\r\n")
            if not line.strip() or line.lstrip().startswith(b"#"):
                continue
            for sep in (b"\t", b" "):
                other = b" " if sep == b"\t" else b"\t"
                if sep in line and other not in line and sep + sep not in line \
                        and not line.startswith(sep):
                    return sep.decode()
            break
    return r"\s+"


def _best(fn: Callable[[], object], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    per_format: dict[str, list[float]] = {}
    for pattern, fmt, kw in FILES:
        for path in sorted(DATA.glob(pattern)):
            rows = len(read_trajectories(path, format=fmt, **kw))  # warm-up, row count
            sep = _exact_separator(path)
            # Alternate the three so that load from other processes hits them alike.
            t_ours = t_base = t_floor = float("inf")
            for _ in range(args.repeat):
                t_ours = min(t_ours, _best(
                    lambda p=path, f=fmt, k=kw: read_trajectories(p, format=f, **k), 1))
                t_base = min(t_base, _best(lambda p=path, f=fmt: _baseline(p, f), 1))
                t_floor = min(t_floor, _best(lambda p=path, f=fmt, s=sep: _baseline(p, f, s), 1))
            acc = per_format.setdefault(fmt, [0, 0, 0, 0.0, 0.0, 0.0])
            for i, v in enumerate((1, path.stat().st_size, rows, t_ours, t_base, t_floor)):
                acc[i] += v

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"{os.cpu_count()} CPUs | python {platform.python_version()} | pandas {pd.__version__}")
    print(f"best of {args.repeat} runs per file\n")
    head = (f"{'format':<12} {'files':>5} {'MB':>7} {'rows':>9} {'ours MB/s':>10} "
            f"{'ours Mrow/s':>11} {'read_csv MB/s':>13} {'ratio':>6} {'exact-sep MB/s':>14} "
            f"{'ratio':>6}")
    print(head)
    print("-" * len(head))

    def line(name, n, size, rows, t_ours, t_base, t_floor):
        print(f"{name:<12} {n:>5} {size / 1e6:>7.2f} {rows:>9} {size / 1e6 / t_ours:>10.1f} "
              f"{rows / 1e6 / t_ours:>11.2f} {size / 1e6 / t_base:>13.1f} "
              f"{t_ours / t_base:>6.2f} {size / 1e6 / t_floor:>14.1f} {t_ours / t_floor:>6.2f}")

    tot = [0, 0, 0, 0.0, 0.0, 0.0]
    for fmt, acc in per_format.items():
        tot = [a + b for a, b in zip(tot, acc)]
        line(fmt, *acc)
    print("-" * len(head))
    line("all", *tot)
    t_ours, t_base, t_floor = tot[3:]
    print(f"\ntotal: read_trajectories {t_ours:.3f} s; read_csv(sep=r'\\s+') {t_base:.3f} s, "
          f"ratio {t_ours / t_base:.2f} (goal <= 2: {'met' if t_ours <= 2 * t_base else 'NOT met'})"
          f"; read_csv(file's exact separator) {t_floor:.3f} s, ratio {t_ours / t_floor:.2f}")


if __name__ == "__main__":
    main()
