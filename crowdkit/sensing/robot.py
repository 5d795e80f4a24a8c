"""Robot replacement (D4.3 §2.2.6.3): a recorded pedestrian becomes the robot and scans the others.

The robot follows the chosen pedestrian's recorded positions frame by frame and carries the
LiDAR of :mod:`crowdkit.sensing.lidar` at its centre, heading along the recorded velocity (the
last valid heading where it is NaN or slower than ``min_speed_mps``; docs/perception.md).
Input: a canonical trajectory table of one recording (one dataset/scene pair: agent ids are per
scene) and the robot's agent id (:func:`sense_crowd`; :class:`LidarSensor` holds the
``sensor`` group's fields); ``frames=`` restricts the scans to those frames where the
robot exists. Output: one row per other pedestrian present in a scanned frame, reachable or not
(``in_range``; ``only_in_range=True`` drops the unreachable), with its ray counts and distance
(m); a frame where the robot sees nobody gives no rows (``return_scans`` returns the scans).
``dataset`` and ``scene`` are categorical columns (a dense HERMES run gives millions of rows).

All frames of one robot go through the ray caster in one numba call;
:func:`sense_crowd_each` prepares the table once for many robots.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.sensing import lidar
from crowdkit.sensing.occlusion import occlusion_from_counts

BODY_MODELS = ("circle", "legs")

SENSE_COLUMNS: tuple[str, ...] = (
    schema.DATASET, schema.SCENE, "robot_id", schema.FRAME, schema.T, schema.AGENT_ID,
    "distance_m", "in_range", "hits", "alone_hits", "occlusion", "detected")


@dataclass(frozen=True, eq=False)
class RobotReplacement:
    """The robot's trajectory (frame, t, x, y, heading) and the table of everyone else."""

    robot_id: int
    robot: pd.DataFrame
    others: pd.DataFrame


@dataclass(frozen=True)
class LidarSensor:
    """The robot's 2D LiDAR and the pedestrians' bodies (D4.3 2.2.6, SICK TiM571-like).

    Default: D4.3's sensor, 720 rays over 360 deg (0.5 deg) with range [0.05, 8] m, at 40 cm
    height, so a pedestrian is two legs (``body="legs"``: circles of ``leg_radius_m``,
    ``leg_spacing_m`` apart, swinging ``swing_m`` per ``stride_m`` walked,
    :func:`~crowdkit.sensing.lidar.leg_bodies`). ``body="circle"``: one disk of
    ``body_radius_m`` (the earlier default). ``body_radius_m`` is also the body disk of the
    imputation's prior occupancy under either model. A pedestrian is detected when at least
    ``min_hits`` rays hit it. conf/sensor names these fields alike.
    """

    body: str = "legs"
    body_radius_m: float = lidar.BODY_RADIUS_M
    leg_radius_m: float = lidar.LEG_RADIUS_M
    leg_spacing_m: float = lidar.LEG_SPACING_M
    stride_m: float = 1.4
    swing_m: float = 0.15
    n_rays: int = 720
    fov_deg: float = 360.0
    range_min_m: float = 0.05
    range_max_m: float = 8.0
    min_hits: int = 1

    def __post_init__(self) -> None:
        if self.body not in BODY_MODELS:
            raise InputError(f"body must be one of {BODY_MODELS}, got {self.body!r}",
                             argument="body")
        for name in ("body_radius_m", "leg_radius_m", "leg_spacing_m", "stride_m"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and np.isfinite(v)
                                           and v > 0):
                raise InputError(f"{name} must be a length > 0 in m, got {v!r}", argument=name)
        v = self.swing_m
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0):
            raise InputError(f"swing_m must be a length >= 0 in m, got {v!r}", argument="swing_m")
        if isinstance(self.min_hits, bool) or not isinstance(self.min_hits, (int, np.integer)) \
                or self.min_hits < 1:
            raise InputError(f"min_hits must be an integer >= 1, got {self.min_hits!r}",
                             argument="min_hits")
        try:
            lidar.check_sensor(n_rays=self.n_rays, fov_deg=self.fov_deg,
                               range_min=self.range_min_m, range_max=self.range_max_m)
        except InputError as exc:  # name this class's field
            arg = {"range_min": "range_min_m", "range_max": "range_max_m"}.get(exc.argument,
                                                                              exc.argument)
            raise InputError(str(exc), argument=arg) from None

    @property
    def legs(self) -> dict:
        """The keyword arguments of :func:`~crowdkit.sensing.lidar.leg_bodies` (m)."""
        return {"leg_radius_m": self.leg_radius_m, "leg_spacing_m": self.leg_spacing_m,
                "stride_m": self.stride_m, "swing_m": self.swing_m}

    def sense_kwargs(self) -> dict:
        """The keyword arguments of :func:`sense_crowd` / :func:`sense_crowd_each`."""
        return {"body": self.body, "radius_m": self.body_radius_m, "legs": self.legs,
                "n_rays": self.n_rays, "fov_deg": self.fov_deg, "range_min": self.range_min_m,
                "range_max": self.range_max_m, "min_hits": self.min_hits}


