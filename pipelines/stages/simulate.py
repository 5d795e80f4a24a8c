"""Stages ``simulate/<scenario>`` and ``policies/<base>``: the UMANS-style simulator (D4.3 3.3).

simulate: runs one UMANS XML scenario (``sim.scenario``: a path; the shipped ones are under
``paths.scenarios_dir``) with the run's seed; writes the canonical ``trajectories.parquet`` (dataset
"umans", so every downstream stage accepts it), the UMANS CSV files under ``csv/`` when
``sim.write_csv``, a trajectory plot, and logs agents, steps, overlaps, mean speed, time to goal,
wall time and agent-steps per second.
policies: the Figure 27-like comparison, one stage per base scenario of ``sim.compare_base`` (a
name or a list): the shipped ``<base>-<Policy>.xml`` for each policy of ``sim.compare_policies``,
run to ``sim.compare_end_time_s`` (UMANS's end_time of its shipped examples, 100 s; null: each
file's own; at most ``sim.max_steps`` steps when set); whole trajectories, one panel per policy, and
the behaviour table (agents at goal, last arrival, mean speed, minimum clearance, overlap count) as
``<policy>.<column>`` metrics and ``figures/fig27_policy_comparison.csv`` beside the figure (logged
to MLflow with it). Both stages run the default mode, or UMANS's bugs and arithmetic with
``sim.umans_bugs`` (``python -m crowdkit.sim --umans-bugs``; see docs/simulator.md).
"""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError
from crowdkit.io.plot import plot_scene
from crowdkit.sim import (
    behaviour_table,
    load_scenario,
    load_scenario_spec,
    plot_policy_comparison,
    write_umans_csv,
)
from pipelines.config import require, stage_params, typed
from pipelines.dag import FIGURES, Stage, StageContext

log = logging.getLogger(__name__)


def scenario_path(value: str) -> Path:
    path = Path(value)
    if not path.is_file():
        raise ConfigError(f"no scenario file '{path}'", key="sim.scenario")
    return path


def referenced_files(path: Path, p: dict) -> tuple[Path, ...]:
    """The scenario file and every file it includes (read, and so checked, here): exactly what
    the stage's key hashes."""
    spec = load_scenario_spec(path, umans_bugs=bool(p["umans_bugs"]),
                              allow_outside_includes=bool(p["allow_outside_includes"]))
    return tuple(Path(f) for f in spec.files)


def _steps(sim, max_steps) -> int:
    """The run's steps: the scenario's, at most ``max_steps`` (None: the simulator's cap)."""
    spec = sim.scenario
    if not spec.agents:
        log.warning("%s: the scenario has no agents", spec.source)
    steps, capped = spec.capped_steps(max_steps)
    if capped:
        log.warning("%s: end_time %g s is more than %d steps: running the first %d (sim.max_steps)",
                    spec.source, spec.end_time_s, steps, steps)
    return steps


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"umans:{scenario_path(cfg.sim.scenario).stem}"]


def build(cfg: DictConfig) -> list[Stage]:
    p = stage_params(cfg, "sim")
    typed(cfg, "sim.max_steps", int | None)
    scenarios = Path(require(cfg, "paths.scenarios_dir"))
    path = scenario_path(p["scenario"])
    params = {"scenario": path.name, "seed": int(cfg.seed), "max_steps": p["max_steps"],
              "write_csv": p["write_csv"], "threads": p["threads"],
              "umans_bugs": bool(p["umans_bugs"]),
              "allow_outside_includes": bool(p["allow_outside_includes"])}
    stages = [Stage(f"simulate/{path.stem}", run_simulate, params=params,
                    files=referenced_files(path, p),
                    code=("crowdkit.sim", "crowdkit.geometry"),
                    tags={"dataset": f"umans:{path.stem}"})]
    bases = p["compare_base"] if isinstance(p["compare_base"], list) else [p["compare_base"]]
    for base in bases if p["compare_policies"] else []:
        files = tuple(scenarios / f"{base}-{pol}.xml" for pol in p["compare_policies"])
        for f in files:
            if not f.is_file():
                raise ConfigError(f"no shipped scenario '{f.name}'", key="sim.compare_policies")
        includes = [g for f in files for g in referenced_files(f, p)[1:]]
        stages.append(Stage(
            f"policies/{base}", run_policies,
            params={"base": base, "policies": list(p["compare_policies"]),
                    "seed": int(cfg.seed), "end_time_s": p["compare_end_time_s"],
                    "max_steps": p["max_steps"], "umans_bugs": bool(p["umans_bugs"])},
            files=files + tuple(dict.fromkeys(includes)),  # the scenarios first (run_policies)
            code=("crowdkit.sim", "crowdkit.geometry"), tags={"dataset": f"umans:{base}"}))
    return stages


def run_simulate(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    sim = load_scenario(ctx.files[0], seed=p["seed"], threads=p["threads"],
                        umans_bugs=p["umans_bugs"],
                        allow_outside_includes=p["allow_outside_includes"])
    result = sim.run(n_steps=_steps(sim, p["max_steps"]))
    traj = result.trajectories
    traj.attrs[S.META_SHA256] = io.sha256_file(ctx.files[0])
    io.write_parquet(traj, ctx.out_dir / io.TRAJECTORIES)
    if p["write_csv"]:
        write_umans_csv(traj, out_dir=ctx.out_dir / "csv")
    ctx.save_figure(plot_scene(traj, title=ctx.files[0].stem), "trajectories.png")
    return {k: float(v) for k, v in result.metrics.items()}


def run_policies(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    results, trajectories = {}, {}
    for policy, path in zip(p["policies"], ctx.files):
        sim = load_scenario(path, seed=p["seed"], umans_bugs=p["umans_bugs"])
        steps = (sim.scenario.n_steps() if p["end_time_s"] is None
                 else int(round(p["end_time_s"] / sim.dt)))
        if p["max_steps"] is not None:  # sim.max_steps caps every run (e.g. +debug=smoke)
            steps = min(steps, int(p["max_steps"]))
        results[policy] = sim.run(n_steps=steps)
        trajectories[policy] = results[policy].trajectories
    spec = sim.scenario
    table = behaviour_table(results)
    (ctx.out_dir / FIGURES).mkdir(parents=True, exist_ok=True)
    table.to_csv(ctx.out_dir / FIGURES / "fig27_policy_comparison.csv", float_format="%.4g")
    goals = {int(i): tuple(a.goal or a.position) for i, a in zip(sim.ids, spec.agents)}
    radii = {int(i): a.radius_m for i, a in zip(sim.ids, spec.agents)}
    ctx.save_figure(plot_policy_comparison(trajectories=trajectories, obstacles=spec.obstacles,
                                           goals=goals, radii=radii, table=table,
                                           title=f"{p['base']}, {sim.time:g} s"),
                    "fig27_policy_comparison.png")
    return {f"{policy}.{k}": float(v) for policy, r in results.items() for k,
            v in r.metrics.items()}
