"""The perception chain of one robot: scan -> realism -> leg detector -> tracker, with ground truth.

The robot replaces a recorded pedestrian (crowdkit.sensing.robot) and scans the others at each
of its frames; each scan gets range noise and dropped returns (crowdkit.sensing.lidar), the
leg detector (:mod:`~crowdkit.perception.detect`) finds persons in it, and the tracker
(:mod:`~crowdkit.perception.track`) follows them. The tracker sees detections only; ground
truth is joined afterwards, for evaluation. The realism draws of a scan are seeded by
(seed, robot id, frame) (:func:`perceived_scan`), so any stage can rebuild the scan the chain saw.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.metrics.density import local_density
from crowdkit.parallel import parallel_map
from crowdkit.perception.detect import SINGLE, DetectorParams, detect_persons
from crowdkit.perception.evaluation import (
    COUNTINGS,
    clear_mot,
    distances,
    dontcare_mask,
    match_points,
)
from crowdkit.perception.mot import count_mot
from crowdkit.perception.track import TrackerParams, track_sequence
from crowdkit.sensing.lidar import check_realism, degrade_scan
from crowdkit.sensing.robot import choose_robots, sense_crowd


def perception_schedule(traj: pd.DataFrame, *, robots="test", test_fraction: float = 0.3,
                        max_robots: int | None = None, seed: int = 0,
                        max_s_per_robot: float | None = None,
                        frame_stride: int = 1) -> list[tuple[int, np.ndarray]]:
    """(robot_id, frames) per robot (crowdkit.sensing.choose_robots): every ``frame_stride``-th
    frame of its track, the first ``max_s_per_robot`` seconds of it (None: all); tracks with
    fewer than two such frames are left out (no heading)."""
    if isinstance(frame_stride, bool) or not isinstance(frame_stride, (int, np.integer)) \
            or frame_stride < 1:
        raise InputError(f"frame_stride must be an integer >= 1, got {frame_stride!r}",
                         argument="frame_stride")
    if max_s_per_robot is not None and not (np.isfinite(max_s_per_robot) and max_s_per_robot > 0):
        raise InputError(f"max_s_per_robot must be None or > 0 s, got {max_s_per_robot!r}",
                         argument="max_s_per_robot")
    out = []
    for rid in choose_robots(traj, robots=robots, max_robots=max_robots, seed=seed,
                             test_fraction=test_fraction):
        own = traj.loc[traj[S.AGENT_ID] == rid, [S.FRAME, S.T]].sort_values(S.FRAME)
        if max_s_per_robot is not None:
            own = own[own[S.T] <= own[S.T].iloc[0] + float(max_s_per_robot)]
        frames = own[S.FRAME].to_numpy(np.int64)[::frame_stride]
        if frames.size >= 2:
            out.append((int(rid), frames))
    return out


@dataclass(frozen=True)
class PerceptionParams:
    """Scan realism (sigma in m, dropout probability), detector, tracker, evaluation radius (m)."""

    range_noise_m: float = 0.0
    dropout: float = 0.0
    detector: DetectorParams = field(default_factory=DetectorParams)
    tracker: TrackerParams = field(default_factory=TrackerParams)
    match_m: float = 0.5

    def __post_init__(self) -> None:
        check_realism(range_noise_m=self.range_noise_m, dropout=self.dropout)
        if not (np.isfinite(self.match_m) and self.match_m > 0):
            raise InputError(f"match_m must be a distance > 0 in m, got {self.match_m!r}",
                             argument="match_m")

    def detection_sigmas(self, kind: np.ndarray) -> np.ndarray:
        """The tracker's measurement sigma (m) of each detection, by how it was formed."""
        t = self.tracker
        single = t.single_leg_sigma_m if t.single_leg_sigma_m is not None \
            else t.measurement_sigma_m
        return np.where(np.asarray(kind) == SINGLE, single, t.measurement_sigma_m)


@dataclass(frozen=True, eq=False)
class RobotPerception:
    """Per robot: ``frames`` (frame, t, density), ``detections``, ``tracks`` (the tracker's
    output, its history), ``truth`` (every person in range per frame, with its evaluation)."""

    robot_id: int
    frames: pd.DataFrame
    detections: pd.DataFrame
    tracks: pd.DataFrame
    truth: pd.DataFrame


