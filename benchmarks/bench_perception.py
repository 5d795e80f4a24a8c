"""Benchmark: leg detector + tracker per frame (crowdkit.perception) against a per-detection loop.

    python benchmarks/bench_perception.py [--people 50] [--frames 160]

1. A synthetic crowd of ``--people`` walkers on circles within 8 m of a robot, legs at 40 cm
   (crowdkit.sensing.lidar leg model), 16 Hz, 2 cm range noise and 1 % dropped returns. The
   scans are cast first (not timed); then per frame the vectorised detector and tracker, and
   the same algorithm written as a per-ray / per-segment / per-track Python loop (here, for
   this benchmark). Both must give the same detections and the same track ids. Goal: detector
   + tracker under 2 ms per frame.
2. The real case: the chain of the ``perception`` stage (scan, detector, tracker, ground-truth
   join) for three test robots of HERMES bo-360-090-090.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scipy.optimize import linear_sum_assignment  # noqa: E402

from crowdkit import schema as S  # noqa: E402
from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.perception import (  # noqa: E402
    DetectorParams, PerceptionParams, Tracker, TrackerParams, detect_persons, perceive_robot)
from crowdkit.perception.track import _NO_MATCH, _transition  # noqa: E402
from crowdkit.sensing.lidar import degrade_scan, leg_bodies, lidar_scan  # noqa: E402

DT = 1.0 / 16.0


def crowd_scans(n_people: int, n_frames: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    r = 1.0 + 6.5 * np.sqrt(rng.random(n_people))
    a = rng.uniform(-np.pi, np.pi, n_people)
    w = rng.choice([-1.0, 1.0], n_people) * 1.2 / r      # walking on circles round the robot
    scans = []
    for k in range(n_frames):
        ang = a + w * k * DT
        p = np.column_stack((r * np.cos(ang), r * np.sin(ang)))
        b = leg_bodies(positions=p, headings=ang + np.sign(w) * np.pi / 2,
                       walked_m=np.full(n_people, 1.2 * k * DT))
        s = lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=b.centers, radii=b.radii,
                       owners=b.owners)
        scans.append(degrade_scan(s, range_noise_m=0.02, dropout=0.01, rng=rng))
    return scans


# ------------------------------------------------------------------ the per-detection loop


def loop_detect(scan, prm: DetectorParams):
    """The detector of crowdkit.perception.detect, ray by ray and segment by segment."""
    n = scan.ranges.size
    step = float(scan.angles[1] - scan.angles[0])
    o = scan.origin
    rets = [k for k in range(n) if scan.range_min <= scan.ranges[k] < scan.range_max]
    if not rets:
        return np.zeros((0, 2))
    pts = {k: (o[0] + scan.ranges[k] * math.cos(scan.angles[k]),
               o[1] + scan.ranges[k] * math.sin(scan.angles[k])) for k in rets}
    link = []
    for q in range(len(rets)):
        k, k2 = rets[q], rets[(q + 1) % len(rets)]
        gap = (k2 - k) % n - 1
        link.append(gap <= prm.max_gap_rays and math.dist(pts[k], pts[k2]) <= prm.jump_m)
    if len(rets) == 1 or all(link):
        link[-1] = False
    start = next(q for q in range(len(rets)) if not link[q]) + 1
    segs, cur = [], []
    for m in range(len(rets)):
        q = (start + m) % len(rets)
        cur.append(rets[q])
        if not link[q]:
            segs.append(cur)
            cur = []
    if cur:
        segs.append(cur)
    legs, wide = [], []
    for seg in segs:
        width = math.dist(pts[seg[0]], pts[seg[-1]])
        cs = sum(math.cos(scan.angles[k]) for k in seg)
        sn = sum(math.sin(scan.angles[k]) for k in seg)
        th = math.atan2(sn, cs)
        rho = 0.0
        for k in seg:
            d = scan.angles[k] - th
            rk = scan.ranges[k]
            rho += rk * math.cos(d) + math.sqrt(max(prm.leg_radius_m ** 2 - (rk * math.sin(d)) ** 2, 0))
        rho /= len(seg)
        c = (o[0] + rho * math.cos(th), o[1] + rho * math.sin(th))
        exp = 2 * math.asin(min(prm.leg_radius_m / max(rho, prm.leg_radius_m), 1)) / step
        conf = min(len(seg) / max(exp, 1), 1)
        if width <= prm.max_leg_width_m:
            legs.append((c, conf))
        elif width <= prm.max_person_width_m:
            wide.append((c, prm.wide_segment_weight))
    out, used = [], [False] * len(legs)
    nn = []
    for i, (ci, _) in enumerate(legs):
        best, bd = -1, math.inf
        for j, (cj, _) in enumerate(legs):
            if i != j and math.dist(ci, cj) < bd:
                best, bd = j, math.dist(ci, cj)
        nn.append((best, bd))
    for i in range(len(legs)):
        j, d = nn[i]
        if j > i and nn[j][0] == i and d <= prm.max_leg_pair_m:
            used[i] = used[j] = True
            out.append((((legs[i][0][0] + legs[j][0][0]) / 2, (legs[i][0][1] + legs[j][0][1]) / 2),
                        (legs[i][1] + legs[j][1]) / 2))
    if prm.single_legs:
        out += [(c, prm.single_leg_weight * cf) for (c, cf), u in zip(legs, used) if not u]
    out += wide
    return np.array([c for c, cf in out if cf >= prm.min_confidence]).reshape(-1, 2)


class LoopTracker:
    """The tracker of crowdkit.perception.track, one Kalman filter per track in a Python loop."""

    def __init__(self, p: TrackerParams):
        self.p, self.tracks, self.next_id = p, [], 0
        self.P0 = np.diag([p.measurement_sigma_m ** 2] * 2 + [p.init_speed_sigma_mps ** 2] * 2
                          + [p.init_accel_sigma_mps2 ** 2] * 2)
        self.H = np.eye(2, 6)

    def step(self, z, dt):
        p = self.p
        F, Q = _transition(dt)
        for t in self.tracks:
            t["s"] = F @ t["s"]
            t["P"] = F @ t["P"] @ F.T + p.jerk_psd_m2_s5 * Q
        n, m = len(self.tracks), len(z)
        cost = np.full((n, m), _NO_MATCH)
        cache = {}
        for i, t in enumerate(self.tracks):
            S_ = self.H @ t["P"] @ self.H.T + p.measurement_sigma_m ** 2 * np.eye(2)
            Si = np.linalg.inv(S_)
            for j in range(m):
                y = z[j] - t["s"][:2]
                d2 = float(y @ Si @ y)
                if d2 <= p.gate_chi2:
                    cost[i, j] = d2 + math.log(np.linalg.det(S_))
                cache[i, j] = (y, Si)
        det_of = [-1] * n
        if n and m:
            for i, j in zip(*linear_sum_assignment(cost)):
                if cost[i, j] < _NO_MATCH:
                    det_of[i] = j
        for i, t in enumerate(self.tracks):
            j = det_of[i]
            if j >= 0:
                y, Si = cache[i, j]
                K = t["P"] @ self.H.T @ Si
                t["s"] = t["s"] + K @ y
                P = t["P"] - K @ self.H @ t["P"]
                t["P"] = 0.5 * (P + P.T)
                t["hits"] += 1
                t["misses"] = 0
            else:
                t["misses"] += 1
            t["confirmed"] |= t["hits"] >= p.birth_hits
        keep = [(t, j) for t, j in zip(self.tracks, det_of)
                if (t["misses"] < p.death_misses(dt) if t["confirmed"] else t["misses"] == 0)]
        self.tracks = [t for t, _ in keep]
        taken = {j for _, j in keep if j >= 0}
        for j in range(m):
            if j in taken:
                continue
            if any(t["confirmed"] and math.dist(z[j], t["s"][:2]) < p.birth_separation_m
                   for t in self.tracks):
                continue
            s = np.zeros(6)
            s[:2] = z[j]
            self.tracks.append({"s": s, "P": self.P0.copy(), "id": self.next_id, "hits": 1,
                                "misses": 0, "confirmed": p.birth_hits <= 1})
            self.next_id += 1
        return [t["id"] for t in self.tracks if t["confirmed"]]


# ------------------------------------------------------------------ main


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--people", type=int, default=50)
    ap.add_argument("--frames", type=int, default=160)
    args = ap.parse_args()
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, python {platform.python_version()}, numpy {np.__version__}"
          f" (shared machine: timings are indicative)")
    scans = crowd_scans(args.people, args.frames)
    dp, tp = DetectorParams(), TrackerParams()
    detect_persons(scans[0], dp)  # warm-up

    t0 = time.perf_counter()
    dets = [detect_persons(s, dp).xy for s in scans]
    t1 = time.perf_counter()
    tr = Tracker(tp)
    ids_vec = [tr.step(z, dt=DT).ids.tolist() for z in dets]
    t2 = time.perf_counter()
    ldets = [loop_detect(s, dp) for s in scans]
    t3 = time.perf_counter()
    lt = LoopTracker(tp)
    ids_loop = [sorted(lt.step(z, DT)) for z in ldets]
    t4 = time.perf_counter()

    same_det = all(a.shape == b.shape and np.allclose(a, b) for a, b in zip(dets, ldets))
    same_ids = all(sorted(a) == b for a, b in zip(ids_vec, ids_loop))
    nf = len(scans)
    print(f"\nsynthetic crowd: {args.people} people within 8 m, {nf} frames at 16 Hz, "
          f"{np.mean([len(d) for d in dets]):.1f} detections and {len(ids_vec[-1])} confirmed "
          f"tracks in the last frame")
    print(f"{'method':36s} {'detector ms':>12s} {'tracker ms':>11s} {'total ms/frame':>15s}")
    for name, a, b in (("vectorised (crowdkit.perception)", t1 - t0, t2 - t1),
                       ("per-detection Python loop", t3 - t2, t4 - t3)):
        print(f"{name:36s} {1e3 * a / nf:12.3f} {1e3 * b / nf:11.3f} {1e3 * (a + b) / nf:15.3f}")
    print(f"speed-up {(t4 - t2) / (t2 - t0):.1f}x; same detections: {same_det}, same track ids: "
          f"{same_ids}; goal < 2 ms per frame: {'met' if 1e3 * (t2 - t0) / nf < 2 else 'NOT met'}")

    traj = read_trajectories(ROOT / "datasets/hermes/corridor_bidirectional/bo-360-090-090.txt",
                             format="hermes_txt")
    first = traj.groupby(S.AGENT_ID)[S.FRAME].min().sort_values(kind="stable").index.to_numpy()
    robots = first[int(0.7 * first.size):][:3]
    params = PerceptionParams(range_noise_m=0.02, dropout=0.01)
    t0, n = time.perf_counter(), 0
    for rid in robots:
        frames = np.sort(traj.loc[traj[S.AGENT_ID] == rid, S.FRAME].to_numpy())
        perceive_robot(traj, robot_id=int(rid), frames=frames, sensor={"body": "legs"},
                       params=params)
        n += frames.size
    dt = time.perf_counter() - t0
    print(f"\nHERMES bo-360-090-090, {robots.size} test robots, {n} robot-frames: full chain "
          f"(scan + detector + tracker + ground-truth join) {1e3 * dt / n:.2f} ms per frame")


if __name__ == "__main__":
    main()
