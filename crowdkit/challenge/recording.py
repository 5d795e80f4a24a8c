"""Recording an episode: the canonical table of robot and crowd, the robot's LiDAR scans, files.

Table: dataset "challenge", scene = scenario id, robot ``agent_id`` 0 with ``is_robot`` True,
people 1…n, ``dir_x, dir_y`` (viewing direction; the robot's is its direction of motion);
``attrs`` dt_s, fps, source, reader_version and ``controller``/``crowd_reacts`` (one file per
episode: concatenating several controllers' episodes needs the controller as a key). Frame 0
(t = 0) holds the initial state; frames k ≥ 1 the state after step k. On the torus the people's
coordinates wrap (as the simulator writes them) but the robot's do not (a robot swept along
keeps a continuous path); controllers, metrics and LiDAR use nearest images. Files: one
canonical Parquet per episode, ``<episode id>.parquet``, and its scans ``<episode id>.lidar.npz``
(frame (K,), ranges (K, n_rays), hit_kind (K, n_rays)).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.challenge.scenarios import ChallengeScenario

DATASET_NAME = "challenge"
ROBOT_ID = 0
READER_VERSION = "crowdkit.challenge/1"


def frame0_columns(sc: ChallengeScenario) -> dict[str, np.ndarray]:
    """Rows of the people present at t = 0 (the simulator's table starts at t = Δt)."""
    ags = [a for a in sc.crowd.agents if a.start_time_s <= 1e-9]
    xy = np.array([a.position for a in ags], dtype=np.float64).reshape(-1, 2)
    g = np.array([a.goal if a.goal is not None else a.position for a in ags]).reshape(-1, 2)
    d = g - xy
    n = np.hypot(d[:, 0], d[:, 1])
    view = np.where(n[:, None] > 0, d / np.maximum(n, 1e-300)[:, None], [1.0, 0.0])
    zero = np.zeros(len(ags))
    return {S.FRAME: np.zeros(len(ags), np.int64), S.T: zero,
            S.AGENT_ID: np.array([a.id for a in ags], dtype=np.int64),
            S.X: xy[:, 0], S.Y: xy[:, 1], S.VX: zero, S.VY: zero,
            "dir_x": view[:, 0], "dir_y": view[:, 1]}


def stack_columns(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Tables given as columns (name → array), one after the other."""
    return {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}


def take_rows(cols: dict[str, np.ndarray], keep: np.ndarray) -> dict[str, np.ndarray]:
    """The rows ``keep`` (a mask or indices) of a table given as columns."""
    return {c: v[keep] for c, v in cols.items()}


def episode_table(parts: list[dict[str, np.ndarray]], *, sc: ChallengeScenario,
                  controller: str) -> pd.DataFrame:
    """The episode table: ``parts`` stacked, sorted by agent then frame (stable)."""
    cols = stack_columns(parts)
    order = np.lexsort((cols[S.FRAME], cols[S.AGENT_ID]))
    n = len(order)
    df = pd.DataFrame({S.DATASET: S.string_column(DATASET_NAME, n),
                       S.SCENE: S.string_column(sc.id, n), **take_rows(cols, order)})
    df[S.IS_ROBOT] = df[S.AGENT_ID].to_numpy() == ROBOT_ID
    df.attrs = {S.META_DT: sc.dt_s, S.META_FPS: 1.0 / sc.dt_s,
                S.META_SOURCE: f"crowdkit.challenge:{sc.id}", S.META_READER_VERSION: READER_VERSION,
                "controller": controller, "crowd_reacts": bool(sc.crowd_reacts)}
    return df


def robot_columns(rows, dt: float) -> dict[str, np.ndarray]:
    """The robot's rows (frame k, position, velocity) as table columns."""
    k = np.array([r[0] for r in rows], dtype=np.int64)
    xy = np.array([r[1] for r in rows])
    v = np.array([r[2] for r in rows])
    sp = np.hypot(v[:, 0], v[:, 1])
    # heading: the direction of motion, held while (almost) stopped; +x before the first move
    head = np.where(sp[:, None] > 1e-3, v / np.maximum(sp, 1e-300)[:, None], np.nan)
    head = pd.DataFrame(head).ffill().fillna({0: 1.0, 1: 0.0}).to_numpy()
    return {S.FRAME: k, S.T: k * dt, S.AGENT_ID: np.full(len(k), ROBOT_ID, np.int64),
            S.X: xy[:, 0], S.Y: xy[:, 1], S.VX: v[:, 0], S.VY: v[:, 1],
            "dir_x": head[:, 0], "dir_y": head[:, 1]}


def lidar_scans(traj: pd.DataFrame, segs: np.ndarray, every: int, torus,
                sensor=None) -> dict[str, np.ndarray]:
    from crowdkit.sensing.lidar import lidar_scan
    from crowdkit.sensing.robot import LidarSensor

    sensor = sensor or LidarSensor()  # its rays and range; pedestrians are circles of its radius

    rob = traj[traj[S.IS_ROBOT]].sort_values(S.FRAME)
    ppl = traj[~traj[S.IS_ROBOT]]
    groups = dict(tuple(ppl.groupby(S.FRAME)))
    frames, ranges, kinds = [], [], []
    for _, row in rob.iloc[::every].iterrows():
        f = int(row[S.FRAME])
        o = np.array([row[S.X], row[S.Y]])
        g = groups.get(f)
        c = np.zeros((0, 2)) if g is None else g[[S.X, S.Y]].to_numpy()
        if torus is not None and len(c):
            size = np.asarray(torus)
            c = o + (c - o) - size * np.round((c - o) / size)
        scan = lidar_scan(origin=o, heading=float(np.arctan2(row["dir_y"], row["dir_x"])),
                          centers=c, segments=segs if len(segs) else None,
                          radii=sensor.body_radius_m, n_rays=sensor.n_rays,
                          fov_deg=sensor.fov_deg, range_min=sensor.range_min_m,
                          range_max=sensor.range_max_m)
        frames.append(f)
        ranges.append(scan.ranges.astype(np.float32))
        kinds.append(scan.hit_kind.astype(np.int32))
    return {"frame": np.asarray(frames, np.int64), "ranges": np.stack(ranges),
            "hit_kind": np.stack(kinds)}


def write_episode(ep, out_dir: Path, episode: str) -> None:
    """Write an :class:`~crowdkit.challenge.episode.Episode`'s table and scans into ``out_dir``."""
    from crowdkit.io import write_parquet

    write_parquet(ep.trajectories, out_dir / f"{episode}.parquet")
    if ep.scans is not None:
        np.savez_compressed(out_dir / f"{episode}.lidar.npz", **ep.scans)
