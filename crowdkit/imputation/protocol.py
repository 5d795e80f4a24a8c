"""The evaluation protocol around Algorithm 1 (D4.3 2.2.6.4.3): robot-frames, floor, prior, spacing.

For each test pedestrian (the last ``test_fraction`` of agents by first appearance) a robot
replaces it and follows its track; once every ``every_s`` seconds of the track it scans the
crowd (crowdkit.sensing), finds the communities of the robot and the detected agents from their
strong ties, imputes H hypotheses (:func:`~crowdkit.imputation.sampling.impute_crowd`) and the
PCF baseline, and scores each method's agent set (robot + detected + virtual) by the MSE between
its Gaussian occupancy map (sigma = ``kde_sigma_m``) and the map of every true agent, on a window
of ``window_half_m`` around the robot clipped to the scene's bounding box.

Three calibrations, learned on the training split, make the result a probability map on the
walkable floor (our choices; the reference code uses neither and D4.3 does not say):

- walkable floor (:func:`walkable_floor`): cells farther than ``walkable_margin_m`` from every
  training-split position count as not walkable (the corridor walls of HERMES, the buildings of
  ETH); ours and PCF fill only blind *and* walkable cells (the robot knows its map);
- prior occupancy (:func:`prior_occupancy`) P0 = rho_bar pi r_b^2, the probability that a
  body-sized disk (r_b = the sensor's ``body_radius_m``) in the crowd holds a pedestrian, with
  rho_bar (:func:`mean_density`) the mean density of others within 2 m of a pedestrian:
  q(x) = P0 B(x) prod_i F_i(x), the mean-1 tie densities acting as likelihood ratios. D4.3's
  stopping rule max q < eps_s (50 %, a probability) is then applied as max(B prod F) < eps_s / P0
  on the library's uncalibrated product; ``prior_occupancy="none"`` gives P0 = 1;
- spacing (:func:`rsa_separation_m`): no virtual agent closer than d to any agent; with
  ``min_separation_m="density"`` d = 2 sqrt(0.547 / (pi rho_bar)), the disk diameter at which
  random sequential packing jams (coverage 0.547) at the crowd's own density. Sampling at local
  maxima of q otherwise packs the blind spots at body contact (d = 0.5 m), far denser than any
  crowd: on bo-360-090-090 (24 robot-frames) d = 0.5 m imputes 56 agents per frame and raises
  the MSE 3.5-fold over Vanilla-MOT, d = 1.14 m imputes 10 and lowers it by 44 %.

Perception (D4.3 2.2.6.1; ``perception``): with ``"tracked"`` (D4.3's setting, the default) the
robot knows only what its perception chain reports (:func:`tracked_robot_frames`): the scan is
the perceived one (crowdkit.perception: legs at 40 cm, range noise, dropped returns), the known
agents are the tracker's confirmed tracks at their estimated positions and velocities, their
ties and communities come from the track histories, and Vanilla-MOT is the tracker's output.
With ``"ground_truth"`` (:func:`robot_frames`) a pedestrian hit by ``min_hits`` rays of the
``sensor`` scan counts as detected and brings its true position, velocity and history (the
reference code's track override). ``compare_perception`` asks the stage to score the other
setting too, on the same robot-frames with the same seeds.

``stop_rule="expected_count"`` (our option, :func:`expected_count`) stops after
N = round(rho_bar A) agents, A the blind walkable area within r_nav of the robot.
Velocities undefined in the data (a track's first sample) count as 0 m/s.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import pandas as pd
from scipy.ndimage import binary_dilation
from scipy.spatial import cKDTree

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.baselines import PCFParams, PCFPrior, impute_pcf
from crowdkit.imputation.evaluation import local_density, occupancy_map, occupancy_mse
from crowdkit.imputation.likelihood import TieLookup
from crowdkit.imputation.plot import ImputationFrame
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.sensing.blindspot import blind_spot_grid, scene_grid, window_grid
from crowdkit.sensing.lidar import Scan
from crowdkit.sensing.robot import LidarSensor, choose_robots, sense_crowd
from crowdkit.perception.chain import PerceptionParams, perceived_scan
from crowdkit.ties.communities import find_communities, strong_pairs_by_frame
from crowdkit.ties.ties import TieParams, compute_ties

__all__ = ["METHODS", "RSA_JAMMING_COVERAGE", "ProtocolParams", "WalkableFloor", "Calibration",
           "RobotFrame", "FrameResult", "walkable_floor", "mean_density", "prior_occupancy",
           "rsa_separation_m", "expected_count", "calibrate", "frame_params", "robot_schedule",
           "robot_frames", "evaluate_robot_frame", "frame_seed", "PERCEPTION", "PerceivedAgents",
           "tracked_robot_frames", "settings"]

METHODS = ("ours", "pcf", "vanilla_mot")
PERCEPTION = ("tracked", "ground_truth")
TRACK_ID_OFFSET = 1_000_000_000  # agent id of track k in tie tables: offset + k (never an agent's)
RSA_JAMMING_COVERAGE = 0.547  # random sequential adsorption of disks in the plane


@dataclass(frozen=True)
class ProtocolParams:
    """The protocol's settings (conf/impute names them alike).

    ``min_separation_m`` and ``stop_rule`` set the ImputationParams fields of the same names for
    each robot-frame; they also accept the protocol's values "density" and "expected_count".
    """

    test_fraction: float = 0.3
    max_robots: int | None = None
    every_s: float = 1.0
    max_frames_per_robot: int | None = None
    window_half_m: float = 8.5
    cells_per_m: float = 8.0
    kde_sigma_m: float = 0.5
    walkable_margin_m: float = 0.5
    scene_margin_m: float = 0.5
    density_radius_m: float = 2.0
    prior_occupancy: Literal["density", "none"] = "density"
    min_separation_m: float | Literal["density"] = "density"
    stop_rule: Literal["eps_s", "n_tries", "expected_count"] = "eps_s"
    pdf_style: Literal["d43", "reference"] = "d43"
    perception: Literal["tracked", "ground_truth"] = "tracked"
    compare_perception: bool = True

    def __post_init__(self) -> None:
        positive = ("every_s", "window_half_m", "cells_per_m", "kde_sigma_m", "density_radius_m")
        for name in positive:
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise InputError(f"{name} must be > 0, got {getattr(self, name)!r}", argument=name)
        for name in ("walkable_margin_m", "scene_margin_m"):
            if not getattr(self, name) >= 0:
                raise InputError(f"{name} must be >= 0, got {getattr(self, name)!r}", argument=name)
        choices = {"prior_occupancy": ("density", "none"), "pdf_style": ("d43", "reference"),
                   "stop_rule": ("eps_s", "n_tries", "expected_count"),
                   "perception": PERCEPTION, "compare_perception": (True, False)}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise InputError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}",
                                 argument=name)
        sep = self.min_separation_m
        if sep != "density" and (isinstance(sep, (str, bool)) or not sep >= 0):
            raise InputError(f"min_separation_m must be 'density' or a distance >= 0 m, got {sep!r}",
                             argument="min_separation_m")
        for name in ("max_robots", "max_frames_per_robot"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or int(v) < 0):
                raise InputError(f"{name} must be None or >= 0, got {v!r}", argument=name)
        if not 0.0 < self.test_fraction <= 1.0:
            raise InputError(f"test_fraction must be in (0, 1], got {self.test_fraction!r}",
                             argument="test_fraction")


@dataclass(frozen=True, eq=False)   # holds an array: compare fields, not records
class WalkableFloor:
    """Boolean (ny, nx) ``mask`` on the scene ``grid``: True where the crowd can walk."""

    grid: Grid
    mask: np.ndarray

    def on(self, window: Grid) -> np.ndarray:
        """The mask on ``window`` (same lattice as the floor's grid); outside counts as not walkable."""
        if window.cells_per_m != self.grid.cells_per_m:
            raise InputError(f"window has {window.cells_per_m} cells/m, the floor "
                             f"{self.grid.cells_per_m}", argument="window")
        ox = int(round((window.x_min_m - self.grid.x_min_m) * window.cells_per_m))
        oy = int(round((window.y_min_m - self.grid.y_min_m) * window.cells_per_m))
        out = np.zeros(window.shape, dtype=bool)
        y0, y1 = max(oy, 0), min(oy + window.ny, self.grid.ny)
        x0, x1 = max(ox, 0), min(ox + window.nx, self.grid.nx)
        if y1 > y0 and x1 > x0:
            out[y0 - oy:y1 - oy, x0 - ox:x1 - ox] = self.mask[y0:y1, x0:x1]
        return out


def walkable_floor(*, grid: Grid, points_xy, margin_m: float) -> WalkableFloor:
    """Cells of ``grid`` within ``margin_m`` (disk, in whole cells) of a cell holding a point."""
    p = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    if not np.isfinite(p).all():
        raise InputError("points_xy has non-finite positions", argument="points_xy")
    if not margin_m >= 0:
        raise InputError(f"margin_m must be >= 0, got {margin_m!r}", argument="margin_m")
    iy, ix, inside = grid.cell_of(p)
    mask = np.zeros(grid.shape, dtype=bool)
    mask[iy[inside], ix[inside]] = True
    r = int(np.ceil(margin_m * grid.cells_per_m))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return WalkableFloor(grid, binary_dilation(mask, structure=(xx ** 2 + yy ** 2) <= r * r))


def mean_density(frames: Iterable[np.ndarray], *, radius_m: float = 2.0) -> float:
    """rho_bar [1/m^2]: the mean number of others within ``radius_m`` of a pedestrian, per
    pi radius_m^2, over every pedestrian of every frame ((n, 2) positions per frame)."""
    if not radius_m > 0:
        raise InputError(f"radius_m must be > 0, got {radius_m!r}", argument="radius_m")
    counts, n = 0, 0
    for xy in frames:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if xy.shape[0] == 0:
            continue
        counts += sum(len(c) - 1 for c in cKDTree(xy).query_ball_point(xy, radius_m))
        n += len(xy)
    return counts / max(n, 1) / (np.pi * radius_m ** 2)


def prior_occupancy(rho_bar: float, *, body_radius_m: float) -> float:
    """P0 = min(1, rho_bar pi r_b^2): the chance that a body-sized disk holds a pedestrian."""
    if not (rho_bar >= 0 and body_radius_m > 0):
        raise InputError(f"need rho_bar >= 0 and body_radius_m > 0, got {rho_bar!r}, "
                         f"{body_radius_m!r}", argument="body_radius_m")
    return float(min(1.0, rho_bar * np.pi * body_radius_m ** 2))


def rsa_separation_m(rho_bar: float) -> float:
    """d = 2 sqrt(0.547 / (pi rho_bar)): the spacing of disks jammed by random sequential
    adsorption at density rho_bar [1/m^2] (rho_bar is floored at 1e-6 /m^2)."""
    return float(2.0 * np.sqrt(RSA_JAMMING_COVERAGE / (np.pi * max(rho_bar, 1e-6))))


def expected_count(*, grid: Grid, blind: np.ndarray, robot_xy, r_nav_m: float,
                   rho_bar: float) -> int:
    """N = round(rho_bar A), A [m^2] the area of the blind cells whose centre is within r_nav."""
    cx, cy = grid.centers()
    near = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) <= r_nav_m
    return int(round(rho_bar * float((np.asarray(blind, bool) & near).sum()) * grid.cell_m ** 2))


