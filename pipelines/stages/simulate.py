"""Stages ``simulate/<scenario>`` and ``policies/<base>``: the UMANS-style simulator (D4.3 3.3).

simulate: runs one UMANS XML scenario (``sim.scenario``: a path; the shipped ones are under
``paths.scenarios_dir``) with the run's seed; writes the canonical ``trajectories.parquet`` (dataset
"umans", so every downstream stage accepts it), the UMANS CSV files under ``csv/`` when
``sim.write_csv``, a trajectory plot, and logs agents, steps, overlaps, mean speed, time to goal,
wall time and agent-steps per second.
policies: the Figure 27-like comparison: the shipped scenario ``<base>-<Policy>.xml`` for each
policy of ``sim.compare_policies``, one panel per policy, with the same metrics per policy.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError
from crowdkit.io.plot import plot_scene
from crowdkit.sim import load_scenario, plot_policy_comparison, write_umans_csv
from pipelines.config import require, stage_params
from pipelines.dag import Stage, StageContext

def scenario_path(value: str) -> Path:
    path = Path(value)
    if not path.is_file():
        raise ConfigError(f"no scenario file '{path}'", key="sim.scenario")
    return path


def _xml_files(folder: Path) -> tuple[Path, ...]:
    """Every XML below the scenario's folder: includes (policies, agents) are part of the key."""
    return tuple(sorted(folder.rglob("*.xml")))


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"umans:{scenario_path(cfg.sim.scenario).stem}"]


def build(cfg: DictConfig) -> list[Stage]:
    p = stage_params(cfg, "sim")
    scenarios = Path(require(cfg, "paths.scenarios_dir"))
    path = scenario_path(p["scenario"])
    params = {"scenario": path.name, "seed": int(cfg.seed), "max_steps": p["max_steps"],
              "write_csv": p["write_csv"], "threads": p["threads"]}
    stages = [Stage(f"simulate/{path.stem}", run_simulate, params=params,
                    files=(path, *[f for f in _xml_files(path.parent) if f != path]),
                    code=("crowdkit.sim",), tags={"dataset": f"umans:{path.stem}"})]
    if p["compare_policies"]:
        files = tuple(scenarios / f"{p['compare_base']}-{pol}.xml" for pol in p["compare_policies"])
        for f in files:
            if not f.is_file():
                raise ConfigError(f"no shipped scenario '{f.name}'", key="sim.compare_policies")
        stages.append(Stage(
            f"policies/{p['compare_base']}", run_policies,
            params={"base": p["compare_base"], "policies": list(p["compare_policies"]),
                    "seed": int(cfg.seed), "max_steps": p["max_steps"]},
            files=files + _xml_files(scenarios / "policies"), code=("crowdkit.sim",),
            tags={"dataset": f"umans:{p['compare_base']}"}))
    return stages


def run_simulate(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    sim = load_scenario(ctx.files[0], seed=p["seed"], threads=p["threads"])
    result = sim.run(n_steps=p["max_steps"])
    traj = result.trajectories
    traj.attrs[S.META_SHA256] = io.sha256_file(ctx.files[0])
    io.write_parquet(traj, ctx.out_dir / io.TRAJECTORIES)
    if p["write_csv"]:
        write_umans_csv(traj, out_dir=ctx.out_dir / "csv")
    ctx.save_figure(plot_scene(traj, title=ctx.files[0].stem), "trajectories.png")
    return {k: float(v) for k, v in result.metrics.items()}


def run_policies(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    trajectories, metrics = {}, {}
    for policy, path in zip(p["policies"], ctx.files):
        result = load_scenario(path, seed=p["seed"]).run(n_steps=p["max_steps"])
        trajectories[policy] = result.trajectories
        metrics.update({f"{policy}.{k}": float(v) for k, v in result.metrics.items()})
    ctx.save_figure(plot_policy_comparison(trajectories=trajectories, title=p["base"]),
                    "fig27_policy_comparison.png")
    return metrics
