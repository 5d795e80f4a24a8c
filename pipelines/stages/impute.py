"""Stage ``impute/<dataset>``: crowd imputation against PCF and Vanilla-MOT (D4.3 2.2.6.4.3).

For each test pedestrian (the last ``test_fraction`` of agents by first appearance) a robot
replaces it and follows its track; once every ``every_s`` seconds of the track it

1. scans the crowd (crowdkit.sensing): who is detected, which cells are blind, on a window of
   ``window_half_m`` around the robot clipped to the scene's bounding box;
2. finds the communities of the robot and the detected agents from their strong ties
   (ground-truth histories of the detected agents, as the reference code's track override);
3. imputes H hypotheses (crowdkit.imputation, Algorithm 1) with the tie histograms of the
   ``ties`` stage (learned on the first 70 % of frames), and the PCF baseline, whose target is
   learned on the same frames;
   Three calibrations make the result a probability map on the walkable floor (our choices; the
   reference code uses neither and D4.3 does not say):
   - walkable floor: cells farther than ``walkable_margin_m`` from every position of the
     training split count as not walkable (the corridor walls of HERMES, the buildings of ETH);
     both ours and PCF fill only blind *and* walkable cells (the robot knows its map);
   - prior occupancy P0 = rho_bar * pi * r_b^2, the probability that a body-sized disk
     (r_b = ``body_radius_m``) in the crowd holds a pedestrian, with rho_bar the training split's
     mean density within 2 m of a pedestrian: q(x) = P0 * B(x) * prod_i F_i(x), the product of
     the mean-1 tie densities acting as likelihood ratios. The stopping rule max q < eps_s (50 %,
     a probability in D4.3) is then applied as max(B prod F) < eps_s / P0 on the library's
     uncalibrated product; ``prior_occupancy: none`` gives P0 = 1, the bare product;
   - spacing: no virtual agent closer than d to any agent, with ``min_separation_m: density``
     d = 2 sqrt(0.547 / (pi rho_bar)), the disk diameter at which random sequential packing
     jams (coverage 0.547) at the crowd's own density rho_bar. Sampling at local maxima of q
     otherwise packs the blind spots at body contact (d = 0.5 m), far denser than any crowd:
     on bo-360-090-090 (24 robot-frames) d = 0.5 m imputes 56 agents per frame and raises the
     MSE 3.5-fold over Vanilla-MOT, d = 1.14 m (density) imputes 10 and lowers it by 44 %.
4. scores each method's agent set (robot + detected + virtual) by the MSE between its Gaussian
   occupancy map (sigma 0.5 m) and the map of every true agent, and records the local density
   at the robot.

Outputs: ``results.parquet`` (robot_id, frame, method, hypothesis, mse, density, counts),
``examples.npz`` (the Figure 24 frames), Figures 23 and 24. Velocities undefined in the data
(a track's first sample) count as 0 m/s for the territory and the robot's heading rule.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import schema as S
from crowdkit.grid import Grid
from crowdkit.imputation.baselines import PCFParams, impute_pcf, learn_pcf_prior
from crowdkit.imputation.evaluation import local_density, occupancy_map, occupancy_mse
from crowdkit.imputation.likelihood import StyledLookup
from crowdkit.imputation.plot import ImputationFrame, plot_imputation_frames, plot_mse_vs_density
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.imputation.territory import TerritoryParams
from crowdkit.sensing.blindspot import blind_spot_grid
from crowdkit.sensing.robot import sense_crowd
from crowdkit.ties.communities import find_communities
from crowdkit.ties.histogram import training_frames
from crowdkit.ties.ties import compute_ties
from pipelines.config import selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.stages import ingest, ties as ties_stage
from pipelines.stages.occlusion import robot_ids

RESULTS = "results.parquet"
EXAMPLES = "examples.npz"
METHODS = ("ours", "pcf", "vanilla_mot")


def build(cfg: DictConfig) -> list[Stage]:
    stages = []
    for ds in selected_datasets(cfg, "impute"):
        params = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "occlusion"),
                  "ties": stage_params(cfg, "ties"), "dataset": str(ds.name), "seed": int(cfg.seed)}
        stages.append(Stage(
            name=f"impute/{ds.name}", run=run, params=params,
            inputs={"traj": ingest.stage_name(ds.name), "ties": ties_stage.stage_name(ds.name)},
            code=("crowdkit.imputation", "crowdkit.sensing", "crowdkit.ties", "crowdkit.grid"),
            tags={"dataset": str(ds.name)}))
    return stages


def imputation_params(p: dict, p0: float) -> ImputationParams:
    return ImputationParams(
        territory=TerritoryParams(alpha=p["alpha"], beta=p["beta"], rule=p["territory_rule"]),
        n_hypotheses=p["hypotheses"], eps_s=p["eps_s"] / p0, r_s_m=p["r_s_m"],
        r_nav_m=p["r_nav_m"], stop_rule="eps_s" if p["stop_rule"] == "expected_count"
        else p["stop_rule"], n_tries=p["n_tries"],
        rejection=p["rejection"], draw_region=p["draw_region"],
        min_separation_m=p["min_separation_m"])


def _window(origin: np.ndarray, half_m: float, box: tuple[float, float, float, float],
            cells_per_m: float) -> Grid:
    """The window [origin +- half_m] clipped to the scene box, snapped to the global lattice."""
    lo = np.maximum(origin - half_m, box[:2])
    hi = np.minimum(origin + half_m, box[2:])
    lo = np.floor(lo * cells_per_m) / cells_per_m
    hi = np.maximum(np.ceil(hi * cells_per_m) / cells_per_m, lo + 1.0 / cells_per_m)
    return Grid.around(x_min_m=lo[0], y_min_m=lo[1], x_max_m=hi[0], y_max_m=hi[1],
                       cells_per_m=cells_per_m)


def _strong_pairs_by_frame(traj: pd.DataFrame, p: dict) -> dict[int, np.ndarray]:
    """Strong ties of every frame, as (n, 2) agent-id arrays (a pair's class depends only on
    the two agents' histories, so ties among the detected agents are a subset of these)."""
    t = compute_ties(traj, params=ties_stage.tie_params(p["ties"]))
    strong = t[t["tie"].astype(str) == "strong"]
    return {int(f): g[["i", "j"]].to_numpy(np.int64) for f, g in strong.groupby("frame")}


def walkable_floor(traj: pd.DataFrame, train: np.ndarray, *, cells_per_m: float,
                   margin_m: float, box) -> tuple[Grid, np.ndarray]:
    """Cells of the scene box within ``margin_m`` of a training-split position: (grid, mask)."""
    from scipy.ndimage import binary_dilation

    grid = _window(np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2]),
                   max(box[2] - box[0], box[3] - box[1]), box, cells_per_m)
    part = traj[traj[S.FRAME].isin(train)]
    iy, ix, inside = grid.cell_of(part[[S.X, S.Y]].to_numpy())
    mask = np.zeros(grid.shape, dtype=bool)
    mask[iy[inside], ix[inside]] = True
    r = int(np.ceil(margin_m * cells_per_m))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return grid, binary_dilation(mask, structure=(xx ** 2 + yy ** 2) <= r * r)


