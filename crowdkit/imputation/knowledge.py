"""What the robot knows at each robot-frame, in each perception setting (D4.3 2.2.6.1).

The settings, in ablation order (each one step less ideal than the one before; docs/imputation.md):

- ``ground_truth``: a pedestrian hit by ``min_hits`` rays of the noise-free ``sensor`` scan is
  known at its true state with its whole true history (the reference code's track override);
- ``oracle``: a perfect tracker: the same pedestrians at their true states, with histories only
  on the frames the robot saw them (the perception stage's ``truth`` table);
- ``tracked_noise_free``: the leg detector and tracker (crowdkit.perception) on the noise-free
  scan;
- ``tracked`` (D4.3's setting): detector and tracker on the perceived scan.

In the tracked settings the known agents are the *reported* tracks at their estimated states;
ties come from the tracker's internal histories, predicted spans included (agent id =
``TRACK_ID_OFFSET`` + track id). An agent whose tie window is incomplete at the frame
(crowdkit.ties.complete_windows) has *unknown* ties (``RobotFrame.unknown``). The robot knows
its own true state; everyone's true positions (``truth_xy``) are for scoring only.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.perception.chain import PerceptionParams, perceived_scan
from crowdkit.sensing.lidar import Scan
from crowdkit.sensing.robot import LidarSensor, sense_crowd
from crowdkit.ties.communities import strong_pairs_by_frame
from crowdkit.ties.ties import TieParams, complete_windows, compute_ties

SETTINGS = ("ground_truth", "oracle", "tracked_noise_free", "tracked")
TRACKED = ("tracked_noise_free", "tracked")
TRACK_ID_OFFSET = 1_000_000_000  # agent id of track k in tie tables: offset + k (never an agent's)
_NO_PAIRS = np.empty((0, 2), np.int64)


@dataclass(frozen=True, eq=False)
class RobotFrame:
    """One robot-frame as a setting lets the robot know it.

    ``known_ids`` / ``known_xy`` (m) / ``known_v`` (m/s): the agents it knows (never itself);
    ``unknown`` (bool per known agent): its tie window is incomplete; ``strong_pairs`` (n, 2)
    ids among the robot and the known agents; ``scan``: the scan it reasons with.
    ``truth_xy``: everyone else present (for scoring only); ``remembered_*``: the tracker's
    kept, unreported tracks (tracked settings)."""

    robot_id: int
    frame: int
    robot_xy: np.ndarray
    robot_v: np.ndarray
    known_ids: np.ndarray
    known_xy: np.ndarray
    known_v: np.ndarray
    unknown: np.ndarray
    strong_pairs: np.ndarray
    scan: Scan
    truth_xy: np.ndarray
    remembered_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    remembered_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    remembered_v: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


def history_ties(history: pd.DataFrame, *, frames, tie_params: TieParams, rate_hz: float
                 ) -> tuple[dict[int, np.ndarray], dict[int, np.ndarray]]:
    """Strong-tie pairs and the ids with a complete tie window at ``frames``, from a history
    table (frame, t, agent_id, x, y, vx, vy) sampled at ``rate_hz``."""
    if history.empty:
        return {}, {}
    table = history.copy()
    for col in (S.DATASET, S.SCENE):
        table.insert(0, col, S.string_column("history", len(table)))
    table.attrs[S.META_DT] = 1.0 / rate_hz
    frames = np.asarray(frames, dtype=np.int64)
    strong = strong_pairs_by_frame(compute_ties(table, params=tie_params, frames=frames,
                                                rate_hz=rate_hz))
    done = complete_windows(table, params=tie_params, rate_hz=rate_hz)
    done = done[done[S.FRAME].isin(frames)]
    return strong, {int(f): g[S.AGENT_ID].to_numpy(np.int64) for f, g in done.groupby(S.FRAME)}


def _rate(robot_rows: pd.DataFrame, traj: pd.DataFrame) -> float:
    """Sample rate (Hz) of the perceived frames: the median step of the robot's own rows."""
    t = np.unique(robot_rows[S.T].to_numpy())
    return 1.0 / float(np.median(np.diff(t))) if t.size > 1 else S.frame_rate(traj)


def _robot_frames(traj: pd.DataFrame, robot_id: int, frames, sensor: LidarSensor, known_of,
                  strong: dict, complete: dict, scan_of=None) -> Iterator[RobotFrame]:
    """Robot-frames at ``frames``; known_of(frame, table of the frame's truth, sensing rows)
    -> (ids, xy, v) of the known agents; ``complete``: frame -> ids with a complete window."""
    table, scans = sense_crowd(traj, robot_id=int(robot_id), frames=frames, return_scans=True,
                               **sensor.sense_kwargs())
    sensed = {int(f): g for f, g in table.groupby(S.FRAME)}
    rows = traj[traj[S.FRAME].isin(np.asarray(frames))]
    for f, at in rows.groupby(S.FRAME, sort=True):
        f = int(f)
        ids = at[S.AGENT_ID].to_numpy(np.int64)
        xy = at[[S.X, S.Y]].to_numpy(float)
        v = np.nan_to_num(at[[S.VX, S.VY]].to_numpy(float))
        me = ids == robot_id
        k_ids, k_xy, k_v, *memory = known_of(f, ids, xy, v, sensed.get(f))
        yield RobotFrame(
            robot_id=int(robot_id), frame=f, robot_xy=xy[me][0], robot_v=v[me][0],
            known_ids=k_ids, known_xy=k_xy, known_v=k_v,
            unknown=~np.isin(k_ids, complete.get(f, _NO_PAIRS[:, 0])),
            strong_pairs=strong.get(f, _NO_PAIRS),
            scan=scans[f] if scan_of is None else scan_of(f, scans[f]), truth_xy=xy[~me],
            **dict(zip(("remembered_ids", "remembered_xy", "remembered_v"), memory)))


