"""Console program mirroring UMANS's: ``python -m crowdkit.sim -i scenario.xml -o outdir``."""

from __future__ import annotations

import argparse
import sys
import time
import warnings

from crowdkit.errors import CrowdkitError
from crowdkit.sim.output import write_parquet, write_umans_csv
from crowdkit.sim.scenario import UmansFileWarning, load_scenario


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m crowdkit.sim", description=__doc__)
    ap.add_argument("-i", "--input", required=True, help="scenario XML (UMANS format)")
    ap.add_argument("-o", "--output", help="output folder (created if missing)")
    ap.add_argument("-t", "--threads", type=int, default=1, help="threads for the numba kernels")
    ap.add_argument("--format", choices=("csv", "parquet"), default="csv")
    ap.add_argument("--with-direction", action="store_true", help="CSV columns t,x,y,dir_x,dir_y")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--umans-bugs", action="store_true", help="reproduce UMANS's known bugs")
    ap.add_argument("--symmetry-breaking", type=float, default=None, metavar="MPS",
                    help="ε of the symmetry-breaking velocity draw in m/s (default 0.01, "
                         "0 with --umans-bugs; not in UMANS)")
    ap.add_argument("--prevent-overlaps", action="store_true",
                    help="project velocities so no new agent overlap arises (not in UMANS)")
    ns = ap.parse_args(argv)
    with warnings.catch_warnings():  # e.g. a UMANS file that is not well-formed XML
        warnings.simplefilter("always", UmansFileWarning)
        warnings.showwarning = lambda message, *_a, **_k: print(f"warning: {message}", file=sys.stderr)
        return _run(ns)


def _run(ns: argparse.Namespace) -> int:
    try:
        t0 = time.perf_counter()
        sim = load_scenario(ns.input, seed=ns.seed, threads=ns.threads, umans_bugs=ns.umans_bugs,
                            prevent_overlaps=ns.prevent_overlaps,
                            symmetry_breaking_mps=ns.symmetry_breaking)
        res = sim.run()
        print(f"Time simulated: {sim.time:g} seconds.")
        print(f"Computation time used: {res.metrics['wall_time_s']:.3f} seconds "
              f"(total {time.perf_counter() - t0:.3f}).")
        if ns.output:
            if ns.format == "csv":
                files = write_umans_csv(res.trajectories, out_dir=ns.output,
                                        with_direction=ns.with_direction)
                print(f"Wrote {len(files)} CSV files to {ns.output}")
            else:
                from pathlib import Path

                p = write_parquet(res.trajectories.drop(columns=["dir_x", "dir_y"]),
                                  path=Path(ns.output) / f"{sim.scenario.name}.parquet")
                print(f"Wrote {p}")
    except CrowdkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