@dataclass(frozen=True, eq=False)
class Calibration:
    """What the protocol learns from the training split of one recording."""

    scene: Grid                 # the recording's bounding box (+ scene_margin_m), on the lattice
    floor: WalkableFloor
    rho_bar_per_m2: float
    prior_occupancy: float      # P0 (1 with prior_occupancy="none")
    min_separation_m: float


def calibrate(traj: pd.DataFrame, train_frames, *, protocol: ProtocolParams,
              body_radius_m: float) -> Calibration:
    """Scene box, walkable floor, rho_bar, P0 and the spacing from the frames ``train_frames``."""
    part = traj[traj[S.FRAME].isin(np.asarray(train_frames))]
    if part.empty:
        raise InputError("no row of the trajectory table lies in the training frames",
                         argument="train_frames")
    scene = scene_grid(points=traj[[S.X, S.Y]].to_numpy(float), margin_m=protocol.scene_margin_m,
                       cells_per_m=protocol.cells_per_m)
    floor = walkable_floor(grid=scene, points_xy=part[[S.X, S.Y]].to_numpy(float),
                           margin_m=protocol.walkable_margin_m)
    rho = mean_density((g[[S.X, S.Y]].to_numpy(float) for _, g in part.groupby(S.FRAME)),
                       radius_m=protocol.density_radius_m)
    if not rho > 0:
        raise InputError(f"{traj.attrs.get(S.META_SOURCE, 'trajectory table')}: no two agents "
                         f"of the training frames come within density_radius_m = "
                         f"{protocol.density_radius_m:g} m: the crowd density, and the prior "
                         "occupancy P0 with it, is 0 (too few agents to impute a crowd)")
    p0 = 1.0 if protocol.prior_occupancy == "none" else prior_occupancy(
        rho, body_radius_m=body_radius_m)
    sep = (rsa_separation_m(rho) if protocol.min_separation_m == "density"
           else float(protocol.min_separation_m))
    return Calibration(scene, floor, float(rho), p0, sep)


