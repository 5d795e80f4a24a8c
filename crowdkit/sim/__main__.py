"""Console program mirroring UMANS's: ``python -m crowdkit.sim -i scenario.xml -o outdir``.

The input is checked before anything is simulated: ``-i`` must be a regular file, ``-o`` a
folder (created if missing), included files must lie in the scenario's folder tree (unless
``--allow-outside-includes``); a run is capped at ``--max-steps`` steps (default
``crowdkit.sim.model.MAX_STEPS``), with a warning when the cap cuts it and a progress bar on a
terminal; a scenario without agents is warned about.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

from tqdm.auto import tqdm

from crowdkit.errors import CrowdkitError, ScenarioError
from crowdkit.sim.model import MAX_STEPS
from crowdkit.sim.output import write_parquet, write_umans_csv
from crowdkit.sim.scenario import ScenarioWarning, load_scenario

PROGRESS_MIN_STEPS = 1000  # a bar (on a terminal) for runs of at least this many steps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m crowdkit.sim", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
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
    ap.add_argument("--max-steps", type=int, default=None, metavar="N",
                    help=f"run at most N steps (default {MAX_STEPS}; a scenario without "
                         "end_time runs N)")
    ap.add_argument("--allow-outside-includes", action="store_true",
                    help="let the scenario include files outside its folder tree")
    ns = ap.parse_args(argv)
    with warnings.catch_warnings():  # e.g. a UMANS file that is not well-formed XML
        warnings.simplefilter("always", ScenarioWarning)
        warnings.showwarning = lambda message, *_a, **_k: print(f"warning: {message}",
                                                                file=sys.stderr)
        return _run(ns)


def _check_paths(ns: argparse.Namespace) -> None:
    """-i a regular file, -o a folder (created), before anything is read or simulated."""
    src = Path(ns.input)
    if not src.is_file():
        raise ScenarioError("not a regular file" if src.exists() else "file not found", path=src)
    if ns.output:
        out = Path(ns.output)
        if out.exists() and not out.is_dir():
            raise ScenarioError("-o must be a folder, and this is a file", path=out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ScenarioError(f"-o: cannot create the folder ({exc.strerror or exc})",
                                path=out) from exc


def _run(ns: argparse.Namespace) -> int:
    try:
        t0 = time.perf_counter()
        _check_paths(ns)
        sim = load_scenario(ns.input, seed=ns.seed, threads=ns.threads, umans_bugs=ns.umans_bugs,
                            prevent_overlaps=ns.prevent_overlaps,
                            symmetry_breaking_mps=ns.symmetry_breaking,
                            allow_outside_includes=ns.allow_outside_includes)
        spec = sim.scenario
        if not spec.agents:
            warnings.warn(f"{spec.source}: the scenario has no agents", ScenarioWarning,
                          stacklevel=1)
        n_steps, capped = spec.capped_steps(ns.max_steps)
        if capped:
            warnings.warn(f"{spec.source}: end_time {spec.end_time_s:g} s is more than "
                          f"{n_steps} steps of {spec.dt_s:g} s: running the first {n_steps} "
                          "(--max-steps)", ScenarioWarning, stacklevel=1)
        bar = tqdm(total=n_steps, unit="step", leave=False, mininterval=1.0,
                   disable=n_steps < PROGRESS_MIN_STEPS or not sys.stderr.isatty())
        with bar:
            res = sim.run(n_steps=n_steps, on_step=bar.update)
        print(f"Time simulated: {sim.time:g} seconds.")
        print(f"Computation time used: {res.metrics['wall_time_s']:.3f} seconds "
              f"(total {time.perf_counter() - t0:.3f}).")
        if ns.output:
            if ns.format == "csv":
                files = write_umans_csv(res.trajectories, out_dir=ns.output,
                                        with_direction=ns.with_direction)
                print(f"Wrote {len(files)} CSV files to {ns.output}")
            else:
                p = write_parquet(res.trajectories.drop(columns=["dir_x", "dir_y"]),
                                  path=Path(ns.output) / f"{sim.scenario.name}.parquet")
                print(f"Wrote {p}")
    except CrowdkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
