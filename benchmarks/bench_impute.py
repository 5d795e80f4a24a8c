"""Imputation time per robot-frame (D4.3 Algorithm 1), ours vs the reference design, one core.

Scene: real HERMES bi-directional frames (bo-360-160-160, test part = last 30 % of frames): a
pedestrian is replaced by the robot, the others are ray-cast with crowdkit.sensing (720 rays,
8 m), the blind-spot map is computed on the window of the impute stage (crowdkit.imputation.
protocol: 8.5 m around the robot at 8 cells/m, clipped to the recording's bounding box) and kept
on its walkable floor (cells within 0.5 m of a training-split position; without it the blind
space behind the absent walls would be filled too), tie histograms are learned on the first
70 % of frames and communities come from the strong ties.
Only the imputation itself is timed (territories + q(x) + sampling); inputs are prepared first.

Baseline, the reference design, written here: a full-grid Gaussian kernel per agent for the
territories, a polar->Cartesian conversion of the histogram (scipy map_coordinates, order 2) over
the whole map per agent and per kind, and per try a whole-map cumsum, a 17x17 local maximum, the
distance rejection, and a whole-map conversion for each accepted agent; 12 tries.

    python benchmarks/bench_impute.py [--robot-frames 20]
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")   # one core

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.ndimage import map_coordinates  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.imputation.protocol import ProtocolParams, calibrate  # noqa: E402
from crowdkit.imputation.sampling import ImputationParams, impute_crowd  # noqa: E402
from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.sensing.blindspot import blind_spot_grid, window_grid  # noqa: E402
from crowdkit.sensing.lidar import lidar_scan  # noqa: E402
from crowdkit.ties.communities import find_communities, strong_pairs  # noqa: E402
from crowdkit.ties.histogram import learn_histograms  # noqa: E402
from crowdkit.ties.ties import compute_ties  # noqa: E402

DATA = ROOT / "datasets" / "hermes" / "corridor_bidirectional" / "bo-360-160-160.txt"


def prepare(n_robot_frames: int):
    df = read_trajectories(DATA, format="hermes_txt")
    frames = np.sort(df["frame"].unique())
    n_train = int(round(0.7 * frames.size))
    hist = learn_histograms(df[df["frame"].isin(frames[:n_train])], train_fraction=1.0)
    protocol = ProtocolParams()
    calib = calibrate(df, frames[:n_train], protocol=protocol, body_radius_m=0.25)
    test_ids = np.sort(df["agent_id"].unique())
    test_ids = test_ids[int(0.7 * test_ids.size):]
    picks = frames[n_train:][::16][:max(1, n_robot_frames // 2)]
    cases = []
    for f in picks:
        fr = df[df["frame"] == f]
        ids, xy = fr["agent_id"].to_numpy(), fr[["x", "y"]].to_numpy()
        v = np.nan_to_num(fr[["vx", "vy"]].to_numpy())
        ties = compute_ties(df[df["frame"].between(f - 32, f)], frames=[f])
        com = find_communities(agent_ids=ids, strong_pairs=strong_pairs(ties, frame=f))
        for r in np.flatnonzero(np.isin(ids, test_ids))[:2]:
            others = np.delete(np.arange(ids.size), r)
            scan = lidar_scan(origin=xy[r], heading=float(np.arctan2(v[r, 1], v[r, 0])),
                              centers=xy[others])
            seen = np.bincount(scan.hit_kind[scan.hit_kind >= 0], minlength=others.size) > 0
            grid = window_grid(origin=xy[r], half_size_m=protocol.window_half_m,
                               cells_per_m=protocol.cells_per_m, clip_to=calib.scene)
            det = others[seen]
            blind = blind_spot_grid(scan=scan, grid=grid) & calib.floor.on(grid)
            cases.append(dict(grid=grid, blind=blind,
                              robot_xy=xy[r], robot_v=v[r], agents_xy=xy[det], agents_v=v[det],
                              community=com[det], robot_community=int(com[r])))
    return hist, cases[:n_robot_frames]


# ----------------------------------------------------------------- the reference design
def _polar_to_grid(pdf, X, Y, xy, heading):
    """The histogram of one agent over the whole map (map_coordinates, order 2, pad 1)."""
    dx, dy = X - xy[0], Y - xy[1]
    rho = np.hypot(dx, dy)
    th = np.mod(np.arctan2(dy, dx) - heading + np.pi, 2 * np.pi) - np.pi
    coords = np.stack([rho / 0.25 - 0.5, (th + np.pi) / np.deg2rad(10) - 0.5])
    out = map_coordinates(pdf, coords, order=2, mode="nearest")
    out[rho >= 5.0] = 1.0
    return out


def _agent_factor(strong, absent, X, Y, xy, v, com, labels):
    h = float(np.arctan2(v[1], v[0]))
    return np.where(labels == com, _polar_to_grid(strong, X, Y, xy, h),
                    _polar_to_grid(absent, X, Y, xy, h))


def reference_impute(case, strong, absent, rng, n_tries=12):
    grid = case["grid"]
    X, Y = grid.centers()
    xy = np.vstack([case["robot_xy"], case["agents_xy"]])
    v = np.vstack([case["robot_v"], case["agents_v"]])
    com = np.concatenate([[case["robot_community"]], case["community"]])
    labels_u = np.unique(com)
    score = np.zeros((labels_u.size,) + grid.shape)
    for p, u, c in zip(xy, v, com):        # one full-grid Gaussian per agent
        s = np.hypot(*u)
        e = u / s if s > 0 else np.array([1.0, 0.0])
        par = (X - p[0]) * e[0] + (Y - p[1]) * e[1]
        per = -(X - p[0]) * e[1] + (Y - p[1]) * e[0]
        score[np.searchsorted(labels_u, c)] += np.exp(-0.5 * (par ** 2 / (s / 5 + 0.1) ** 2
                                                              + per ** 2 / 0.01))
    lab_idx = np.argmax(score, axis=0)
    labels = labels_u[lab_idx]
    vk = np.array([v[com == c].mean(0) for c in labels_u])
    q = case["blind"].astype(float)
    for p, u, c in zip(xy, v, com):
        q *= _agent_factor(strong, absent, X, Y, p, u, c, labels)
    pts = list(xy)
    for _ in range(n_tries):
        cdf = np.cumsum(q.ravel())
        k = min(int(np.searchsorted(cdf, rng.random() * cdf[-1])), cdf.size - 1)
        iy, ix = divmod(k, grid.nx)
        win = q[max(iy - 8, 0):iy + 9, max(ix - 8, 0):ix + 9]
        jy, jx = np.unravel_index(np.argmax(win), win.shape)
        if win[jy, jx] > q[iy, ix]:
            iy, ix = max(iy - 8, 0) + jy, max(ix - 8, 0) + jx
        s = np.array([X[iy, ix], Y[iy, ix]])
        d = np.hypot(*(np.asarray(pts) - s).T).min()
        if d < 0.7 or d > 5.0:
            continue
        c = labels[iy, ix]
        q *= _agent_factor(strong, absent, X, Y, s, vk[lab_idx[iy, ix]], c, labels)
        pts.append(s)
    return np.asarray(pts[len(xy):])


# ----------------------------------------------------------------- timing
def _time(fn, cases, repeat=3):
    per = []
    for case in cases:
        fn(case)                                            # warm-up
        best = np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn(case)
            best = min(best, time.perf_counter() - t0)
        per.append(best)
    return 1e3 * np.asarray(per)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robot-frames", type=int, default=20)
    args = ap.parse_args()
    hist, cases = prepare(args.robot_frames)
    strong, absent = hist.pdf("strong"), hist.pdf("absent")

    def ours(params):
        def run(c):
            return impute_crowd(**c, histograms=hist, params=params, seed=0)
        return run

    ref_opts = dict(stop_rule="n_tries", n_tries=12, rejection="distance", draw_region="grid",
                    r_s_m=1.0)
    rows = [
        ("ours, D4.3 rule (eps_s), H=1", ours(ImputationParams(n_hypotheses=1))),
        ("ours, D4.3 rule (eps_s), H=5", ours(ImputationParams(n_hypotheses=5))),
        ("ours, reference options (12 tries), H=1", ours(ImputationParams(n_hypotheses=1, **ref_opts))),
        ("reference design (12 tries), H=1",
         lambda c: reference_impute(c, strong, absent, np.random.default_rng(0))),
    ]
    n_det = np.array([len(c["agents_xy"]) for c in cases])
    n_imp = {k: np.mean([sum(len(h.positions) for h in impute_crowd(**c, histograms=hist,
                          params=ImputationParams(n_hypotheses=1, **o), seed=0)) for c in cases])
             for k, o in (("eps_s", {}), ("12 tries", ref_opts))}
    blind = np.array([c["blind"].mean() for c in cases])
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs (timed on one thread), Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"scene: {DATA.name}, {len(cases)} robot-frames, grid {cases[0]['grid'].shape} at "
          f"8 cells/m, detected agents {n_det.min()}-{n_det.max()} (mean {n_det.mean():.1f}), "
          f"blind fraction {blind.mean():.2f}; virtual agents per hypothesis: "
          f"{n_imp['eps_s']:.1f} (eps_s rule), {n_imp['12 tries']:.1f} (12 tries)")
    print(f"{'method':44s} {'median ms':>10s} {'p90 ms':>8s} {'max ms':>8s}")
    base = None
    for name, fn in rows:
        t = _time(fn, cases)
        base = np.median(t) if name.startswith("reference") else base
        print(f"{name:44s} {np.median(t):10.2f} {np.percentile(t, 90):8.2f} {t.max():8.2f}")
    t_ours = _time(rows[2][1], cases)
    print(f"speed-up, same work (12 tries, H=1): {base / np.median(t_ours):.1f}x; "
          f"goal: < 20 ms per robot-frame for H=1")


if __name__ == "__main__":
    main()
