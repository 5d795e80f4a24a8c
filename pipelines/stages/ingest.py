"""Stage ``ingest/<dataset>``: raw recording(s) -> canonical ``trajectories.parquet``.

``dataset.path`` is a file or a glob; each matching file becomes one scene (its stem). A path
that is not the shipped file of the dataset it is named after renames the dataset after the
file's stem (pipelines.config.name_datasets_after_their_files); the stage's MLflow run carries
the dataset name and ``dataset_sha256``, a hash of the files' contents.
Metrics: rows, agents, frames, duration, mean and 95th-percentile speed, agents per frame and
the global density (agents per m^2 of the scene's bounding box).
"""

from __future__ import annotations

import glob
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError
from crowdkit.io import plausibility
from crowdkit.io.plot import plot_scene
from pipelines.config import config_keys, dataset_nodes, plain
from pipelines.dag import Stage, StageContext, sha256_bytes, sha256_file


def stage_name(dataset_name: str) -> str:
    return f"ingest/{dataset_name}"


def dataset_files(ds: DictConfig, key: str = "dataset") -> tuple[Path, ...]:
    pattern = str(ds.path)
    files = (sorted(Path(p) for p in glob.glob(pattern)) if glob.has_magic(pattern)
             else [Path(pattern)])
    if not files:
        raise ConfigError(f"no file matches '{pattern}'", key=f"{key}.path")
    for f in files:
        if not f.is_file():
            what = "is a folder, not a file" if f.is_dir() else "does not exist"
            raise ConfigError(f"'{f}' {what}", key=f"{key}.path")
    return tuple(files)


def build(cfg: DictConfig) -> list[Stage]:
    stages = []
    for key, ds in dataset_nodes(cfg):
        if str(ds.format) not in io.FORMATS:
            raise ConfigError(f"unknown format '{ds.format}'; known: {sorted(io.FORMATS)}",
                              key=f"{key}.format")
        params = {k: plain(ds.get(k)) for k in ("name", "format", "fps", "unit")}
        params["outliers"] = plain(ds.get("outliers", "error"))
        with config_keys(key):
            plausibility.check_policy(params["outliers"])
        files = dataset_files(ds, key)
        # the content tag tells apart two files given one name (same stem in two folders)
        content = sha256_bytes("".join(sha256_file(f) for f in files).encode())[:16]
        stages.append(Stage(name=stage_name(ds.name), run=run, params=params, files=files,
                            code=("crowdkit.io", "crowdkit.schema"),
                            tags={"dataset": str(ds.name), "dataset_sha256": content}))
    return stages


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    # One file: the reader names the scene (its folder or stem); a glob: each file's stem.
    parts = [io.read_trajectories(f, format=p["format"], fps=p["fps"], unit=p["unit"],
                                  dataset=p["name"], scene=f.stem if len(ctx.files) > 1 else None,
                                  outliers=p["outliers"])
             for f in ctx.files]
    traj = parts[0] if len(parts) == 1 else _concat(parts)
    io.write_parquet(traj, ctx.out_dir / io.TRAJECTORIES)
    ctx.save_figure(plot_scene(traj, title=p["name"]), "trajectories.png")
    return {**statistics(traj), "rows_dropped": float(sum(t.attrs.get("rows_dropped", 0)
                                                           for t in parts))}


def _concat(parts: list[pd.DataFrame]) -> pd.DataFrame:
    attrs = dict(parts[0].attrs)
    attrs[S.META_SOURCE] = ";".join(str(p.attrs.get(S.META_SOURCE, "")) for p in parts)
    attrs[S.META_SHA256] = ";".join(str(p.attrs.get(S.META_SHA256, "")) for p in parts)
    out = pd.concat(parts, ignore_index=True)
    out.attrs = attrs
    return out


def statistics(traj: pd.DataFrame) -> dict[str, float]:
    speed = np.hypot(traj[S.VX].to_numpy(), traj[S.VY].to_numpy())
    speed = speed[np.isfinite(speed)]
    per_frame = traj.groupby([S.SCENE, S.FRAME]).size()
    area = max((traj[S.X].max() - traj[S.X].min()) * (traj[S.Y].max() - traj[S.Y].min()), 1e-9)
    duration = traj.groupby(S.SCENE)[S.T].agg(lambda t: t.max() - t.min()).sum()
    return {
        "rows": float(len(traj)),
        "agents": float(traj.groupby(S.SCENE)[S.AGENT_ID].nunique().sum()),
        "frames": float(len(per_frame)),
        "duration_s": float(duration),
        "speed_mean_m_s": float(speed.mean()) if speed.size else float("nan"),
        "speed_p95_m_s": float(np.percentile(speed, 95)) if speed.size else float("nan"),
        "agents_per_frame_mean": float(per_frame.mean()),
        "agents_per_frame_max": float(per_frame.max()),
        "global_density_mean_per_m2": float(per_frame.mean() / area),
    }