def _slice_to(window: Grid, floor_grid: Grid, floor: np.ndarray) -> np.ndarray:
    """The floor mask on ``window`` (both grids on the same lattice; outside counts as not walkable)."""
    ox = int(round((window.x_min_m - floor_grid.x_min_m) * window.cells_per_m))
    oy = int(round((window.y_min_m - floor_grid.y_min_m) * window.cells_per_m))
    out = np.zeros(window.shape, dtype=bool)
    ys, xs = slice(max(oy, 0), min(oy + window.ny, floor_grid.ny)), slice(max(ox, 0), min(ox + window.nx, floor_grid.nx))
    out[ys.start - oy:ys.stop - oy, xs.start - ox:xs.stop - ox] = floor[ys, xs]
    return out


def prior_occupancy(traj: pd.DataFrame, train: np.ndarray, *, body_radius_m: float,
                    radius_m: float = 2.0) -> float:
    """P0 = rho_bar pi r_b^2, rho_bar = mean density of others within ``radius_m`` of a pedestrian."""
    from scipy.spatial import cKDTree

    counts, n = 0, 0
    for _, g in traj[traj[S.FRAME].isin(train)].groupby(S.FRAME):
        xy = g[[S.X, S.Y]].to_numpy()
        counts += sum(len(c) - 1 for c in cKDTree(xy).query_ball_point(xy, radius_m))
        n += len(xy)
    rho_bar = counts / max(n, 1) / (np.pi * radius_m ** 2)
    return float(min(1.0, rho_bar * np.pi * body_radius_m ** 2))


