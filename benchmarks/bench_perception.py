"""Benchmark: leg detector + tracker per robot-frame (crowdkit.perception), against a baseline.

    python benchmarks/bench_perception.py [--robots 3] [--people 50] [--frames 160] [--rounds 3]
        [--docs]

Two scenes; the scans are cast and degraded first (not timed), as the perception stage does
(2 cm range noise, 1 % dropped returns):

1. HERMES bo-360-090-090: ``--robots`` test robots, every frame of their tracks;
2. a synthetic crowd of ``--people`` walkers on circles within 8 m of the robot, legs at 40 cm,
   ``--frames`` frames at 16 Hz (denser than HERMES).

Timed per robot-frame: the detector, this tracker (joint association, and ``learned`` with
models/affinity/hermes.npz, the main job's), and the baseline tracker on the same detections:
the tracker of commit ``BASELINE`` (D4.3's constant acceleration, before the tracker's rework),
read with ``git show``; outside a git checkout the baseline is this tracker with
``motion_model=ca``. Each is run ``--rounds`` times, interleaved, and the fastest round is kept
(the machine is shared). Goal: detector + tracker under 2 ms per robot-frame (``< 2 ms``: joint
association; ``lrn < 2 ms``: learned, the main job's). ``--docs`` writes the printout into
docs/perception.md's section ``bench_perception``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit import schema as S  # noqa: E402
from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.perception import (  # noqa: E402
    DetectorParams,
    PerceptionParams,
    Tracker,
    TrackerParams,
    detect_persons,
)
from crowdkit.perception.chain import perceived_scan, perception_schedule  # noqa: E402
from crowdkit.perception.detect import SINGLE  # noqa: E402
from crowdkit.sensing.lidar import degrade_scan, leg_bodies, lidar_scan  # noqa: E402
from crowdkit.sensing.robot import LidarSensor, sense_crowd  # noqa: E402

DT = 1.0 / 16.0
BASELINE = "e99ecb0"


def hermes_scans(n_robots: int, params: PerceptionParams):
    """Per robot: (times, degraded scans) of its frames, as the perception stage perceives them."""
    traj = read_trajectories(ROOT / "datasets/hermes/corridor_bidirectional/bo-360-090-090.txt",
                             format="hermes_txt")
    out = []
    for rid, frames in perception_schedule(traj, robots="test", test_fraction=0.3)[:n_robots]:
        _, scans = sense_crowd(traj, robot_id=rid, frames=frames, return_scans=True,
                               **LidarSensor().sense_kwargs())
        t_of = traj.drop_duplicates(S.FRAME).set_index(S.FRAME)[S.T]
        fr = [f for f in frames if f in scans]
        out.append((t_of.loc[fr].to_numpy(float),
                    [perceived_scan(scans[f], params, seed=0, robot_id=rid, frame=f) for f in fr]))
    return out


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
    return [(np.arange(n_frames) * DT, scans)]


def tracker_at(revision: str):
    """crowdkit/perception/track.py of a git revision as a module, or None outside a checkout."""
    try:
        src = subprocess.run(["git", "-C", str(ROOT), "show",
                              f"{revision}:crowdkit/perception/track.py"],
                             check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    path = Path(tempfile.mkdtemp()) / f"track_{revision}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod           # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def baseline_tracker():
    """(name, Tracker class, its default params) of the baseline (module docstring)."""
    mod = tracker_at(BASELINE)
    if mod is None:
        return "this tracker, motion_model=ca", Tracker, TrackerParams(motion_model="ca")
    return f"tracker of {BASELINE} (CA)", mod.Tracker, mod.TrackerParams()


def timed(fn, sequences):
    t0 = time.perf_counter()
    out = [fn(*seq) for seq in sequences]
    return time.perf_counter() - t0, out


def run_tracker(cls, params, single: bool = False):
    """Track (times, detections) sequences; ``single``: pass the one-leg flags (this tracker)."""
    def go(times, dets):
        tr = cls(params)
        dts = np.diff(times, prepend=times[0] - DT)
        if single:
            return [len(tr.step(d.xy, dt=dt, single=d.kind == SINGLE).ids)
                    for d, dt in zip(dets, dts)]
        return [len(tr.step(d.xy, dt=dt).ids) for d, dt in zip(dets, dts)]
    return go


LEARNED = TrackerParams(association="learned",
                        affinity_path=str(ROOT / "models/affinity/hermes.npz"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", type=int, default=3)
    ap.add_argument("--people", type=int, default=50)
    ap.add_argument("--frames", type=int, default=160)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--docs", action="store_true",
                    help="write the printout into docs/perception.md (section bench_perception)")
    args = ap.parse_args()
    out = [f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
           f"{os.cpu_count()} CPUs, python {platform.python_version()}, numpy {np.__version__}"
           f" (shared machine: ratios in the same run, fastest of {args.rounds} interleaved "
           f"rounds), load average before {os.getloadavg()[0]:.1f}"]
    print(out[0])
    base_name, base_cls, base_params = baseline_tracker()
    dp = DetectorParams()
    scenes = {f"HERMES bo-360-090-090, {args.robots} test robots":
              hermes_scans(args.robots, PerceptionParams(range_noise_m=0.02, dropout=0.01)),
              f"synthetic crowd, {args.people} people within 8 m": crowd_scans(args.people,
                                                                               args.frames)}
    detect_persons(next(iter(scenes.values()))[0][1][0], dp)  # warm-up
    rows = []
    for scene, robots in scenes.items():
        best = {"detector": np.inf, "this": np.inf, "learned": np.inf, "baseline": np.inf}
        for _ in range(args.rounds):
            t, dets = timed(lambda times, scans: [detect_persons(s, dp) for s in scans], robots)
            best["detector"] = min(best["detector"], t)
            seqs = [(times, d) for (times, _), d in zip(robots, dets)]
            for key, go in (("this", run_tracker(Tracker, TrackerParams())),
                            ("learned", run_tracker(Tracker, LEARNED, single=True)),
                            ("baseline", run_tracker(base_cls, base_params))):
                best[key] = min(best[key], timed(go, seqs)[0])
        n = sum(len(s) for _, s in robots)
        per_det = np.mean([len(z.xy) for d in dets for z in d])
        ms = {k: 1e3 * v / n for k, v in best.items()}
        rows.append((scene, n, per_det, ms))
    out += [f"baseline: {base_name}", "",
            f"{'scene':48s} {'frames':>6s} {'dets':>5s} {'detector':>9s} {'tracker':>8s} "
            f"{'learned':>8s} {'baseline':>9s} {'ratio':>6s} {'det+trk':>8s} {'det+lrn':>8s} "
            f"{'< 2 ms':>7s} {'lrn < 2 ms':>10s}"]
    for scene, n, per_det, ms in rows:
        total, total_l = ms["detector"] + ms["this"], ms["detector"] + ms["learned"]
        out.append(f"{scene:48s} {n:6d} {per_det:5.1f} {ms['detector']:9.3f} {ms['this']:8.3f} "
                   f"{ms['learned']:8.3f} {ms['baseline']:9.3f} {ms['this'] / ms['baseline']:6.2f} "
                   f"{total:8.3f} {total_l:8.3f} {'met' if total < 2 else 'NOT met':>7s} "
                   f"{'met' if total_l < 2 else 'NOT met':>10s}")
    out.append("(ms per robot-frame; dets: detections per frame; tracker: joint association, "
               "learned: association=learned; ratio: tracker / baseline)")
    print("\n".join(out[1:]))
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "perception.md", "bench_perception",
                              "```\n" + "\n".join(out) + "\n```")


if __name__ == "__main__":
    main()
