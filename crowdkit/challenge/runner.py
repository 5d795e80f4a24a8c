"""Running the grid: every scenario × controller, serially or in a process pool.

Results depend only on each episode's seed, not on the number of workers; the robot-free
baseline of a scenario is simulated once for all its controllers.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from crowdkit.challenge.controllers import Controller
from crowdkit.challenge.episode import RobotFreeCrowd, run_scenario
from crowdkit.challenge.recording import write_episode
from crowdkit.challenge.scenarios import ChallengeGrid, EpisodeSpec, build_scenario
from crowdkit.errors import InputError


def episode_id(spec: EpisodeSpec, controller: Controller) -> str:
    return f"{spec.id}__{controller.name}"


def _run_spec(spec: EpisodeSpec, controllers: Sequence[Controller], out_dir: str | None,
              lidar_every: int, end_on_collision: bool, sensor=None, on_episode=None) -> list[dict]:
    """Every controller in one scenario; the robot-free baseline is simulated once for all."""
    t0 = time.perf_counter()
    sc = build_scenario(spec)
    base = RobotFreeCrowd(sc, spec.seed) if sc.crowd_reacts else None
    t_base = time.perf_counter() - t0
    rows = []
    for controller in controllers:
        t0 = time.perf_counter()
        ep = run_scenario(sc, controller, seed=spec.seed, lidar_every=lidar_every,
                          end_on_collision=end_on_collision, baseline=base, sensor=sensor)
        eid = episode_id(spec, controller)
        if out_dir is not None:
            write_episode(ep, Path(out_dir), eid)
        row = {"episode": eid, "scenario": spec.id, "controller": controller.name,
               "layout": spec.layout, "flow": spec.flow, "density_ppm2": spec.density_ppm2,
               "seed": spec.seed, "policy": spec.policy, "crowd_reacts": spec.crowd_reacts}
        row.update(ep.metrics)
        row["wall_time_s"] = time.perf_counter() - t0 + t_base / len(controllers)
        rows.append(row)
        if on_episode is not None:
            on_episode()
    return rows


def run_grid(grid: ChallengeGrid | Sequence[EpisodeSpec], controllers: Sequence[Controller] |
             Mapping[str, Controller], *, workers: int = 1, out_dir: str | Path | None = None,
             lidar_every: int = 0, mp_context: str = "spawn", end_on_collision: bool = True,
             sensor=None, on_episode=None) -> pd.DataFrame:
    """Every scenario × controller; one row of metrics per episode, sorted by episode id.

    ``out_dir``: one canonical Parquet per episode (``<scenario>__<controller>.parquet``, plus
    ``.lidar.npz`` with ``lidar_every``, scanned with ``sensor``); ``on_episode()`` is called
    after each episode (a progress bar; per scenario with workers). ``workers`` > 1 runs
    scenarios in a process pool (``mp_context`` "spawn" or "forkserver"; fork is unsafe with
    OpenMP); results depend only on each episode's seed, not on ``workers``. ``wall_time_s`` is
    the only column that varies between runs.
    """
    specs = grid.episodes() if isinstance(grid, ChallengeGrid) else tuple(grid)
    ctrls = list(controllers.values()) if isinstance(controllers, Mapping) else list(controllers)
    if not specs or not ctrls:
        raise InputError("run_grid needs at least one scenario and one controller")
    for c in ctrls:
        if not isinstance(c, Controller):
            raise InputError(f"controllers must be crowdkit.challenge Controllers, got {c!r}")
    if len({c.name for c in ctrls}) != len(ctrls):
        raise InputError("controllers must have distinct names")
    if not (isinstance(workers, int) and workers >= 1):
        raise InputError(f"workers must be an integer ≥ 1, got {workers!r}")
    if out_dir is not None:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        out_dir = str(out_dir)
    if workers == 1:
        rows = [r for s in specs
                for r in _run_spec(s, ctrls, out_dir, lidar_every, end_on_collision, sensor,
                                   on_episode)]
    else:
        # no "fork": the simulator's numba kernels run on GNU OpenMP, which aborts a forked child
        if mp_context not in ("spawn", "forkserver"):
            raise InputError(f"mp_context must be 'spawn' or 'forkserver', got {mp_context!r}")
        with cf.ProcessPoolExecutor(max_workers=workers,
                                    mp_context=mp.get_context(mp_context)) as pool:
            # the likely longest first (layouts with walls, then the densest), so that no worker
            # is left with a corridor scenario at the end
            first = sorted(specs, key=lambda s: (s.layout == "open", -s.density_ppm2))
            futs = [pool.submit(_run_spec, s, ctrls, out_dir, lidar_every, end_on_collision,
                                sensor) for s in first]
            for _ in cf.as_completed(futs):
                if on_episode is not None:
                    for _ in ctrls:
                        on_episode()
            rows = [r for f in futs for r in f.result()]
    return pd.DataFrame(rows).sort_values("episode", kind="stable").reset_index(drop=True)