def frame_params(algorithm: ImputationParams, *, protocol: ProtocolParams, calibration: Calibration,
                 grid: Grid | None = None, blind: np.ndarray | None = None,
                 robot_xy=None) -> ImputationParams:
    """Algorithm 1's parameters for one robot-frame: eps_s / P0, the calibrated spacing and,
    with ``stop_rule="expected_count"``, n_tries = :func:`expected_count` (needs grid, blind,
    robot_xy)."""
    params = replace(algorithm, eps_s=algorithm.eps_s / calibration.prior_occupancy,
                     min_separation_m=calibration.min_separation_m)
    if protocol.stop_rule != "expected_count":
        return replace(params, stop_rule=protocol.stop_rule)
    if grid is None or blind is None or robot_xy is None:
        raise InputError("stop_rule 'expected_count' needs grid, blind and robot_xy",
                         argument="stop_rule")
    return replace(params, stop_rule="n_tries", n_tries=expected_count(
        grid=grid, blind=blind, robot_xy=robot_xy, r_nav_m=algorithm.r_nav_m,
        rho_bar=calibration.rho_bar_per_m2))


def frame_seed(*parts: int) -> int:
    """One 32-bit seed from (run seed, robot id, frame): each robot-frame has its own stream."""
    return int(np.random.SeedSequence([int(x) for x in parts]).generate_state(1)[0])


