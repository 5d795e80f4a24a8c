"""The evaluation protocol around Algorithm 1 (D4.3 2.2.6.4.3): robot-frames, floor, prior, spacing.

For each test pedestrian (the last ``test_fraction`` of agents by first appearance) a robot
replaces it and follows its track; every ``every_s`` seconds it scans the crowd
(crowdkit.sensing), finds the communities of the robot and the known agents from their strong
ties, imputes H hypotheses (:func:`~crowdkit.imputation.sampling.impute_crowd`) and the PCF
baseline, and scores each method's agent set (robot + known + virtual) by the MSE between its
Gaussian occupancy map (sigma = ``kde_sigma_m``) and the map of every true agent, on a window of
``window_half_m`` around the robot clipped to the scene's bounding box. What the robot knows
(``perception``, D4.3's ``tracked`` by default; ``compare_perception``, ``ablation``):
crowdkit.imputation.knowledge. Velocities undefined in the data count as 0 m/s.

Calibrations learned on the training split (ours; D4.3 does not say, the reference code has
none): the walkable floor (:func:`walkable_floor`, within ``walkable_margin_m`` of a training
position; ours and PCF fill only blind walkable cells); the prior occupancy P0 from rho_bar
(:func:`mean_density`, others within 2 m of a pedestrian, 1/m^2): q = P0 B prod F_i, so D4.3's
stop max q < eps_s is max(B prod F_i) < eps_s / P0, with ``prior_occupancy`` "kernel"
(:func:`kernel_occupancy`, P0 = 1 - exp(-rho_bar pi r_k^2)), "density" (P0 = rho_bar pi r_b^2)
or "none"; the spacing (:func:`rsa_separation_m`, ``min_separation_m="density"``:
d = 2 sqrt(0.547 / (pi rho_bar)), random sequential packing's jamming at the crowd's density).
``unknown_ties``, ``stop_rule="expected_count"`` (N = round(rho_bar A) agents) and the measured
reasons: docs/imputation.md. :func:`evaluate_robots` runs the robots on several processes.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import partial
from typing import Literal

import numpy as np
import pandas as pd
from scipy.ndimage import binary_dilation
from scipy.spatial import cKDTree

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.baselines import PCFParams, PCFPrior, impute_pcf, learn_pcf_prior
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.imputation.knowledge import (
    SETTINGS,
    TRACKED,
    RobotFrame,
    ground_truth_frames,
    oracle_frames,
    tracked_frames,
)
from crowdkit.imputation.likelihood import TieLookup
from crowdkit.imputation.plot import ImputationFrame
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.imputation.territory import TerritoryParams, territory_at
from crowdkit.metrics.density import local_density
from crowdkit.parallel import parallel_map
from crowdkit.perception.chain import PerceptionParams
from crowdkit.perception.evaluation import distances, match_points
from crowdkit.perception.track import track_sequence
from crowdkit.sensing.blindspot import blind_spot_grid, scene_grid, window_grid
from crowdkit.sensing.robot import LidarSensor, choose_robots
from crowdkit.ties.communities import find_communities, strong_pairs_by_frame
from crowdkit.ties.ties import TieParams, complete_windows

__all__ = ["METHODS", "SETTINGS", "UNKNOWN_TIES", "RSA_JAMMING_COVERAGE", "ProtocolParams",
           "WalkableFloor", "Calibration", "FrameResult", "DatasetInputs", "RobotInputs",
           "walkable_floor", "mean_density", "prior_occupancy", "rsa_separation_m",
           "expected_count", "calibrate", "frame_params", "robot_schedule", "frame_seed",
           "settings", "communities", "evaluate_robot_frame", "prepare_inputs", "robot_frames",
           "evaluate_robot",
           "evaluate_robots"]

METHODS = ("ours", "pcf", "vanilla_mot")
UNKNOWN_TIES = ("territory", "own_community")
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
    prior_occupancy: Literal["density", "kernel", "none"] = "kernel"
    min_separation_m: float | Literal["density"] = "density"
    stop_rule: Literal["eps_s", "n_tries", "expected_count"] = "eps_s"
    pdf_style: Literal["d43", "reference"] = "d43"
    perception: Literal["ground_truth", "oracle", "tracked_noise_free", "tracked"] = "tracked"
    compare_perception: bool = True
    ablation: bool = False
    unknown_ties: Literal["territory", "own_community"] = "territory"
    track_memory: bool = False

    def __post_init__(self) -> None:
        positive = ("every_s", "window_half_m", "cells_per_m", "kde_sigma_m", "density_radius_m")
        for name in positive:
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise InputError(f"{name} must be > 0, got {getattr(self, name)!r}", argument=name)
        for name in ("walkable_margin_m", "scene_margin_m"):
            if not getattr(self, name) >= 0:
                raise InputError(f"{name} must be >= 0, got {getattr(self, name)!r}", argument=name)
        choices = {"prior_occupancy": ("density", "kernel", "none"),
                   "pdf_style": ("d43", "reference"),
                   "stop_rule": ("eps_s", "n_tries", "expected_count"),
                   "perception": SETTINGS, "compare_perception": (True, False),
                   "ablation": (True, False), "unknown_ties": UNKNOWN_TIES,
                   "track_memory": (True, False)}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise InputError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}",
                                 argument=name)
        sep = self.min_separation_m
        if sep != "density" and (isinstance(sep, (str, bool)) or not sep >= 0):
            raise InputError("min_separation_m must be 'density' or a distance >= 0 m, "
                             f"got {sep!r}",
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
        """The mask on ``window`` (same lattice as the floor's grid);
        outside counts as not walkable."""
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
    parts = [np.asarray(xy, dtype=float).reshape(-1, 2) for xy in frames]
    n = sum(len(p) for p in parts)
    if n == 0:
        return 0.0
    # one tree over (x, y, frame index * 3 r): pairs never span two frames
    z = np.concatenate([np.full(len(p), 3.0 * radius_m * k) for k, p in enumerate(parts)])
    pairs = cKDTree(np.column_stack([np.concatenate(parts), z])).query_pairs(
        radius_m, output_type="ndarray")
    return 2 * len(pairs) / n / (np.pi * radius_m ** 2)


def prior_occupancy(rho_bar: float, *, body_radius_m: float) -> float:
    """P0 = min(1, rho_bar pi r_b^2): the chance that a body-sized disk holds a pedestrian."""
    if not (rho_bar >= 0 and body_radius_m > 0):
        raise InputError(f"need rho_bar >= 0 and body_radius_m > 0, got {rho_bar!r}, "
                         f"{body_radius_m!r}", argument="body_radius_m")
    return float(min(1.0, rho_bar * np.pi * body_radius_m ** 2))


def kernel_occupancy(rho_bar: float, *, kde_sigma_m: float) -> float:
    """P0 = 1 - exp(-rho_bar pi r_k^2), r_k = 2 sigma sqrt(ln 2): the chance that a pedestrian
    (Poisson at density rho_bar) stands within r_k of a point, the distance within which a
    virtual agent lowers the occupancy-map error of a person it stands for (kernel sigma)."""
    return float(1.0 - np.exp(-rho_bar * np.pi * kernel_radius_m(kde_sigma_m) ** 2))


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
    p0 = {"none": lambda: 1.0,
          "density": lambda: prior_occupancy(rho, body_radius_m=body_radius_m),
          "kernel": lambda: kernel_occupancy(rho, kde_sigma_m=protocol.kde_sigma_m)}[
        protocol.prior_occupancy]()
    sep = (rsa_separation_m(rho) if protocol.min_separation_m == "density"
           else float(protocol.min_separation_m))
    return Calibration(scene, floor, float(rho), p0, sep)


def frame_params(algorithm: ImputationParams, *, protocol: ProtocolParams, calibration: Calibration,
                 grid: Grid | None = None, blind: np.ndarray | None = None,
                 robot_xy=None) -> ImputationParams:
    """Algorithm 1's parameters for one robot-frame: eps_s / P0, the calibrated spacing and,
    with ``stop_rule="expected_count"``, n_tries = :func:`expected_count`
    (needs grid, blind, robot_xy)."""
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
    """The perception settings a run scores: the chosen one first; with ``compare_perception``
    also ground_truth (tracked if ground_truth is chosen); with ``ablation`` all four."""
    if protocol.ablation:
        rest = SETTINGS
    elif protocol.compare_perception:
        rest = ("ground_truth",) if protocol.perception != "ground_truth" else ("tracked",)
    else:
        rest = ()
    return (protocol.perception, *[s for s in rest if s != protocol.perception])


@contextmanager
def _timed(timings: dict | None, part: str):
    """Adds the seconds of the block to ``timings[part]`` (no-op without ``timings``)."""
    if timings is None:
        yield
        return
    t0 = time.perf_counter()
    yield
    timings[part] = timings.get(part, 0.0) + time.perf_counter() - t0


def communities(rf: RobotFrame, *, rule: str, territory: TerritoryParams) -> np.ndarray:
    """Community label of the robot and each known agent (robot first), from the frame's strong
    ties. An agent with unknown ties (``rf.unknown``) joins, with ``rule="territory"``
    (default), the community whose territory it stands in (the territories of the others, as a
    virtual agent joins one, Algorithm 1 line 23); with ``"own_community"`` it is a community
    of its own (no tie: D4.3 read literally, which splits a group a young track belongs to)."""
    graph_ids = np.concatenate([[rf.robot_id], rf.known_ids])
    sp = rf.strong_pairs
    pairs = sp[np.isin(sp[:, 0], graph_ids) & np.isin(sp[:, 1], graph_ids)]
    if rule == "own_community" or not rf.unknown.any():
        return find_communities(agent_ids=graph_ids, strong_pairs=pairs)
    known = np.concatenate([[True], ~rf.unknown])
    pairs = pairs[np.isin(pairs, graph_ids[known]).all(axis=1)]
    labels = np.empty(graph_ids.size, np.int64)
    labels[known] = find_communities(agent_ids=graph_ids[known], strong_pairs=pairs)
    xy = np.vstack([rf.robot_xy[None], rf.known_xy])
    v = np.vstack([rf.robot_v[None], rf.known_v])
    labels[~known] = territory_at(xy[~known], agents_xy=xy[known], agents_v=v[known],
                                  community=labels[known], params=territory)
    return labels


def kernel_radius_m(kde_sigma_m: float) -> float:
    """r_k = 2 sigma sqrt(ln 2): a virtual agent closer than r_k to a person lowers the squared
    error of two Gaussian maps of width sigma (their overlap exp(-d^2 / 4 sigma^2) > 1/2)."""
    return float(2.0 * kde_sigma_m * np.sqrt(np.log(2.0)))


def _missing(rf: RobotFrame, inside: np.ndarray, match_m: float = 0.5) -> np.ndarray:
    """Positions of the persons in the window that no known agent stands for (no known agent
    within ``match_m`` in a one-to-one matching)."""
    i, j, _ = match_points(rf.known_xy, rf.truth_xy, match_m=match_m)
    free = inside.copy()
    free[j] = False
    return rf.truth_xy[free]


@dataclass(frozen=True, eq=False)
class FrameResult:
    """The scores of one robot-frame (``rows``: one dict per method and hypothesis) and the
    frame drawn in Figure 24 (``example``), with its number of occluded pedestrians."""

    rows: list[dict]
    example: ImputationFrame
    n_occluded: int


def evaluate_robot_frame(rf: RobotFrame, *, calibration: Calibration, protocol: ProtocolParams,
                         algorithm: ImputationParams, histograms: TieLookup, pcf_prior: PCFPrior,
                         pcf: PCFParams = PCFParams(), seed: int = 0,
                         timings: dict | None = None) -> FrameResult:
    """Impute one robot-frame with ours (H hypotheses) and PCF and score them and Vanilla-MOT;
    ``timings`` (optional) accumulates the seconds of each part of the work."""
    robot_xy, robot_v = rf.robot_xy, rf.robot_v
    with _timed(timings, "blind spot"):
        grid = window_grid(origin=robot_xy, half_size_m=protocol.window_half_m,
                           cells_per_m=protocol.cells_per_m, clip_to=calibration.scene)
        blind = blind_spot_grid(scan=rf.scan, grid=grid) & calibration.floor.on(grid)
    memory = protocol.track_memory and len(rf.remembered_ids) > 0
    if memory:   # the tracker's kept, unreported tracks: ours starts from them
        rf = replace(rf, known_ids=np.concatenate([rf.known_ids, rf.remembered_ids]),
                     known_xy=np.vstack([rf.known_xy, rf.remembered_xy]),
                     known_v=np.vstack([rf.known_v, rf.remembered_v]),
                     unknown=np.concatenate([rf.unknown, np.zeros(len(rf.remembered_ids), bool)]))
    with _timed(timings, "communities"):
        labels = communities(rf, rule=protocol.unknown_ties, territory=algorithm.territory)
    s = frame_seed(seed, rf.robot_id, rf.frame)
    with _timed(timings, "algorithm 1"):
        params = frame_params(algorithm, protocol=protocol, calibration=calibration, grid=grid,
                              blind=blind, robot_xy=robot_xy)
        hyps = impute_crowd(grid=grid, blind=blind, robot_xy=robot_xy, robot_v=robot_v,
                            agents_xy=rf.known_xy, agents_v=rf.known_v, community=labels[1:],
                            histograms=histograms, params=params, seed=s,
                            robot_community=int(labels[0]))
    if memory:
        n_known = len(rf.known_ids) - len(rf.remembered_ids)
        hyps = [replace(h, positions=np.vstack([rf.known_xy[n_known:], h.positions])) for h in hyps]
        rf = replace(rf, known_ids=rf.known_ids[:n_known], known_xy=rf.known_xy[:n_known],
                     known_v=rf.known_v[:n_known], unknown=rf.unknown[:n_known])
    known = np.vstack([robot_xy[None], rf.known_xy])
    with _timed(timings, "pcf"):
        pcf_xy = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=pcf_prior, params=pcf,
                            seed=s)
    sigma = protocol.kde_sigma_m
    with _timed(timings, "kde maps"):
        truth = occupancy_map(grid=grid, agents_xy=np.vstack([robot_xy[None], rf.truth_xy]),
                              sigma_m=sigma)
        known_map = occupancy_map(grid=grid, agents_xy=known, sigma_m=sigma)
        maps = [occupancy_map(grid=grid, agents_xy=v, sigma_m=sigma)
                for v in [pcf_xy] + [h.positions for h in hyps]]
    with _timed(timings, "mse"):
        mse = [occupancy_mse(truth=truth, predicted=known_map)]
        mse += [occupancy_mse(truth=truth, predicted=known_map + m) for m in maps]

    inside = grid.cell_of(rf.truth_xy)[2]
    missing = _missing(rf, inside)
    r_k = kernel_radius_m(sigma)

    def hits(virtual) -> int:
        """Virtual agents within r_k of a person the robot does not know."""
        if not (len(virtual) and len(missing)):
            return 0
        return int((distances(virtual, missing).min(axis=1) < r_k).sum())

    common = {"robot_id": rf.robot_id, "frame": rf.frame,
              "density": float(local_density(at_xy=robot_xy, agents_xy=rf.truth_xy)),
              "n_true": int(inside.sum()) + 1, "n_detected": int(len(rf.known_ids)),
              "n_missing": int(len(missing)), "n_unknown_ties": int(rf.unknown.sum()),
              "n_communities": int(np.unique(labels).size),
              "n_blind_cells": int(blind.sum()), "n_cells": int(blind.size)}
    rows = [{**common, "method": "vanilla_mot", "hypothesis": 0, "n_imputed": 0, "n_hits": 0,
             "mse": mse[0]},
            {**common, "method": "pcf", "hypothesis": 0, "n_imputed": len(pcf_xy),
             "n_hits": hits(pcf_xy), "mse": mse[1]}]
    rows += [{**common, "method": "ours", "hypothesis": h, "n_imputed": len(hyp.positions),
              "n_hits": hits(hyp.positions), "mse": mse[2 + h]} for h, hyp in enumerate(hyps)]
    occluded = int(inside.sum()) - int(len(rf.known_ids))
    example = ImputationFrame(
        grid=grid, robot_xy=robot_xy, truth_xy=rf.truth_xy, detected_xy=rf.known_xy,
        blind=blind, q=np.asarray(hyps[0].q), imputed_xy=hyps[0].positions,
        title=f"robot {rf.robot_id}, frame {rf.frame}: {occluded} occluded, "
              f"{len(hyps[0].positions)} imputed")
    return FrameResult(rows, example, occluded)


@dataclass(frozen=True, eq=False)
class DatasetInputs:
    """What every robot of one recording shares: the recording, what the protocol learned on
    its training split, the methods' parameters and the sensor; ``realism``: the perception
    chain's range noise and dropped returns (the tracked setting's scan)."""

    traj: pd.DataFrame
    calibration: Calibration
    protocol: ProtocolParams
    algorithm: ImputationParams
    histograms: TieLookup
    pcf_prior: PCFPrior
    pcf: PCFParams
    sensor: LidarSensor
    tie_params: TieParams
    realism: PerceptionParams
    seed: int = 0


@dataclass(frozen=True, eq=False)
class RobotInputs:
    """One robot: its imputation ``frames`` and what each setting needs. ``strong_pairs`` /
    ``complete``: frame -> strong-tie pairs / ids with a complete tie window, from the whole
    recording (ground_truth); ``seen``: (frame, agent_id) of the persons a noise-free ray hit
    on each perceived frame (oracle); ``tracks``: setting -> this robot's kept tracks (the
    tracked settings); ``perceived_frames``: the frames the perception stage ran on."""

    robot_id: int
    frames: np.ndarray
    strong_pairs: dict
    complete: dict
    seen: pd.DataFrame | None = None
    tracks: dict | None = None
    perceived_frames: np.ndarray | None = None


def prepare_inputs(traj: pd.DataFrame, *, protocol: ProtocolParams, algorithm: ImputationParams,
                   pcf: PCFParams, sensor: LidarSensor, tie_params: TieParams,
                   histograms: TieLookup, train_frames, ties: pd.DataFrame,
                   perceived: pd.DataFrame | None = None, tracks: dict | None = None,
                   truth: pd.DataFrame | None = None,
                   realism: PerceptionParams = PerceptionParams(), seed: int = 0
                   ) -> tuple[DatasetInputs, list[RobotInputs]]:
    """The protocol's inputs for one recording: calibration and PCF prior on ``train_frames``,
    the test robots (:func:`robot_schedule`) and what each setting needs of them.

    ``ties``: the recording's classified ties (frame, i, j, tie: compute_ties); from the
    perception stage, for the settings other than ground_truth: ``perceived`` (robot_id,
    frame) the perceived frames, ``tracks`` setting -> kept tracks of every robot (robot_id,
    frame, track_id, ..., reported), ``truth`` (robot_id, frame, agent_id, visible).
    """
    sets = settings(protocol)
    calib = calibrate(traj, train_frames, protocol=protocol, body_radius_m=sensor.body_radius_m)
    train = traj[traj[S.FRAME].isin(np.asarray(train_frames))].sort_values(S.FRAME, kind="stable")
    pcf_prior = learn_pcf_prior(frames=np.split(
        train[[S.X, S.Y]].to_numpy(float), np.flatnonzero(np.diff(train[S.FRAME].to_numpy())) + 1))
    schedule = robot_schedule(traj, protocol=protocol, seed=seed)
    frames = np.unique(np.concatenate([f for _, f in schedule])) if schedule else np.zeros(0)
    strong = strong_pairs_by_frame(ties[ties["frame"].isin(frames)])
    done = complete_windows(traj, params=tie_params)
    done = done[done[S.FRAME].isin(frames)]
    complete = {int(f): g[S.AGENT_ID].to_numpy(np.int64) for f, g in done.groupby(S.FRAME)}

    def by_robot(table):
        return {} if table is None else {int(r): g for r, g in table.groupby("robot_id")}

    need = [s for s in sets if s != "ground_truth"]
    missing = [name for name, v in (("perceived", perceived), ("truth", truth))
               if need and v is None and (name == "perceived" or "oracle" in sets)]
    missing += [s for s in need if s in TRACKED and s not in (tracks or {})]
    if missing:
        raise InputError(f"the settings {need} need the perception stage's {missing}",
                         argument=missing[0])
    perceived_of = {r: g[S.FRAME].to_numpy(np.int64) for r, g in by_robot(perceived).items()}
    seen = by_robot(None if truth is None else truth[truth["visible"].to_numpy(bool)])
    tracked = {s: by_robot(t) for s, t in (tracks or {}).items() if s in sets}
    robots = []
    for rid, fr in schedule:
        if need and rid not in perceived_of:
            raise InputError(f"robot {rid} was not perceived: the perception stage's robots "
                             "must cover the impute stage's", argument="robots")
        robots.append(RobotInputs(
            robot_id=rid, frames=fr,
            strong_pairs={int(f): strong[int(f)] for f in fr if int(f) in strong},
            complete={int(f): complete[int(f)] for f in fr if int(f) in complete},
            seen=seen.get(rid), perceived_frames=perceived_of.get(rid),
            tracks={s: t.get(rid, _NO_TRACKS) for s, t in tracked.items()}))
    data = DatasetInputs(traj=traj, calibration=calib, protocol=protocol, algorithm=algorithm,
                         histograms=histograms, pcf_prior=pcf_prior, pcf=pcf, sensor=sensor,
                         tie_params=tie_params, realism=realism, seed=seed)
    return data, robots


_NO_TRACKS = track_sequence([], [], [])  # the tracker's empty table: its columns and dtypes


def robot_frames(setting: str, robot: RobotInputs, data: DatasetInputs) -> Iterator[RobotFrame]:
    """The robot-frames of ``robot`` as ``setting`` (crowdkit.imputation.knowledge) knows them."""
    common = dict(robot_id=robot.robot_id, frames=robot.frames, sensor=data.sensor)
    if setting == "ground_truth":
        return ground_truth_frames(data.traj, strong_pairs=robot.strong_pairs,
                                   complete=robot.complete, **common)
    if setting == "oracle":
        return oracle_frames(data.traj, seen=robot.seen, tie_params=data.tie_params, **common)
    return tracked_frames(data.traj, tracks=robot.tracks[setting],
                          perceived_frames=robot.perceived_frames, tie_params=data.tie_params,
                          realism=data.realism if setting == "tracked" else None,
                          seed=data.seed, **common)


def evaluate_robot(robot: RobotInputs, data: DatasetInputs, *, n_examples: int = 3,
                   timings: dict | None = None) -> tuple[list[dict], list[dict]]:
    """Every robot-frame of one robot in every setting of the protocol: the score rows (with
    their ``perception`` setting) and its ``n_examples`` most occluded robot-frames, each a
    dict setting -> FrameResult (occlusion by the sensor's rays: ground_truth if scored)."""
    sets = settings(data.protocol)
    by = "ground_truth" if "ground_truth" in sets else sets[0]
    rows, frames = [], {}
    for setting in sets:
        it = robot_frames(setting, robot, data)
        while True:
            with _timed(timings, "known agents and ties"):
                rf = next(it, None)
            if rf is None:
                break
            res = evaluate_robot_frame(rf, calibration=data.calibration, protocol=data.protocol,
                                       algorithm=data.algorithm, histograms=data.histograms,
                                       pcf_prior=data.pcf_prior, pcf=data.pcf, seed=data.seed,
                                       timings=timings)
            rows.extend({"perception": setting, **r} for r in res.rows)
            frames.setdefault(rf.frame, {})[setting] = res
    worst = sorted(frames, key=lambda f: -frames[f][by].n_occluded)[:n_examples]
    return rows, [frames[f] for f in worst]


def evaluate_robots(robots: list[RobotInputs], data: DatasetInputs, *, workers: int = 1,
                    n_examples: int = 3, done=None) -> list[tuple[list[dict], list[dict]]]:
    """:func:`evaluate_robot` for each robot, in order, on ``workers`` processes (0: every
    core; crowdkit.parallel). Each robot-frame has its own seed (:func:`frame_seed`), so the
    results do not depend on the number of workers. ``done(1)`` is called as robots finish."""
    return parallel_map(partial(evaluate_robot, data=data, n_examples=n_examples), robots,
                        workers=workers, done=done)