RSA_JAMMING_COVERAGE = 0.547  # random sequential adsorption of disks in the plane


def _separation(setting, rho_bar: float) -> float:
    """min_separation_m: a number (m) or "density", the RSA jamming spacing at rho_bar."""
    if setting == "density":
        return float(2.0 * np.sqrt(RSA_JAMMING_COVERAGE / (np.pi * max(rho_bar, 1e-6))))
    return float(setting)


def _seed(*parts: int) -> int:
    return int(np.random.SeedSequence([int(x) for x in parts]).generate_state(1)[0])


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    sensor = p["sensor"]
    traj = ingest.load(ctx.input("traj"))
    hist = StyledLookup(ties_stage.load_histograms(ctx.input("ties")), {"style": p["pdf_style"]})
    dt = 1.0 / S.frame_rate(traj)
    step = max(1, int(round(p["every_s"] / dt)))
    box = (traj[S.X].min() - 0.5, traj[S.Y].min() - 0.5, traj[S.X].max() + 0.5,
           traj[S.Y].max() + 0.5)

    train = training_frames(traj[S.FRAME].to_numpy(), train_fraction=p["ties"]["train_fraction"])
    by_frame = {int(f): g for f, g in traj.groupby(S.FRAME, sort=True)}
    pcf_prior = learn_pcf_prior(frames=[by_frame[int(f)][[S.X, S.Y]].to_numpy() for f in train])
    strong = _strong_pairs_by_frame(traj, p)
    floor_grid, floor = walkable_floor(traj, train, cells_per_m=p["cells_per_m"],
                                       margin_m=p["walkable_margin_m"], box=box)
    p0 = (1.0 if p["prior_occupancy"] == "none" else
          prior_occupancy(traj, train, body_radius_m=sensor["body_radius_m"]))
    rho_bar = p0 / (np.pi * sensor["body_radius_m"] ** 2)
    p = {**p, "_rho_bar": rho_bar, "min_separation_m": _separation(p["min_separation_m"], rho_bar)}
    params = imputation_params(p, p0)
    pcf_params = PCFParams(region=p["pcf_region"])

    rows, examples = [], []
    robots = robot_ids(traj, robots="test", max_robots=p["max_robots"], seed=p["seed"],
                       test_fraction=p["test_fraction"])
    for rid in robots:
        frames = np.sort(traj.loc[traj[S.AGENT_ID] == rid, S.FRAME].to_numpy())[::step]
        if p["max_frames_per_robot"] is not None:
            frames = frames[: int(p["max_frames_per_robot"])]
        if frames.size == 0:
            continue
        table, scans = sense_crowd(
            traj, robot_id=int(rid), frames=frames, body=sensor["body"],
            radius_m=sensor["body_radius_m"], n_rays=sensor["n_rays"], fov_deg=sensor["fov_deg"],
            range_min=sensor["range_min_m"], range_max=sensor["range_max_m"],
            min_hits=sensor["min_hits"], return_scans=True)
        detected_by_frame = {int(f): g.loc[g["detected"], S.AGENT_ID].to_numpy(np.int64)
                             for f, g in table.groupby(S.FRAME)}
        for f in frames:
            f = int(f)
            rows.extend(_robot_frame(
                f=f, rid=int(rid), at=by_frame[f], scan=scans[f],
                detected=detected_by_frame.get(f, np.empty(0, np.int64)), strong=strong.get(f),
                hist=hist, params=params, pcf_prior=pcf_prior, pcf_params=pcf_params, p=p,
                box=box, floor=(floor_grid, floor), examples=examples))
    results = pd.DataFrame(rows)
    results.insert(0, "dataset", p["dataset"])
    results.to_parquet(ctx.out_dir / RESULTS, index=False)
    _save_examples(ctx, examples, p)
    if not results.empty:
        ctx.save_figure(plot_mse_vs_density(results), "fig23_mse_vs_density.png")
    return {**metrics_of(results), "prior_occupancy": p0, "rho_bar_per_m2": rho_bar,
            "min_separation_m": p["min_separation_m"]}