def robot_schedule(traj: pd.DataFrame, *, protocol: ProtocolParams,
                   seed: int = 0) -> list[tuple[int, np.ndarray]]:
    """(robot_id, frames) per test robot: every ``every_s`` seconds of its track, at most
    ``max_frames_per_robot`` frames; robots without a frame are left out."""
    step = max(1, int(round(protocol.every_s * S.frame_rate(traj))))
    out = []
    for rid in choose_robots(traj, robots="test", max_robots=protocol.max_robots, seed=seed,
                             test_fraction=protocol.test_fraction):
        frames = np.sort(traj.loc[traj[S.AGENT_ID] == rid, S.FRAME].to_numpy())[::step]
        if protocol.max_frames_per_robot is not None:
            frames = frames[: int(protocol.max_frames_per_robot)]
        if frames.size:
            out.append((int(rid), frames))
    return out


def settings(protocol: ProtocolParams) -> tuple[str, ...]:
    """The perception settings a run scores: the chosen one first, then the other if compared."""
    other = [s for s in PERCEPTION if s != protocol.perception]
    return (protocol.perception, *other) if protocol.compare_perception else (protocol.perception,)


@dataclass(frozen=True, eq=False)
class PerceivedAgents:
    """What the tracker reports at one frame: ids (track id + TRACK_ID_OFFSET), positions (n, 2)
    m and velocities (n, 2) m/s, all estimated."""

    ids: np.ndarray
    xy: np.ndarray
    v: np.ndarray


