"""Throughput of crowdkit.sim per policy vs UMANS (C++, 1 thread, from the reference notes) and
jupedsim (measured in the same run); ``ours/UMANS`` is the throughput ratio (≥ 1: at least as
fast as UMANS's single thread; the UMANS numbers come from a quiet machine, ours from this one).

Scenario (as the notes): 500 agents r 0.3 m, v_pref 1.3, v_max 1.6, random non-overlapping start
in a 40 × 40 m square, half heading +x and half +y to far goals, Δt 0.1 s, 200 steps.
Time = the step loop only, as UMANS's "Computation time" (``metrics["wall_time_s"]``; building
the output table is not counted); numba kernels are compiled by a warm-up run first.
``--threads 2`` runs the prange-parallel kernels on both cores (1 = serial kernels).

    python benchmarks/bench_sim.py [--steps 200] [--threads 1] [--policies ORCA PowerLaw]
                                   [--scaling 500 1000 2000 5000 10000] [--no-jupedsim]

The last table times, on the same mid-run state (500 agents, step 100), what the behaviour
fixes add: the engine's symmetry-breaking draw (alone, and a policy's new velocity with ε = 0.01
vs 0 m/s) and TtcaDca's ridge rule (vs the plain central difference); min of 40 interleaved calls.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from crowdkit.sim import AgentSpec, Scenario, Simulation, World, load_scenario_spec

POLICY_DIR = Path(__file__).resolve().parents[1] / "crowdkit" / "sim" / "scenarios"
UMANS_KSTEPS = {"PowerLaw": 719, "ORCA": 563, "SocialForces": 455, "Dutra": 412, "Moussaid": 56,
                "PLEdestrians": 33, "Karamouzas": 22, "RVO": 21}


def start_positions(n: int, side_m: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts: list[np.ndarray] = []
    while len(pts) < n:
        p = rng.uniform(-side_m / 2, side_m / 2, size=2)
        if not pts or np.min(np.linalg.norm(np.asarray(pts) - p, axis=1)) > 0.7:
            pts.append(p)
    return np.asarray(pts)


def scenario(policy, n: int, side_m: float) -> Scenario:
    p = start_positions(n, side_m)
    agents = tuple(AgentSpec(position=tuple(x), goal=(x[0] + 1000, x[1]) if k % 2 == 0 else (x[0], x[1] + 1000),
                             radius_m=0.3, pref_speed=1.3, max_speed=1.6) for k, x in enumerate(p))
    return Scenario(name="bench", dt_s=0.1, end_time_s=None, world=World(), policies={0: policy},
                    agents=agents)


def policy(name: str):
    return load_scenario_spec(POLICY_DIR / f"Circle10-{name}.xml").policies[0]


def time_ours(pol, n, side, steps, threads) -> float:
    Simulation(scenario(pol, 20, 8.0), threads=threads).run(n_steps=3)  # compile / warm up
    sim = Simulation(scenario(pol, n, side), threads=threads)
    return sim.run(n_steps=steps).metrics["wall_time_s"]


def time_jupedsim(model_name: str, n: int, side: float, steps: int) -> float:
    import jupedsim as jps

    half = side / 2 + 1100
    area = [(-half, -half), (half, -half), (half, half), (-half, half)]
    model = getattr(jps, model_name)()
    sim = jps.Simulation(model=model, geometry=area, dt=0.1)
    p = start_positions(n, side)
    for k, x in enumerate(p):
        goal = (x[0] + 1000, x[1]) if k % 2 == 0 else (x[0], x[1] + 1000)
        g = goal
        stage = sim.add_waypoint_stage(g, 0.5)
        journey = sim.add_journey(jps.JourneyDescription([stage]))
        params = {"CollisionFreeSpeedModel": jps.CollisionFreeSpeedModelAgentParameters,
                  "CollisionFreeSpeedModelV2": jps.CollisionFreeSpeedModelV2AgentParameters,
                  "SocialForceModel": jps.SocialForceModelAgentParameters,
                  "AnticipationVelocityModel": jps.AnticipationVelocityModelAgentParameters,
                  "GeneralizedCentrifugalForceModel": jps.GeneralizedCentrifugalForceModelAgentParameters}[model_name]
        kw = dict(journey_id=journey, stage_id=stage, position=tuple(x))
        if model_name == "SocialForceModel":
            kw.update(desired_speed=1.3, radius=0.3)
        elif model_name == "GeneralizedCentrifugalForceModel":
            kw.update(desired_speed=1.3)
        else:
            kw.update(desired_speed=1.3, radius=0.3)
        sim.add_agent(params(**kw))
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.iterate()
    return time.perf_counter() - t0


def fix_costs(agents: int) -> None:
    import dataclasses

    from crowdkit.sim.context import StepContext
    from crowdkit.sim.costs import REGISTRY, CostFunction
    from crowdkit.sim.simulation import _preferred_velocity

    sim = Simulation(scenario(policy("ORCA"), agents, 40.0))
    sim.run(n_steps=100)
    indptr, nbr, rel = sim._neighbours(sim.pos)
    ctx = StepContext(pos=sim.pos, vel=sim.vel, goal=sim.goal, view=sim.view, rad=sim.rad,
                      vpref=_preferred_velocity(sim.pos, sim.goal, sim.rad, sim.pref_speed),
                      pref_speed=sim.pref_speed, max_speed=sim.max_speed, max_acc=sim.max_acc,
                      indptr=indptr, nbr=nbr, rel=rel, segs=sim.segs, dt=sim.dt,
                      rng=np.random.default_rng(0))
    sel = np.arange(agents)
    off = dataclasses.replace(ctx, symmetry_breaking_mps=0.0)
    ctx.symmetry_breaking_mps = 0.01
    orca, power_law = policy("ORCA"), policy("PowerLaw")
    dutra = REGISTRY["TtcaDca"](coeff=20.0)
    calls = {"symmetry-breaking draw alone (eps 0.01 m/s)": lambda: orca.symmetry_kick(ctx, sel),
             "ORCA new velocity, eps 0.01 m/s (default)": lambda: orca.new_velocity(ctx, sel),
             "ORCA new velocity, eps 0": lambda: orca.new_velocity(off, sel),
             "PowerLaw new velocity, eps 0.01 m/s (default)": lambda: power_law.new_velocity(ctx, sel),
             "PowerLaw new velocity, eps 0": lambda: power_law.new_velocity(off, sel),
             "TtcaDca gradient, ridge rule (default)": lambda: dutra.gradient(ctx, sel),
             "TtcaDca gradient, plain central difference": lambda: CostFunction.gradient(dutra, ctx, sel)}
    best = {k: np.inf for k in calls}
    for f in calls.values():
        f()
    for _ in range(40):
        for k, f in calls.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], time.perf_counter() - t0)
    print(f"fix costs ({agents} agents, one call, min of 40):")
    for k, t in best.items():
        print(f"  {k:48s} {t * 1e3:8.3f} ms")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--agents", type=int, default=500)
    ap.add_argument("--threads", type=int, default=1, help="numba threads (2 = both cores)")
    ap.add_argument("--policies", nargs="*", default=list(UMANS_KSTEPS))
    ap.add_argument("--scaling", nargs="*", type=int, default=[500, 1000, 2000, 5000, 10000])
    ap.add_argument("--scaling-policies", nargs="*", default=["PowerLaw", "ORCA"])
    ap.add_argument("--no-jupedsim", action="store_true")
    a = ap.parse_args()
    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"CPUs: {os.cpu_count()} | threads: {a.threads}")
    print(f"{a.agents} agents in 40 x 40 m, dt 0.1 s, {a.steps} steps")
    print(f"{'simulator / policy':40s} {'s':>8s} {'k agent-steps/s':>16s} {'UMANS C++ k/s':>14s} "
          f"{'ours/UMANS':>10s}")
    for name in a.policies:
        s = time_ours(policy(name), a.agents, 40.0, a.steps, a.threads)
        k = a.agents * a.steps / s / 1e3
        print(f"{'crowdkit.sim ' + name:40s} {s:8.3f} {k:16.1f} {UMANS_KSTEPS[name]:14d} "
              f"{k / UMANS_KSTEPS[name]:9.2f}x")
    if not a.no_jupedsim:
        for m in ("CollisionFreeSpeedModel", "CollisionFreeSpeedModelV2", "SocialForceModel",
                  "AnticipationVelocityModel", "GeneralizedCentrifugalForceModel"):
            try:
                s = time_jupedsim(m, a.agents, 40.0, a.steps)
                print(f"{'jupedsim ' + m:40s} {s:8.3f} {a.agents * a.steps / s / 1e3:16.1f} {'':>14s}")
            except Exception as exc:  # report and go on: the peer is optional
                print(f"{'jupedsim ' + m:40s} failed: {type(exc).__name__}: {exc}")
    print("scaling (constant density 500 / 1600 m², 50 steps):")
    for name in a.scaling_policies:
        for n in a.scaling:
            side = 40.0 * np.sqrt(n / 500)
            s = time_ours(policy(name), n, side, 50, a.threads)
            print(f"  {name:12s} n={n:6d} {s:8.3f} s {n * 50 / s / 1e3:10.1f} k agent-steps/s")


    fix_costs(a.agents)


if __name__ == "__main__":
    main()