def choose_robots(traj: pd.DataFrame, *, robots: str | int = "all", max_robots: int | None = None,
                  seed: int = 0, test_fraction: float = 0.3) -> np.ndarray:
    """Agents the robot replaces, in order of first appearance.

    ``robots``: "all"; "test", the last ``test_fraction`` of agents by first appearance (the
    held-out part of a 70/30 split); or an integer n, a seeded sample of n agents (sorted by id).
    At most ``max_robots`` (the first ones in that order; None: no cap).
    """
    if not 0.0 < test_fraction <= 1.0:
        raise InputError(f"test_fraction must be in (0, 1], got {test_fraction!r}",
                         argument="test_fraction")
    if max_robots is not None and (isinstance(max_robots, bool) or int(max_robots) < 0):
        raise InputError(f"max_robots must be None or >= 0, got {max_robots!r}",
                         argument="max_robots")
    first_seen = traj.groupby(schema.AGENT_ID)[schema.FRAME].min().sort_values(kind="stable")
    ids = first_seen.index.to_numpy(np.int64)
    if robots == "all":
        chosen = ids
    elif robots == "test":
        chosen = ids[int(np.floor((1.0 - test_fraction) * ids.size)):]
    elif isinstance(robots, (int, np.integer)) and not isinstance(robots, bool) and robots > 0:
        rng = np.random.default_rng(seed)
        chosen = np.sort(rng.choice(ids, size=min(int(robots), ids.size), replace=False))
    else:
        raise InputError(f"robots must be 'all', 'test' or a positive integer, got {robots!r}",
                         argument="robots")
    return chosen if max_robots is None else chosen[: int(max_robots)]


# --------------------------------------------------------------------------- table helpers


def _check_table(traj: pd.DataFrame) -> None:
    if not isinstance(traj, pd.DataFrame):
        raise InputError(f"trajectories must be a pandas DataFrame, got {type(traj).__name__}")
    need = [schema.FRAME, schema.T, schema.AGENT_ID, schema.X, schema.Y, schema.VX, schema.VY]
    missing = [c for c in need if c not in traj.columns]
    if missing:
        raise InputError(f"trajectory table lacks columns {missing}")
    if len(traj) == 0:
        raise InputError("trajectory table is empty")
    for key in (schema.DATASET, schema.SCENE):
        if key in traj.columns and traj[key].nunique(dropna=False) > 1:
            raise InputError(
                f"trajectory table holds several {key}s {sorted(map(str, traj[key].unique()))}; "
                "agent ids are per recording, so pass one recording at a time")
    xy = traj[[schema.X, schema.Y]].to_numpy(dtype=float)
    bad = ~np.isfinite(xy).all(axis=1)
    if bad.any():
        row = traj[bad].iloc[0]
        raise InputError(
            f"x/y are NaN or inf in {int(bad.sum())} rows, first: agent_id "
            f"{int(row[schema.AGENT_ID])} at frame {int(row[schema.FRAME])}")
    if traj.duplicated([schema.FRAME, schema.AGENT_ID]).any():
        raise InputError("duplicate (frame, agent_id) rows in the trajectory table")


