"""Outcome rates of controller variants on held-out seeds of the default challenge grid (the
grid's own seeds are 0..19; the shipped DWA and SF parameters were chosen on seeds 100-107):

    python benchmarks/tune_controllers.py --seeds 100-107 straight dwa dwa:people_horizon_s=3.0 \\
        sf sf:relaxation_s=0.5,strength_mps2=4.0

A variant is ``name[:param=value,...]`` (parameters of crowdkit.challenge.CONTROLLERS[name]).
Prints success / collision / obstacle collision / timeout per variant, overall and per layout.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from crowdkit.challenge import ChallengeGrid, make_controller, run_grid  # noqa: E402


def variant(text: str):
    """``name:k=v,...`` → a controller named after the text."""
    name, _, kv = text.partition(":")
    params = {}
    for item in filter(None, kv.split(",")):
        k, _, v = item.partition("=")
        params[k] = {"true": True, "false": False}.get(v.lower(), v)
        for kind in (int, float):
            try:
                params[k] = kind(v)
                break
            except ValueError:
                pass
    return dataclasses.replace(make_controller(name, **params), name=text)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("variants", nargs="+")
    ap.add_argument("--seeds", default="100-107", help="first-last seed (inclusive)")
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    args = ap.parse_args()
    lo, hi = (int(x) for x in args.seeds.split("-"))
    specs = ChallengeGrid(seeds=tuple(range(lo, hi + 1))).episodes()
    t0 = time.perf_counter()
    tab = run_grid(specs, [variant(v) for v in args.variants], workers=args.workers)
    tab = pd.concat([tab, tab.assign(layout="all")])
    rates = tab.groupby(["layout", "controller"], sort=False)[
        ["success", "collision", "obstacle_collision", "timeout"]].mean()
    rates.insert(0, "n", tab.groupby(["layout", "controller"], sort=False).size())
    print(f"seeds {lo}-{hi}, 16 cells, {time.perf_counter() - t0:.0f} s")
    print(rates.to_string(float_format="{:.3f}".format))


if __name__ == "__main__":
    main()