def _robot_frame(*, f, rid, at, scan, detected, strong, hist, params, pcf_prior, pcf_params, p,
                 box, floor, examples) -> list[dict]:
    ids = at[S.AGENT_ID].to_numpy(np.int64)
    xy = at[[S.X, S.Y]].to_numpy(float)
    v = np.nan_to_num(at[[S.VX, S.VY]].to_numpy(float))
    is_robot = ids == rid
    robot_xy, robot_v = xy[is_robot][0], v[is_robot][0]
    det = np.isin(ids, detected) & ~is_robot
    grid = _window(robot_xy, p["window_half_m"], box, p["cells_per_m"])
    blind = blind_spot_grid(scan=scan, grid=grid) & _slice_to(grid, *floor)

    graph_ids = np.concatenate([[rid], ids[det]])
    pairs = np.empty((0, 2), np.int64) if strong is None else strong[
        np.isin(strong[:, 0], graph_ids) & np.isin(strong[:, 1], graph_ids)]
    labels = find_communities(agent_ids=graph_ids, strong_pairs=pairs)
    seed = _seed(p["seed"], rid, f)
    if p["stop_rule"] == "expected_count":
        params = _expected_count_params(params, p, grid, blind, robot_xy)
    hyps = impute_crowd(grid=grid, blind=blind, robot_xy=robot_xy, robot_v=robot_v,
                        agents_xy=xy[det], agents_v=v[det], community=labels[1:],
                        histograms=hist, params=params, seed=seed, robot_community=int(labels[0]))
    known = np.vstack([robot_xy[None], xy[det]])
    pcf = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=pcf_prior, params=pcf_params,
                     seed=seed)

    sigma = p["kde_sigma_m"]
    truth = occupancy_map(grid=grid, agents_xy=xy, sigma_m=sigma)
    known_map = occupancy_map(grid=grid, agents_xy=known, sigma_m=sigma)
    inside = grid.cell_of(xy)[2]
    common = {"robot_id": rid, "frame": f,
              "density": float(local_density(at_xy=robot_xy, agents_xy=xy[~is_robot])),
              "n_true": int(inside.sum()), "n_detected": int(det.sum()),
              "n_blind_cells": int(blind.sum()), "n_cells": int(blind.size)}
    out = [{**common, "method": "vanilla_mot", "hypothesis": 0, "n_imputed": 0,
            "mse": occupancy_mse(truth=truth, predicted=known_map)},
           {**common, "method": "pcf", "hypothesis": 0, "n_imputed": len(pcf),
            "mse": occupancy_mse(truth=truth, predicted=known_map + occupancy_map(
                grid=grid, agents_xy=pcf, sigma_m=sigma))}]
    for h, hyp in enumerate(hyps):
        out.append({**common, "method": "ours", "hypothesis": h,
                    "n_imputed": len(hyp.positions),
                    "mse": occupancy_mse(truth=truth, predicted=known_map + occupancy_map(
                        grid=grid, agents_xy=hyp.positions, sigma_m=sigma))})
    occluded = int(inside.sum()) - 1 - int(det.sum())
    examples.append((occluded, ImputationFrame(
        grid=grid, robot_xy=robot_xy, truth_xy=xy[~is_robot], detected_xy=xy[det], blind=blind,
        q=np.asarray(hyps[0].q), imputed_xy=hyps[0].positions,
        title=f"robot {rid}, frame {f}: {occluded} occluded, {len(hyps[0].positions)} imputed")))
    if len(examples) > 3:  # keep the three most occluded frames for Figure 24
        examples.sort(key=lambda e: -e[0])
        del examples[3:]
    return out