def headings_from_velocity(traj: pd.DataFrame, *, min_speed_mps: float = 0.05) -> np.ndarray:
    """Per row of ``traj``: atan2(vy, vx) in rad, held over slow/NaN samples (module rules)."""
    if not (np.isfinite(min_speed_mps) and min_speed_mps >= 0):
        raise InputError(f"min_speed_mps must be >= 0, got {min_speed_mps!r}")
    vx = traj[schema.VX].to_numpy(dtype=float)
    vy = traj[schema.VY].to_numpy(dtype=float)
    speed = np.hypot(vx, vy)
    valid = np.isfinite(speed) & (speed > min_speed_mps)
    h = pd.Series(np.where(valid, np.arctan2(vy, vx), np.nan), index=traj.index)
    order = np.lexsort((traj[schema.FRAME].to_numpy(), traj[schema.AGENT_ID].to_numpy()))
    hs = h.iloc[order]
    agent = traj[schema.AGENT_ID].to_numpy()[order]
    g = hs.groupby(agent, sort=False)
    filled = g.ffill()
    filled = filled.fillna(filled.groupby(agent, sort=False).bfill()).fillna(0.0)
    out = np.empty(len(traj))
    out[order] = filled.to_numpy()
    return out


def walked_distance(traj: pd.DataFrame) -> np.ndarray:
    """Per row of ``traj``: the distance (m) the agent has walked since its first sample."""
    order = np.lexsort((traj[schema.FRAME].to_numpy(), traj[schema.AGENT_ID].to_numpy()))
    agent = traj[schema.AGENT_ID].to_numpy()[order]
    x = traj[schema.X].to_numpy(dtype=float)[order]
    y = traj[schema.Y].to_numpy(dtype=float)[order]
    step = np.hypot(np.diff(x, prepend=x[:1]), np.diff(y, prepend=y[:1]))
    first = np.ones(len(agent), dtype=bool)
    first[1:] = agent[1:] != agent[:-1]
    step[first] = 0.0
    cum = np.cumsum(step)
    # subtract the running total at each agent's first sample
    base = np.maximum.accumulate(np.where(first, np.arange(len(agent)), 0))
    out = np.empty(len(traj))
    out[order] = cum - cum[base]
    return out


def replace_with_robot(traj: pd.DataFrame, *, robot_id: int,
                       min_speed_mps: float = 0.05) -> RobotReplacement:
    """Split one recording into the robot (pedestrian ``robot_id``) and the others.

    The robot table has columns frame, t, x, y, heading (rad), sorted by frame.
    """
    _check_table(traj)
    mask = traj[schema.AGENT_ID].to_numpy() == robot_id
    if not mask.any():
        raise InputError(f"robot_id {robot_id!r} is not an agent_id of this recording "
                         f"({traj[schema.AGENT_ID].nunique()} agents)")
    heading = headings_from_velocity(traj, min_speed_mps=min_speed_mps)
    rob = traj.loc[mask, [schema.FRAME, schema.T, schema.X, schema.Y]].copy()
    rob["heading"] = heading[mask]
    rob = rob.sort_values(schema.FRAME, kind="stable").reset_index(drop=True)
    return RobotReplacement(robot_id=int(robot_id), robot=rob,
                            others=traj.loc[~mask].reset_index(drop=True))


# --------------------------------------------------------------------------- sensing


@dataclass(frozen=True, eq=False)
class _Crowd:
    """A recording sorted by (frame, agent_id), as flat arrays, with per-frame offsets."""

    dataset: str
    scene: str
    frame: np.ndarray
    t: np.ndarray
    agent: np.ndarray
    xy: np.ndarray
    heading: np.ndarray
    walked: np.ndarray | None
    frames: np.ndarray       # unique frames
    offsets: np.ndarray      # rows of frames[j] are offsets[j]:offsets[j+1]


def _prepare(traj: pd.DataFrame, *, body: str, min_speed_mps: float) -> _Crowd:
    _check_table(traj)
    if body not in BODY_MODELS:
        raise InputError(f"body must be one of {BODY_MODELS}, got {body!r}")
    heading = headings_from_velocity(traj, min_speed_mps=min_speed_mps)
    walked = walked_distance(traj) if body == "legs" else None
    frame = traj[schema.FRAME].to_numpy(dtype=np.int64)
    agent = traj[schema.AGENT_ID].to_numpy(dtype=np.int64)
    order = np.lexsort((agent, frame))
    frame = frame[order]
    frames, starts = np.unique(frame, return_index=True)

    def _name(col: str) -> str:
        return str(traj[col].iloc[0]) if col in traj.columns else ""

    return _Crowd(
        dataset=_name(schema.DATASET), scene=_name(schema.SCENE), frame=frame,
        t=traj[schema.T].to_numpy(dtype=float)[order], agent=agent[order],
        xy=traj[[schema.X, schema.Y]].to_numpy(dtype=float)[order],
        heading=heading[order], walked=None if walked is None else walked[order],
        frames=frames, offsets=np.append(starts, len(frame)).astype(np.int64))