@dataclass(frozen=True, eq=False)
class RobotFrame:
    """One frame seen by the robot: everyone present (ids, positions m, velocities m/s, the robot
    included), who the LiDAR detected, its scan, and the frame's strong-tie pairs (n, 2).

    With ``perceived`` (the tracked setting) the known agents are those tracks, ``detected`` is
    unused and ``strong_pairs`` are pairs of track ids (and the robot's id)."""

    robot_id: int
    frame: int
    ids: np.ndarray
    xy: np.ndarray
    v: np.ndarray
    detected: np.ndarray        # bool per row of ids (never the robot)
    scan: Scan
    strong_pairs: np.ndarray
    perceived: PerceivedAgents | None = None

    @property
    def is_robot(self) -> np.ndarray:
        return self.ids == self.robot_id


def robot_frames(traj: pd.DataFrame, *, robot_id: int, frames, sensor: LidarSensor,
                 strong_pairs: dict[int, np.ndarray] | None = None) -> Iterator[RobotFrame]:
    """Scan the crowd from the robot at each frame (:func:`~crowdkit.sensing.robot.sense_crowd`)
    and yield the robot-frames. ``strong_pairs``: frame -> (n, 2) agent ids of strong ties."""
    table, scans = sense_crowd(traj, robot_id=int(robot_id), frames=frames, return_scans=True,
                               **sensor.sense_kwargs())
    detected = {int(f): g.loc[g["detected"], S.AGENT_ID].to_numpy(np.int64)
                for f, g in table.groupby(S.FRAME)}
    rows = traj[traj[S.FRAME].isin(np.asarray(frames))]
    by_frame = {int(f): g for f, g in rows.groupby(S.FRAME, sort=True)}
    none = np.empty((0, 2), np.int64)
    for f in np.asarray(frames):
        f = int(f)
        at = by_frame[f]
        ids = at[S.AGENT_ID].to_numpy(np.int64)
        det = np.isin(ids, detected.get(f, np.empty(0, np.int64))) & (ids != robot_id)
        yield RobotFrame(robot_id=int(robot_id), frame=f, ids=ids,
                         xy=at[[S.X, S.Y]].to_numpy(float),
                         v=np.nan_to_num(at[[S.VX, S.VY]].to_numpy(float)), detected=det,
                         scan=scans[f], strong_pairs=(strong_pairs or {}).get(f, none))


def _truth_by_frame(traj: pd.DataFrame, frames) -> dict[int, pd.DataFrame]:
    rows = traj[traj[S.FRAME].isin(np.asarray(frames))]
    return {int(f): g for f, g in rows.groupby(S.FRAME, sort=True)}


