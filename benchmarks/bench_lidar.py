"""LiDAR ray casting, blind-spot grid and robot-in-the-crowd sensing: throughput on one core.

    python benchmarks/bench_lidar.py

Compares, on the same scene (720 rays, 50 bodies of radius 0.25 m within range) and in the
same run:

- a per-body Python loop, numpy over the rays (how the reference casts: one
  ``intersect_circle_lines`` call per pedestrian), written here as the baseline;
- a numpy broadcast over rays x bodies (written here, to justify the numba kernel);
- ``crowdkit.sensing.lidar_scan`` (numba, angular culling), per call and batched as in
  ``sense_crowd``.

Then ``blind_spot_grid`` at 8 cells/m on a 16 m x 16 m window against the reference's 1 %
sampling (numpy), and ``sense_crowd_each`` over every robot of HERMES runs.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.grid import Grid  # noqa: E402
from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.sensing import (  # noqa: E402
    blind_spot_grid,
    lidar as _lidar,  # noqa: E402
    lidar_scan,
    sense_crowd_each,
    window_grid,
)

N_RAYS, R, RMIN, RMAX = 720, 0.25, 0.05, 8.0


def per_body_loop(origin, heading, centers):
    """Baseline: for each body, all rays at once (numpy); keep the nearest entry per ray."""
    th = heading - np.pi + np.arange(N_RAYS) * (2 * np.pi / N_RAYS)
    ux, uy = np.cos(th), np.sin(th)
    ranges = np.full(N_RAYS, np.inf)
    kind = np.full(N_RAYS, -1)
    alone = np.zeros(len(centers), dtype=np.int64)
    for i, (cx, cy) in enumerate(centers):
        wx, wy = cx - origin[0], cy - origin[1]
        b = ux * wx + uy * wy
        cc = wx * wx + wy * wy - R * R
        disc = b * b - cc
        ok = (disc > 0) & (b > 0) & (cc > 0)
        t1 = np.where(ok, b - np.sqrt(np.where(ok, disc, 0.0)), np.inf)
        ok &= (t1 >= RMIN) & (t1 <= RMAX)
        alone[i] = ok.sum()
        closer = ok & (t1 < ranges)
        ranges[closer] = t1[closer]
        kind[closer] = i
    ranges[kind < 0] = RMAX
    return ranges, kind, alone


def broadcast(origin, heading, centers):
    """Rays x bodies in one numpy broadcast."""
    th = heading - np.pi + np.arange(N_RAYS) * (2 * np.pi / N_RAYS)
    u = np.stack((np.cos(th), np.sin(th)), axis=1)
    w = centers - origin
    b = u @ w.T
    cc = (w * w).sum(1) - R * R
    disc = b * b - cc
    ok = (disc > 0) & (b > 0) & (cc > 0)
    t1 = b - np.sqrt(np.where(ok, disc, 0.0))
    ok &= (t1 >= RMIN) & (t1 <= RMAX)
    t1 = np.where(ok, t1, np.inf)
    kind = t1.argmin(1)
    ranges = t1[np.arange(N_RAYS), kind]
    kind = np.where(np.isfinite(ranges), kind, -1)
    return np.where(kind < 0, RMAX, ranges), kind, ok.sum(0)


def sampled_blind_spot(scan, grid):
    """The reference's blind-spot fill, vectorised: samples at 1 % of 8 m along each ray."""
    seen = np.zeros(grid.shape, bool)
    t = np.arange(0.0, 8.0, 0.08)
    d = np.stack((np.cos(scan.angles), np.sin(scan.angles)), 1)
    t = np.where(t[None, :] < scan.ranges[:, None], t[None, :], np.nan)
    pts = scan.origin + t[..., None] * d[:, None, :]
    pts = pts[np.isfinite(pts[..., 0])]
    iy, ix, inside = grid.cell_of(pts)
    seen[iy[inside], ix[inside]] = True
    return ~seen


def rate(fn, *, min_s=0.6):
    """Calls per second of fn(), over at least min_s seconds (after one warm-up call)."""
    fn()
    n, t0 = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        dt = time.perf_counter() - t0
        if dt >= min_s:
            return n / dt


def scene(seed=0, n=50):
    rng = np.random.default_rng(seed)
    rho = rng.uniform(0.6, 7.5, n)  # all within range
    phi = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack((rho * np.cos(phi), rho * np.sin(phi)))