def _sense_one(crowd: _Crowd, *, robot_id: int, frames, body: str, radius_m: float,
               legs: dict, n_rays: int, fov_deg: float, range_min: float, range_max: float,
               segments: np.ndarray, exit_in_range: bool, min_hits: int,
               only_in_range: bool, return_scans: bool):
    rmask = crowd.agent == robot_id
    if not rmask.any():
        raise InputError(f"robot_id {robot_id!r} is not an agent_id of recording "
                         f"{crowd.dataset}/{crowd.scene}")
    r_rows = np.flatnonzero(rmask)  # sorted by frame
    if frames is not None:
        r_rows = r_rows[np.isin(crowd.frame[r_rows], frames)]
    n_f = r_rows.size
    # all rows of the robot's frames, minus the robot itself
    j = np.searchsorted(crowd.frames, crowd.frame[r_rows])
    lo, hi = crowd.offsets[j], crowd.offsets[j + 1]
    counts = hi - lo
    frame_of = np.repeat(np.arange(n_f), counts)
    idx = np.repeat(lo - np.concatenate(([0], np.cumsum(counts)[:-1])), counts) + np.arange(
        counts.sum())
    keep = crowd.agent[idx] != robot_id
    idx, frame_of = idx[keep], frame_of[keep]
    per_frame = np.bincount(frame_of, minlength=n_f)
    row_off = np.concatenate(([0], np.cumsum(per_frame))).astype(np.int64)
    if body == "circle":
        bodies = lidar.circle_bodies(positions=crowd.xy[idx], radius_m=radius_m)
        circ_off = row_off
    else:
        bodies = lidar.leg_bodies(positions=crowd.xy[idx], headings=crowd.heading[idx],
                                  walked_m=crowd.walked[idx], **legs)
        circ_off = 2 * row_off
    origins = crowd.xy[r_rows]
    hits, alone, ranges, kinds, rel = lidar.cast(
        origins=origins, headings=crowd.heading[r_rows], circ_off=circ_off,
        centers=bodies.centers, radii=bodies.radii, owners=bodies.owners,
        n_bodies=bodies.n_bodies, segments=segments, n_rays=n_rays, fov_deg=fov_deg,
        range_min=range_min, range_max=range_max, exit_in_range=exit_in_range,
        store=return_scans)
    occ = occlusion_from_counts(hits=hits, alone_hits=alone, min_hits=min_hits)
    d = crowd.xy[idx] - origins[frame_of]
    cols = {
        "robot_id": np.full(idx.size, robot_id, dtype=np.int64),
        schema.FRAME: crowd.frame[idx],
        schema.T: crowd.t[idx],
        schema.AGENT_ID: crowd.agent[idx],
        "distance_m": np.hypot(d[:, 0], d[:, 1]),
        "in_range": occ["in_range"],
        "hits": hits,
        "alone_hits": alone,
        "occlusion": occ["occlusion"],
        "detected": occ["detected"],
    }
    if only_in_range:
        cols = {k: v[occ["in_range"]] for k, v in cols.items()}
    scans = None
    if return_scans:
        scans = {}
        for f in range(n_f):
            a, b = row_off[f], row_off[f + 1]
            kind = kinds[f].copy()
            kind[kind >= 0] -= a
            h = float(crowd.heading[r_rows[f]])
            scans[int(crowd.frame[r_rows[f]])] = lidar.Scan(
                origin=origins[f].copy(), heading=h, angles=h + rel, ranges=ranges[f],
                hit_kind=kind, alone_hits=alone[a:b].copy(), range_min=float(range_min),
                range_max=float(range_max), body_ids=crowd.agent[idx[a:b]])
    return cols, scans


def _frame_table(crowd: _Crowd, parts: list[dict]) -> pd.DataFrame:
    n = sum(p["robot_id"].size for p in parts)
    # dataset/scene as categoricals: a dense run has millions of rows of one repeated name
    out = {schema.DATASET: pd.Categorical.from_codes(np.zeros(n, np.int8), [crowd.dataset]),
           schema.SCENE: pd.Categorical.from_codes(np.zeros(n, np.int8), [crowd.scene])}
    for c in SENSE_COLUMNS[2:]:
        out[c] = (np.concatenate([p[c] for p in parts]) if parts
                  else np.zeros(0, dtype=bool if c in ("in_range", "detected") else
                                np.int64 if c in ("robot_id", "frame", "agent_id", "hits",
                                                  "alone_hits") else float))
    return pd.DataFrame(out)