def ground_truth_frames(traj: pd.DataFrame, *, robot_id: int, frames, sensor: LidarSensor,
                        strong_pairs: dict[int, np.ndarray],
                        complete: dict[int, np.ndarray]) -> Iterator[RobotFrame]:
    """The ``ground_truth`` setting: ``strong_pairs`` (frame -> (n, 2) agent ids) and
    ``complete`` (frame -> ids with a complete window) from the whole recording."""

    def known(f, ids, xy, v, sensed):
        det = np.zeros(ids.size, bool) if sensed is None else np.isin(
            ids, sensed.loc[sensed["detected"], S.AGENT_ID].to_numpy(np.int64))
        det &= ids != robot_id
        return ids[det], xy[det], v[det]

    return _robot_frames(traj, robot_id, frames, sensor, known, strong_pairs, complete)


def oracle_frames(traj: pd.DataFrame, *, robot_id: int, frames, sensor: LidarSensor,
                  seen: pd.DataFrame, tie_params: TieParams) -> Iterator[RobotFrame]:
    """The ``oracle`` setting: ``seen`` (frame, agent_id) are the robot's sightings (persons
    hit by a noise-free ray) on every perceived frame; histories are the true rows there."""
    me = traj[traj[S.AGENT_ID] == robot_id]
    key = traj[S.FRAME].to_numpy(np.int64) * (2 ** 31) + traj[S.AGENT_ID].to_numpy(np.int64)
    seen_key = seen[S.FRAME].to_numpy(np.int64) * (2 ** 31) + seen[S.AGENT_ID].to_numpy(np.int64)
    cols = [S.FRAME, S.T, S.AGENT_ID, S.X, S.Y, S.VX, S.VY]
    history = pd.concat([me[me[S.FRAME].isin(seen[S.FRAME].unique())][cols],
                         traj[np.isin(key, seen_key)][cols]], ignore_index=True)
    strong, complete = history_ties(history, frames=frames, tie_params=tie_params,
                                    rate_hz=_rate(history[history[S.AGENT_ID] == robot_id], traj))
    at = {int(f): g[S.AGENT_ID].to_numpy(np.int64) for f, g in seen.groupby(S.FRAME)}

    def known(f, ids, xy, v, sensed):
        k = np.isin(ids, at.get(f, _NO_PAIRS[:, 0])) & (ids != robot_id)
        return ids[k], xy[k], v[k]

    return _robot_frames(traj, robot_id, frames, sensor, known, strong, complete)


def tracked_frames(traj: pd.DataFrame, *, robot_id: int, frames, sensor: LidarSensor,
                   tracks: pd.DataFrame, perceived_frames, tie_params: TieParams,
                   realism: PerceptionParams | None = None, seed: int = 0
                   ) -> Iterator[RobotFrame]:
    """A tracked setting: ``tracks`` are this robot's rows of the perception stage's tracks
    table (every kept track on each of ``perceived_frames``, with its ``reported`` flag);
    ``realism`` the range noise and dropped returns of the scan as the perception chain drew
    them (None: the noise-free scan)."""
    frames = np.asarray(frames, dtype=np.int64)
    perceived_frames = np.asarray(perceived_frames, dtype=np.int64)
    bad = np.setdiff1d(frames, perceived_frames)
    if bad.size:
        raise InputError(f"robot {robot_id}: frames {bad[:3].tolist()} were not perceived (the "
                         "perception stage's frames must include the imputation frames)",
                         argument="frames")
    tracks = tracks.sort_values([S.FRAME, "track_id"], kind="stable")
    me = traj[(traj[S.AGENT_ID] == robot_id) & traj[S.FRAME].isin(perceived_frames)]
    cols = [S.FRAME, S.T, S.AGENT_ID, S.X, S.Y, S.VX, S.VY]
    est = pd.DataFrame({
        S.FRAME: tracks[S.FRAME].to_numpy(np.int64), S.T: tracks[S.T].to_numpy(float),
        S.AGENT_ID: TRACK_ID_OFFSET + tracks["track_id"].to_numpy(np.int64),
        S.X: tracks[S.X].to_numpy(float), S.Y: tracks[S.Y].to_numpy(float),
        S.VX: tracks[S.VX].to_numpy(float), S.VY: tracks[S.VY].to_numpy(float)})
    strong, complete = history_ties(pd.concat([me[cols], est], ignore_index=True),
                                    frames=frames, tie_params=tie_params, rate_hz=_rate(me, traj))
    by_frame = {int(f): g for f, g in tracks.groupby(S.FRAME)}
    empty = tracks.iloc[:0]

    def known(f, ids, xy, v, sensed):
        g = by_frame.get(f, empty)
        rep = g["reported"].to_numpy(bool)
        out = []
        for part in (g[rep], g[~rep]):
            out += [TRACK_ID_OFFSET + part["track_id"].to_numpy(np.int64),
                    part[[S.X, S.Y]].to_numpy(float), part[[S.VX, S.VY]].to_numpy(float)]
        return out

    def scan_of(f, scan):
        if realism is None:
            return scan
        return perceived_scan(scan, realism, seed=seed, robot_id=robot_id, frame=f)

    return _robot_frames(traj, robot_id, frames, sensor, known, strong, complete, scan_of)