def main() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs (pinned to 1), python {platform.python_version()}, "
          f"numpy {np.__version__}")
    origin, heading = np.array([0.0, 0.0]), 0.3
    centers = scene()
    ref = per_body_loop(origin, heading, centers)
    s = lidar_scan(origin=origin, heading=heading, centers=centers)
    bc = broadcast(origin, heading, centers)
    for name, (rng_, kind, alone) in (("broadcast", bc),
                                      ("lidar_scan", (s.ranges, s.hit_kind, s.alone_hits))):
        assert np.allclose(rng_, ref[0], atol=1e-9) and (kind == ref[1]).all() \
            and (alone == ref[2]).all(), name

    # batched as sense_crowd does: 200 frames of 50 bodies in one kernel call
    F = 200
    frames = [scene(seed=k) for k in range(F)]
    cen = np.concatenate(frames)
    off = np.arange(F + 1) * 50

    def batched():
        _lidar.cast(origins=np.zeros((F, 2)), headings=np.full(F, heading), circ_off=off,
                    centers=cen, radii=np.full(len(cen), R), owners=np.arange(len(cen)),
                    n_bodies=len(cen), segments=np.zeros((0, 4)), n_rays=N_RAYS,
                    fov_deg=360.0, range_min=RMIN, range_max=RMAX, exit_in_range=False,
                    store=False)

    rows = [
        ("per-body Python loop (baseline)", rate(lambda: per_body_loop(origin, heading, centers))),
        ("numpy broadcast rays x bodies", rate(lambda: broadcast(origin, heading, centers))),
        ("lidar_scan (numba), one call per scan",
         rate(lambda: lidar_scan(origin=origin, heading=heading, centers=centers))),
        ("lidar_scan kernel, 200 scans per call", F * rate(batched)),
    ]
    base = rows[0][1]
    print(f"\nscan: {N_RAYS} rays, 50 bodies (r = {R} m) within {RMAX} m")
    print(f"{'implementation':44s} {'scans/s':>12s} {'x baseline':>11s}")
    for name, r in rows:
        print(f"{name:44s} {r:12,.0f} {r / base:11.1f}")

    grid = window_grid(origin=origin, half_size_m=8.0, cells_per_m=8.0)
    g2 = Grid.around(x_min_m=-8, y_min_m=-8, x_max_m=8, y_max_m=8)
    exact = rate(lambda: blind_spot_grid(scan=s, grid=grid))
    samp = rate(lambda: sampled_blind_spot(s, g2))
    b_exact, b_samp = blind_spot_grid(scan=s, grid=g2), sampled_blind_spot(s, g2)
    print(f"\nblind spot, {grid.nx} x {grid.ny} cells (8 cells/m), one 720-ray scan")
    print(f"{'implementation':44s} {'us/scan':>12s} {'visible cells':>14s}")
    print(f"{'1 % sampling, numpy (reference rule)':44s} {1e6 / samp:12.1f} {(~b_samp).sum():14d}")
    print(f"{'blind_spot_grid (exact traversal, numba)':44s} {1e6 / exact:12.1f} "
          f"{(~b_exact).sum():14d}")

    print("\nsense_crowd_each: every pedestrian in turn replaced by the robot "
          "(only_in_range=True)")
    print(f"{'recording':50s} {'body':>6s} {'robots':>7s} {'robot-frames':>13s} "
          f"{'rows':>10s} {'s':>7s} {'us/robot-frame':>15s}")
    for rel, body in (("hermes/corridor_bidirectional/bo-360-050-050.txt", "circle"),
                      ("hermes/corridor_bidirectional/bo-360-050-050.txt", "legs"),
                      ("hermes/corridor_bidirectional/bo-360-160-160.txt", "circle")):
        traj = read_trajectories(ROOT / "datasets" / rel, format="hermes_txt")
        t0 = time.perf_counter()
        out = sense_crowd_each(traj, body=body, only_in_range=True)
        dt = time.perf_counter() - t0
        n_rf = len(traj)  # each sample of each agent is one robot-frame
        print(f"{rel:50s} {body:>6s} {traj['agent_id'].nunique():7d} {n_rf:13,d} "
              f"{len(out):10,d} {dt:7.2f} {1e6 * dt / n_rf:15.1f}")

if __name__ == "__main__":
    main()