def track_ties(traj: pd.DataFrame, *, robot_id: int, tracks: pd.DataFrame, frames,
               tie_params: TieParams) -> dict[int, np.ndarray]:
    """Strong ties at ``frames`` among the robot (its own recorded trajectory) and the tracks
    (their estimated histories, agent id = TRACK_ID_OFFSET + track_id), from compute_ties on
    the tracker's frames (sample period: their median time step)."""
    rob = traj[traj[S.AGENT_ID] == robot_id]
    rob = rob[rob[S.FRAME].isin(tracks[S.FRAME].unique())]
    part = pd.DataFrame({
        S.FRAME: tracks[S.FRAME].to_numpy(np.int64), S.T: tracks[S.T].to_numpy(float),
        S.AGENT_ID: TRACK_ID_OFFSET + tracks["track_id"].to_numpy(np.int64),
        S.X: tracks[S.X].to_numpy(float), S.Y: tracks[S.Y].to_numpy(float),
        S.VX: tracks[S.VX].to_numpy(float), S.VY: tracks[S.VY].to_numpy(float)})
    table = pd.concat([rob[list(part.columns)], part], ignore_index=True)
    if table.empty:
        return {}
    table.insert(0, S.SCENE, S.string_column("tracks", len(table)))
    table.insert(0, S.DATASET, S.string_column("tracks", len(table)))
    t = np.unique(table[S.T].to_numpy())
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0 / S.frame_rate(traj)
    table.attrs[S.META_DT] = dt
    ties = compute_ties(table, params=tie_params, frames=frames, rate_hz=1.0 / dt)
    return strong_pairs_by_frame(ties)


def tracked_robot_frames(traj: pd.DataFrame, *, robot_id: int, frames, tracks: pd.DataFrame,
                         perceived_frames, scan: dict, perception: PerceptionParams,
                         tie_params: TieParams, seed: int = 0) -> Iterator[RobotFrame]:
    """The robot-frames of the tracked setting: the perceived scan (``scan`` = sense_crowd
    keyword arguments of the perception scan, realism of ``perception`` drawn as the perception
    chain drew it), the confirmed tracks of this robot at each frame (``tracks``: its rows of
    the perception stage's tracks table, run on ``perceived_frames``) and their ties; ids/xy/v
    stay the ground truth, for scoring only."""
    frames = np.asarray(frames, dtype=np.int64)
    bad = np.setdiff1d(frames, np.asarray(perceived_frames, dtype=np.int64))
    if bad.size:
        raise InputError(f"robot {robot_id}: frames {bad[:3].tolist()} were not perceived (the "
                         "perception stage's frames must include the imputation frames)",
                         argument="frames")
    tracks = tracks.sort_values([S.FRAME, "track_id"], kind="stable")
    _, scans = sense_crowd(traj, robot_id=int(robot_id), frames=frames, return_scans=True, **scan)
    strong = track_ties(traj, robot_id=robot_id, tracks=tracks, frames=frames,
                        tie_params=tie_params)
    truth = _truth_by_frame(traj, frames)
    tf = tracks[S.FRAME].to_numpy()
    lo, hi = np.searchsorted(tf, frames, "left"), np.searchsorted(tf, frames, "right")
    ids = TRACK_ID_OFFSET + tracks["track_id"].to_numpy(np.int64)
    xy = tracks[[S.X, S.Y]].to_numpy(float)
    v = tracks[[S.VX, S.VY]].to_numpy(float)
    none = np.empty((0, 2), np.int64)
    for k, f in enumerate(frames):
        f = int(f)
        at = truth[f]
        a, b = lo[k], hi[k]
        yield RobotFrame(
            robot_id=int(robot_id), frame=f, ids=at[S.AGENT_ID].to_numpy(np.int64),
            xy=at[[S.X, S.Y]].to_numpy(float), v=np.nan_to_num(at[[S.VX, S.VY]].to_numpy(float)),
            detected=np.zeros(len(at), bool),
            scan=perceived_scan(scans[f], perception, seed=seed, robot_id=robot_id, frame=f),
            strong_pairs=strong.get(f, none),
            perceived=PerceivedAgents(ids=ids[a:b], xy=xy[a:b], v=v[a:b]))


@dataclass(frozen=True, eq=False)
class FrameResult:
    """The scores of one robot-frame (``rows``: one dict per method and hypothesis) and the
    frame drawn in Figure 24 (``example``), with its number of occluded pedestrians."""

    rows: list[dict]
    example: ImputationFrame
    n_occluded: int


