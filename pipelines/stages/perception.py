"""Stages ``perception/<dataset>`` and ``perception/summary``: what the robot can perceive (D4.3 2.2.6.1).

Per dataset, a robot replaces each selected pedestrian (the impute stage's test robots by
default) and runs the chain of crowdkit.perception at every ``frame_stride``-th frame of its
track: LiDAR scan of the legs at 40 cm height (the occlusion group's 0.5 deg / [0.05, 8] m
sensor) with range noise and dropped returns, the geometric leg detector, the
constant-acceleration Kalman tracker. Outputs:

- ``tracks.parquet``: the tracker's output per robot and frame (robot_id, frame, t, track_id,
  x, y, vx, vy, matched), each track's own history; ``detections.parquet``, ``truth.parquet``
  (persons in range with their evaluation), ``frames.parquet`` (local density at the robot);
- ``detector.csv``: precision, recall, recall of visible persons, centre error per distance bin;
- ``mot.csv``: CLEAR-MOT (motmetrics) overall and per local-density bin;
- figures: detector by distance, MOTA/IDF1 by density.

``tracker.death_after_s`` is converted to the tracker's miss count m = ceil(death_after_s / dt),
dt the scan period. A density bin's MOT scores count the frames of that bin as their own
sequences (an identity switch across a bin boundary is not counted).
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import schema as S
from crowdkit.errors import ConfigError, InputError
from crowdkit.perception.chain import PerceptionParams, mot_sequences, perceive_robot
from crowdkit.perception.detect import DetectorParams
from crowdkit.perception.evaluation import clear_mot, mot_accumulator, mot_counts, summarize_detections
from crowdkit.perception.plot import plot_detector_by_distance, plot_mot_by_density
from crowdkit.perception.track import TrackerParams
from pipelines.config import selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.stages import ingest
from pipelines.stages.occlusion import robot_ids

TRACKS = "tracks.parquet"
DETECTIONS = "detections.parquet"
TRUTH = "truth.parquet"
FRAMES = "frames.parquet"
DETECTOR = "detector.csv"
MOT = "mot.csv"
SENSOR_KEYS = ("n_rays", "fov_deg", "range_min_m", "range_max_m")


def stage_name(dataset_name: str) -> str:
    return f"perception/{dataset_name}"


def build(cfg: DictConfig) -> list[Stage]:
    params = stage_params(cfg, "perception")
    occ = stage_params(cfg, "occlusion")
    params["sensor"] = {k: occ[k] for k in SENSOR_KEYS}
    chain_params(params, frame_rate_hz=16.0)  # refuse bad values before anything runs
    stages, names = [], []
    for ds in selected_datasets(cfg, "perception"):
        names.append(str(ds.name))
        stages.append(Stage(name=stage_name(ds.name), run=run,
                            params={**params, "dataset": str(ds.name), "seed": int(cfg.seed)},
                            inputs={"traj": ingest.stage_name(ds.name)},
                            code=("crowdkit.perception", "crowdkit.sensing"),
                            tags={"dataset": str(ds.name)}))
    if len(names) > 1:
        stages.append(Stage(name="perception/summary", run=run_summary, params={"datasets": names},
                            inputs={n: stage_name(n) for n in names}, code=("crowdkit.perception",)))
    return stages


def _group(cls, values: dict, key: str, rename: dict | None = None):
    """cls(**values) with config names mapped by ``rename``; an invalid value -> ConfigError."""
    rename = rename or {}
    known = set(cls.__dataclass_fields__)
    kw = {}
    for k, v in values.items():
        name = rename.get(k, k)
        if name not in known:
            raise ConfigError(f"unknown key (known: {sorted(set(known) - set(rename.values()) | set(rename))})",
                              key=f"{key}.{k}")
        kw[name] = v
    try:
        return cls(**kw)
    except InputError as exc:
        bad = next((k for k in values if rename.get(k, k) in str(exc)), None)
        raise ConfigError(str(exc), key=f"{key}.{bad}" if bad else key) from exc


def chain_params(p: dict, *, frame_rate_hz: float) -> PerceptionParams:
    """PerceptionParams from the ``perception`` group; errors name the config key."""
    tr = dict(p["tracker"])
    death_s = tr.pop("death_after_s")
    if not (isinstance(death_s, (int, float)) and np.isfinite(death_s) and death_s > 0):
        raise ConfigError(f"must be a duration > 0 in s, got {death_s!r}",
                          key="perception.tracker.death_after_s")
    stride = p["frame_stride"]
    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise ConfigError(f"must be an integer >= 1, got {stride!r}", key="perception.frame_stride")
    dt = stride / frame_rate_hz
    tr["death_misses"] = int(np.ceil(death_s / dt - 1e-9))
    tracker = _group(TrackerParams, tr, "perception.tracker", {"jerk_psd_m2_s5": "jerk_psd"})
    detector = _group(DetectorParams, p["detector"], "perception.detector")
    scan = p["scan"]
    ev = p["evaluation"]
    try:
        return PerceptionParams(range_noise_m=scan["range_noise_m"], dropout=scan["dropout"],
                                detector=detector, tracker=tracker, match_m=ev["match_m"],
                                eval_gt=ev["gt"])
    except InputError as exc:
        for key, name in (("scan.range_noise_m", "range_noise_m"), ("scan.dropout", "dropout"),
                          ("evaluation.match_m", "match_m"), ("evaluation.gt", "eval_gt")):
            if name in str(exc):
                raise ConfigError(str(exc), key=f"perception.{key}") from exc
        raise


def sensor_kwargs(p: dict) -> dict:
    """Keyword arguments of crowdkit.sensing.robot.sense_crowd for the perception scan."""
    s, scan = p["sensor"], p["scan"]
    return {"body": scan["body"], "legs": dict(scan["legs"]), "n_rays": s["n_rays"],
            "fov_deg": s["fov_deg"], "range_min": s["range_min_m"], "range_max": s["range_max_m"]}


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    traj = ingest.load(ctx.input("traj"))
    rate = S.frame_rate(traj)
    params = chain_params(p, frame_rate_hz=rate)
    sensor = sensor_kwargs(p)
    runs, n_frames, start = [], 0, time.perf_counter()
    for rid in robot_ids(traj, robots=p["robots"], max_robots=p["max_robots"], seed=p["seed"],
                         test_fraction=p["test_fraction"]):
        own = traj[traj[S.AGENT_ID] == rid].sort_values(S.FRAME)
        if p["max_s_per_robot"] is not None:
            own = own[own[S.T] <= own[S.T].iloc[0] + float(p["max_s_per_robot"])]
        frames = own[S.FRAME].to_numpy(np.int64)[:: p["frame_stride"]]
        if frames.size < 2:
            continue  # a single-sample track has no heading: the robot cannot replace it
        runs.append(perceive_robot(traj, robot_id=int(rid), frames=frames, sensor=sensor,
                                   params=params, seed=p["seed"]))
        n_frames += frames.size
    seconds = time.perf_counter() - start
    tables = {name: pd.concat([getattr(r, name) for r in runs], ignore_index=True)
              if runs else pd.DataFrame()
              for name in ("tracks", "detections", "truth", "frames")}
    for name, fn in (("tracks", TRACKS), ("detections", DETECTIONS), ("truth", TRUTH),
                     ("frames", FRAMES)):
        tables[name].to_parquet(ctx.out_dir / fn, index=False)
    if not runs:
        return {"robots": 0.0, "robot_frames": 0.0}
    det = summarize_detections(tables["truth"], tables["detections"],
                               distance_bin_m=p["evaluation"]["distance_bin_m"],
                               range_max_m=p["sensor"]["range_max_m"])
    det.insert(0, "dataset", p["dataset"])
    det.to_csv(ctx.out_dir / DETECTOR, index=False, float_format="%.6g")
    mot = mot_table(runs, edges=p["evaluation"]["density_edges_per_m2"], params=params)
    mot.insert(0, "dataset", p["dataset"])
    mot.to_csv(ctx.out_dir / MOT, index=False, float_format="%.6g")
    ctx.save_figure(plot_detector_by_distance({p["dataset"]: det}), "detector_by_distance.png")
    ctx.save_figure(plot_mot_by_density({p["dataset"]: mot}), "mot_by_density.png")
    return metrics_of(det, mot) | {
        "robots": float(len(runs)), "robot_frames": float(n_frames),
        "death_misses": float(params.tracker.death_misses),
        "ms_per_robot_frame": 1e3 * seconds / n_frames}


def mot_table(runs, *, edges, params: PerceptionParams) -> pd.DataFrame:
    """CLEAR-MOT overall and per density bin [edges[k], edges[k+1]) (1/m^2), pooled over robots."""
    e = np.asarray(edges, dtype=float)
    if e.ndim != 1 or e.size < 2 or not (np.diff(e) > 0).all():
        raise ConfigError(f"must be increasing bin edges, got {list(edges)!r}",
                          key="perception.evaluation.density_edges_per_m2")
    overall, per_bin = [], {k: [] for k in range(e.size - 1)}
    for r in runs:
        overall.append(mot_counts(mot_accumulator(*mot_sequences(r, eval_gt=params.eval_gt),
                                                  match_m=params.match_m)))
        b = np.digitize(r.frames["density"].to_numpy(), e) - 1
        for k in per_bin:
            if (b == k).any():
                per_bin[k].append(mot_counts(mot_accumulator(
                    *mot_sequences(r, eval_gt=params.eval_gt, frames_mask=b == k),
                    match_m=params.match_m)))
    rows = [{"scope": "overall", "lo": e[0], "hi": e[-1], **clear_mot(overall)}]
    for k, parts in per_bin.items():
        if parts:
            rows.append({"scope": f"{e[k]:g}-{e[k + 1]:g}", "lo": e[k], "hi": e[k + 1],
                         **clear_mot(parts)})
    return pd.DataFrame(rows)


def metrics_of(det: pd.DataFrame, mot: pd.DataFrame) -> dict[str, float]:
    o = mot[mot["scope"] == "overall"].iloc[0]
    d = det[det["bin"] == "overall"].iloc[0]
    out = {k: float(o[k]) for k in ("mota", "motp_m", "idf1", "id_switches", "fragmentations",
                                     "recall", "precision")}
    out.update({f"detector_{k}": float(d[k]) for k in ("precision", "recall", "recall_visible",
                                                       "centre_error_m")})
    for _, r in mot[mot["scope"] != "overall"].iterrows():
        out[f"mota.density_{r['scope']}"] = float(r["mota"])
        out[f"idf1.density_{r['scope']}"] = float(r["idf1"])
    return out


def run_summary(ctx: StageContext) -> dict[str, float]:
    names = ctx.params["datasets"]
    det = {n: pd.read_csv(ctx.input(n) / DETECTOR) for n in names
           if (ctx.input(n) / DETECTOR).is_file()}
    mot = {n: pd.read_csv(ctx.input(n) / MOT) for n in names if (ctx.input(n) / MOT).is_file()}
    if det:
        pd.concat(det.values(), ignore_index=True).to_csv(ctx.out_dir / DETECTOR, index=False,
                                                          float_format="%.6g")
        pd.concat(mot.values(), ignore_index=True).to_csv(ctx.out_dir / MOT, index=False,
                                                          float_format="%.6g")
        ctx.save_figure(plot_detector_by_distance(det), "detector_by_distance.png")
        ctx.save_figure(plot_mot_by_density(mot), "mot_by_density.png")
    out = {}
    for n, t in mot.items():
        o = t[t["scope"] == "overall"].iloc[0]
        out.update({f"{n}.mota": float(o["mota"]), f"{n}.idf1": float(o["idf1"])})
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    res = results.get("perception/summary")
    if res is not None:
        return dict(res.metrics)
    return {f"perception.{k}": v for name, r in results.items()
            if name.startswith("perception/") for k, v in r.metrics.items()
            if k in ("mota", "idf1", "motp_m", "id_switches", "detector_recall_visible")}