def sense_crowd(traj: pd.DataFrame, *, robot_id: int, body: str = "circle",
                radius_m: float = lidar.BODY_RADIUS_M, legs: dict | None = None,
                n_rays: int = 720, fov_deg: float = 360.0, range_min: float = 0.05,
                range_max: float = 8.0, segments=None, exit_in_range: bool = False,
                frames: Iterable[int] | None = None, min_hits: int = 1,
                min_speed_mps: float = 0.05, only_in_range: bool = False,
                return_scans: bool = False):
    """Replace pedestrian ``robot_id`` by the robot and scan the crowd at each of its frames.

    Returns a DataFrame with one row per (robot_id, frame, agent_id) and columns
    dataset, scene, robot_id, frame, t, agent_id, distance_m, in_range, hits (h_i),
    alone_hits (a_i), occlusion (1 - h_i / a_i; NaN out of range), detected (h_i >= min_hits);
    with ``return_scans`` also a dict frame -> :class:`~crowdkit.sensing.lidar.Scan` whose
    ``body_ids`` are the agent ids. ``body`` is "circle" (radius ``radius_m``) or "legs"
    (``legs`` = keyword arguments of :func:`~crowdkit.sensing.lidar.leg_bodies`). The keyword
    defaults are the bare circle model; the project's sensor (D4.3's, legs) is
    ``**LidarSensor().sense_kwargs()``.
    """
    out = sense_crowd_each(
        traj, robot_ids=[robot_id], body=body, radius_m=radius_m, legs=legs, n_rays=n_rays,
        fov_deg=fov_deg, range_min=range_min, range_max=range_max, segments=segments,
        exit_in_range=exit_in_range, frames=frames, min_hits=min_hits,
        min_speed_mps=min_speed_mps, only_in_range=only_in_range, return_scans=return_scans)
    if return_scans:
        table, scans = out
        return table, next(iter(scans.values()))
    return out


def _as_id(rid) -> int:
    if isinstance(rid, (bool, np.bool_)) or not isinstance(rid, (int, np.integer)):
        raise InputError(f"robot ids must be integers (agent_id), got {rid!r}")
    return int(rid)


def sense_crowd_each(traj: pd.DataFrame, *, robot_ids: Iterable[int] | None = None,
                     body: str = "circle", radius_m: float = lidar.BODY_RADIUS_M,
                     legs: dict | None = None, n_rays: int = 720, fov_deg: float = 360.0,
                     range_min: float = 0.05, range_max: float = 8.0, segments=None,
                     exit_in_range: bool = False, frames: Iterable[int] | None = None,
                     min_hits: int = 1, min_speed_mps: float = 0.05,
                     only_in_range: bool = False, return_scans: bool = False):
    """:func:`sense_crowd` for each robot id in turn (default: every agent), one table.

    The recording is prepared once. With ``return_scans`` the second value is a dict
    robot_id -> (frame -> Scan).
    """
    lidar.check_sensor(n_rays=n_rays, fov_deg=fov_deg, range_min=range_min,
                       range_max=range_max)
    if not (np.isfinite(radius_m) and radius_m > 0):
        raise InputError(f"radius_m must be > 0, got {radius_m!r}")
    occlusion_from_counts(hits=[], alone_hits=[], min_hits=min_hits)  # validates min_hits
    seg = lidar.as_segments(segments)
    crowd = _prepare(traj, body=body, min_speed_mps=min_speed_mps)
    ids = [int(a) for a in np.unique(crowd.agent)] if robot_ids is None else [
        _as_id(r) for r in robot_ids]
    fr = None if frames is None else np.asarray(list(frames), dtype=np.int64)
    parts, all_scans = [], {}
    for rid in ids:
        cols, scans = _sense_one(
            crowd, robot_id=rid, frames=fr, body=body, radius_m=float(radius_m),
            legs=dict(legs or {}), n_rays=int(n_rays), fov_deg=float(fov_deg),
            range_min=float(range_min), range_max=float(range_max), segments=seg,
            exit_in_range=exit_in_range, min_hits=min_hits, only_in_range=only_in_range,
            return_scans=return_scans)
        parts.append(cols)
        if return_scans:
            all_scans[rid] = scans
    table = _frame_table(crowd, parts)
    return (table, all_scans) if return_scans else table