def evaluate_robot_frame(rf: RobotFrame, *, calibration: Calibration, protocol: ProtocolParams,
                         algorithm: ImputationParams, histograms: TieLookup, pcf_prior: PCFPrior,
                         pcf: PCFParams = PCFParams(), seed: int = 0) -> FrameResult:
    """Impute one robot-frame with ours (H hypotheses) and PCF and score them and Vanilla-MOT."""
    is_robot = rf.is_robot
    if is_robot.sum() != 1:
        raise InputError(f"robot {rf.robot_id} is not present once in frame {rf.frame}",
                         argument="rf")
    robot_xy, robot_v = rf.xy[is_robot][0], rf.v[is_robot][0]
    if rf.perceived is None:
        det = rf.detected & ~is_robot
        known_ids, known_xy, known_v = rf.ids[det], rf.xy[det], rf.v[det]
    else:
        known_ids, known_xy, known_v = rf.perceived.ids, rf.perceived.xy, rf.perceived.v
    grid = window_grid(origin=robot_xy, half_size_m=protocol.window_half_m,
                       cells_per_m=protocol.cells_per_m, clip_to=calibration.scene)
    blind = blind_spot_grid(scan=rf.scan, grid=grid) & calibration.floor.on(grid)

    graph_ids = np.concatenate([[rf.robot_id], known_ids])
    sp = rf.strong_pairs
    pairs = sp[np.isin(sp[:, 0], graph_ids) & np.isin(sp[:, 1], graph_ids)]
    labels = find_communities(agent_ids=graph_ids, strong_pairs=pairs)
    s = frame_seed(seed, rf.robot_id, rf.frame)
    params = frame_params(algorithm, protocol=protocol, calibration=calibration, grid=grid,
                          blind=blind, robot_xy=robot_xy)
    hyps = impute_crowd(grid=grid, blind=blind, robot_xy=robot_xy, robot_v=robot_v,
                        agents_xy=known_xy, agents_v=known_v, community=labels[1:],
                        histograms=histograms, params=params, seed=s,
                        robot_community=int(labels[0]))
    known = np.vstack([robot_xy[None], known_xy])
    pcf_xy = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=pcf_prior, params=pcf,
                        seed=s)

    sigma = protocol.kde_sigma_m
    truth = occupancy_map(grid=grid, agents_xy=rf.xy, sigma_m=sigma)
    known_map = occupancy_map(grid=grid, agents_xy=known, sigma_m=sigma)

    def mse(virtual) -> float:
        return occupancy_mse(truth=truth, predicted=known_map + occupancy_map(
            grid=grid, agents_xy=virtual, sigma_m=sigma))

    inside = grid.cell_of(rf.xy)[2]
    common = {"robot_id": rf.robot_id, "frame": rf.frame,
              "density": float(local_density(at_xy=robot_xy, agents_xy=rf.xy[~is_robot])),
              "n_true": int(inside.sum()), "n_detected": int(len(known_ids)),
              "n_blind_cells": int(blind.sum()), "n_cells": int(blind.size)}
    rows = [{**common, "method": "vanilla_mot", "hypothesis": 0, "n_imputed": 0,
             "mse": occupancy_mse(truth=truth, predicted=known_map)},
            {**common, "method": "pcf", "hypothesis": 0, "n_imputed": len(pcf_xy),
             "mse": mse(pcf_xy)}]
    rows += [{**common, "method": "ours", "hypothesis": h, "n_imputed": len(hyp.positions),
              "mse": mse(hyp.positions)} for h, hyp in enumerate(hyps)]
    occluded = int(inside.sum()) - 1 - int(len(known_ids))
    example = ImputationFrame(
        grid=grid, robot_xy=robot_xy, truth_xy=rf.xy[~is_robot], detected_xy=known_xy,
        blind=blind, q=np.asarray(hyps[0].q), imputed_xy=hyps[0].positions,
        title=f"robot {rf.robot_id}, frame {rf.frame}: {occluded} occluded, "
              f"{len(hyps[0].positions)} imputed")
    return FrameResult(rows, example, occluded)