def perceived_scan(scan, params: PerceptionParams, *, seed: int, robot_id: int, frame: int):
    """``scan`` with the range noise and dropped returns of ``params``, drawn from the stream of
    (seed, robot id, frame)."""
    rng = np.random.default_rng(np.random.SeedSequence(
        [int(seed), int(robot_id) & (2**62 - 1), int(frame) & (2**62 - 1)]))
    return degrade_scan(scan, range_noise_m=params.range_noise_m, dropout=params.dropout, rng=rng)


def perceive_robot(traj: pd.DataFrame, *, robot_id: int, frames, sensor: dict,
                   params: PerceptionParams = PerceptionParams(), seed: int = 0
                   ) -> RobotPerception:
    """Run the chain for robot ``robot_id`` at ``frames`` (sorted); ``sensor`` = keyword arguments
    of :func:`~crowdkit.sensing.robot.sense_crowd` (body, n_rays, range_min, ...)."""
    frames = np.asarray(frames, dtype=np.int64)
    if frames.size == 0 or (np.diff(frames) <= 0).any():
        raise InputError("frames must be a non-empty increasing sequence", argument="frames")
    table, scans = sense_crowd(traj, robot_id=int(robot_id), frames=frames, return_scans=True,
                               **sensor)
    at = traj[traj[S.FRAME].isin(frames)]
    t_of = at.drop_duplicates(S.FRAME).set_index(S.FRAME)[S.T]
    frames = np.array([f for f in frames if f in scans], dtype=np.int64)
    times = t_of.loc[frames].to_numpy(float)
    dets = [detect_persons(perceived_scan(scans[int(f)], params, seed=seed, robot_id=robot_id,
                                          frame=int(f)), params.detector) for f in frames]
    tracks = track_sequence(frames, times, [d.xy for d in dets], params.tracker,
                            sigmas=[params.detection_sigmas(d.kind) for d in dets],
                            single=[d.kind == SINGLE for d in dets])
    tracks.insert(0, "robot_id", np.int64(robot_id))

    # ground truth, joined after the fact
    pos = at[[S.FRAME, S.AGENT_ID, S.X, S.Y]]
    truth = table[table["in_range"]].merge(pos, on=[S.FRAME, S.AGENT_ID], how="left")
    truth = truth.sort_values([S.FRAME, S.AGENT_ID], kind="stable").reset_index(drop=True)
    truth["visible"] = truth["hits"] > 0
    txy = truth[[S.X, S.Y]].to_numpy(float)
    tid = truth[S.AGENT_ID].to_numpy(np.int64)
    t_lo, t_hi = _slices(truth[S.FRAME].to_numpy(), frames)
    others = at[at[S.AGENT_ID] != robot_id].sort_values(S.FRAME, kind="stable")
    oxy = others[[S.X, S.Y]].to_numpy(float)
    o_lo, o_hi = _slices(others[S.FRAME].to_numpy(), frames)
    err = np.full(len(truth), np.nan)
    density = np.zeros(frames.size)
    cols = {k: [] for k in ("frame", "t", "x", "y", "confidence", "kind", "distance_m",
                            "matched", "gt_agent")}
    for k, f in enumerate(frames):
        rows = np.arange(t_lo[k], t_hi[k])
        d = dets[k]
        i, j, dist = match_points(d.xy, txy[rows], match_m=params.match_m)
        err[rows[j]] = dist
        o = scans[int(f)].origin
        matched = np.zeros(len(d), bool)
        matched[i] = True
        gt_id = np.full(len(d), -1, np.int64)
        gt_id[i] = tid[rows[j]]
        for name, v in (("frame", np.full(len(d), f, np.int64)), ("t", np.full(len(d), times[k])),
                        ("x", d.xy[:, 0]), ("y", d.xy[:, 1]), ("confidence", d.confidence),
                        ("kind", d.kind), ("distance_m", distances(d.xy, o[None])[:, 0]),
                        ("matched", matched), ("gt_agent", gt_id)):
            cols[name].append(v)
        density[k] = float(local_density(at_xy=o, agents_xy=oxy[o_lo[k]:o_hi[k]]))
    truth["matched"] = np.isfinite(err)
    truth["error_m"] = err
    keep = ["robot_id", S.FRAME, S.AGENT_ID, S.X, S.Y, "distance_m", "hits", "alone_hits",
            "visible", "matched", "error_m"]
    detections = pd.DataFrame({k: np.concatenate(v) for k, v in cols.items()})
    detections.insert(0, "robot_id", np.int64(robot_id))
    return RobotPerception(
        robot_id=int(robot_id),
        frames=pd.DataFrame({"robot_id": np.int64(robot_id), S.FRAME: frames, S.T: times,
                             "density": density}),
        detections=detections, tracks=tracks, truth=truth[keep])