def _expected_count_params(params: ImputationParams, p: dict, grid: Grid, blind: np.ndarray,
                           robot_xy: np.ndarray) -> ImputationParams:
    """``stop_rule: expected_count``: stop after N = round(rho_bar * A) agents, A the blind
    walkable area within r_nav of the robot and rho_bar the training split's density."""
    from dataclasses import replace

    cx, cy = grid.centers()
    near = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) <= p["r_nav_m"]
    area = float((blind & near).sum()) * grid.cell_m ** 2
    return replace(params, stop_rule="n_tries", n_tries=int(round(p["_rho_bar"] * area)))


def _save_examples(ctx: StageContext, examples, p: dict) -> None:
    frames = [fr for _, fr in sorted(examples, key=lambda e: -e[0])]
    if not frames:
        return
    arrays = {}
    for k, fr in enumerate(frames):
        g = fr.grid
        arrays.update({f"{k}_grid": np.array([g.x_min_m, g.y_min_m, g.nx, g.ny, g.cells_per_m]),
                       f"{k}_robot": fr.robot_xy, f"{k}_truth": fr.truth_xy,
                       f"{k}_detected": fr.detected_xy, f"{k}_blind": fr.blind, f"{k}_q": fr.q,
                       f"{k}_imputed": fr.imputed_xy, f"{k}_title": np.array(fr.title)})
    np.savez(ctx.out_dir / EXAMPLES, **arrays)
    ctx.save_figure(plot_imputation_frames(frames), "fig24_imputation_frames.png")


def metrics_of(results: pd.DataFrame) -> dict[str, float]:
    if results.empty:
        return {"robot_frames": 0.0}
    per = results.groupby("method")["mse"].mean()
    out = {f"mse_{m}": float(per.get(m, np.nan)) for m in METHODS}
    van = out["mse_vanilla_mot"]
    for m in ("ours", "pcf"):
        out[f"improvement_{m}_over_vanilla"] = (van - out[f"mse_{m}"]) / van if van > 0 else 0.0
    rf = results[["robot_id", "frame"]].drop_duplicates()
    base = results[results["method"] == "vanilla_mot"]
    out.update({
        "robot_frames": float(len(rf)),
        "robots": float(results["robot_id"].nunique()),
        "density_mean": float(base["density"].mean()),
        "detected_fraction": float(base["n_detected"].sum() / max((base["n_true"] - 1).sum(), 1)),
        "imputed_per_frame_ours": float(results.loc[results["method"] == "ours", "n_imputed"].mean()),
        "imputed_per_frame_pcf": float(results.loc[results["method"] == "pcf", "n_imputed"].mean()),
    })
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    out = {}
    for name, res in results.items():
        if name.startswith("impute/"):
            prefix = "" if len([n for n in results if n.startswith("impute/")]) == 1 else name[7:] + "."
            out.update({prefix + k: v for k, v in res.metrics.items()})
    return out