def perceive_robots(traj: pd.DataFrame, schedule, *, sensor: dict,
                    params: PerceptionParams = PerceptionParams(), seed: int = 0,
                    workers: int = 1, done=None) -> list[RobotPerception]:
    """:func:`perceive_robot` for each (robot_id, frames) of ``schedule``, in order, on
    ``workers`` processes (crowdkit.parallel; 0: every core): the same results for any number."""
    return parallel_map(partial(_perceive, traj=traj, sensor=sensor, params=params, seed=seed),
                        schedule, workers=workers, done=done)


def _perceive(item, *, traj, sensor, params, seed) -> RobotPerception:
    rid, frames = item
    return perceive_robot(traj, robot_id=rid, frames=frames, sensor=sensor, params=params,
                          seed=seed)


def _slices(sorted_frames: np.ndarray, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row ranges [lo, hi) of each of ``frames`` in an array of frame numbers sorted ascending."""
    return (np.searchsorted(sorted_frames, frames, side="left"),
            np.searchsorted(sorted_frames, frames, side="right"))


def mot_sequences(p: RobotPerception, *, counting: str, match_m: float, frames_mask=None):
    """Per frame (ground-truth ids, positions, track ids, positions) for motmetrics, counted as
    ``counting`` (crowdkit.perception.evaluation.COUNTINGS), over the reported tracks; with
    ``frames_mask`` (bool per row of ``p.frames``) only those frames."""
    if counting not in COUNTINGS:
        raise InputError(f"counting must be one of {COUNTINGS}, got {counting!r}",
                         argument="counting")
    truth = p.truth
    tracks = p.tracks[p.tracks["reported"]] if "reported" in p.tracks else p.tracks
    fr = p.frames[S.FRAME].to_numpy()
    if frames_mask is not None:
        fr = fr[np.asarray(frames_mask, bool)]
    g_lo, g_hi = _slices(truth[S.FRAME].to_numpy(), fr)
    h_lo, h_hi = _slices(tracks[S.FRAME].to_numpy(), fr)
    gid, gxy = truth[S.AGENT_ID].to_numpy(np.int64), truth[[S.X, S.Y]].to_numpy(float)
    vis = truth["visible"].to_numpy(bool)
    hid, hxy = tracks["track_id"].to_numpy(np.int64), tracks[[S.X, S.Y]].to_numpy(float)
    out = ([], [], [], [])
    for a, b, c, d in zip(g_lo, g_hi, h_lo, h_hi):
        g = slice(a, b)
        h = np.arange(c, d)
        counted = np.ones(b - a, bool) if counting == "in_range" else vis[g]
        if counting == "dontcare":
            h = h[dontcare_mask(gxy[g], ~vis[g], hxy[h], match_m=match_m)]
        out[0].append(gid[g][counted])
        out[1].append(gxy[g][counted])
        out[2].append(hid[h])
        out[3].append(hxy[h])
    return out


def mot_by_density(runs: list[RobotPerception], *, edges, params: PerceptionParams) -> pd.DataFrame:
    """CLEAR-MOT of each counting (COUNTINGS), overall and per local-density bin [edges[k],
    edges[k+1]) (1/m^2), pooled over the robots' sequences; a bin's frames of one robot form
    that bin's sequence."""
    e = np.asarray(edges, dtype=float)
    if e.ndim != 1 or e.size < 2 or not (np.diff(e) > 0).all():
        raise InputError(f"density edges must increase, got {list(np.ravel(edges))!r}",
                         argument="density_edges_per_m2")
    rows = []
    for counting in COUNTINGS:
        overall, per_bin = [], {k: [] for k in range(e.size - 1)}
        for r in runs:
            seqs = mot_sequences(r, counting=counting, match_m=params.match_m)
            bins = np.digitize(r.frames["density"].to_numpy(), e) - 1
            counts, per_label = count_mot(*seqs, match_m=params.match_m, frame_groups=bins)
            overall.append(counts)
            for k in per_bin:
                if k in per_label:
                    per_bin[k].append(per_label[k])
        if overall:
            rows.append({"counting": counting, "scope": "overall", "lo": e[0], "hi": e[-1],
                         **clear_mot(overall)})
        rows += [{"counting": counting, "scope": f"{e[k]:g}-{e[k + 1]:g}", "lo": e[k],
                  "hi": e[k + 1], **clear_mot(parts)} for k, parts in per_bin.items() if parts]
    return pd.DataFrame(rows)
