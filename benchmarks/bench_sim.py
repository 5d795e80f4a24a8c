"""Throughput of crowdkit.sim per policy against UMANS C++, on one thread and on all cores.

    python benchmarks/bench_sim.py [--umans PATH] [--repeats 3] [--threads 1 2]
        [--policies ORCA PowerLaw] [--agents 500] [--steps 200]
        [--scaling 100 500 2000 5000] [--scaling-steps 20 20 10 10] [--no-jupedsim] [--fix-costs]
        [--write-docs]

The tables: agent-steps/s (agents × steps / time of the step loop only, numba compiled by a
warm-up run) of ours and of UMANS per policy and thread count, on one UMANS scenario file per
policy and size that both simulators run (the scenario: docs/simulator.md, section Speed), and
the ratio ours/UMANS: with ``--umans PATH`` the median over repeats of runs interleaved back to
back (ours default mode, UMANS, ours ``--umans-bugs``), without it against UMANS's recorded
single-thread figures. Both get the same ``OMP_WAIT_POLICY`` (PASSIVE unless set, see
``crowdkit.sim._jit``). The CPU time other processes used during the run (cores, from
/proc/stat) is printed with the tables. ``--write-docs`` rewrites the marked section of
docs/simulator.md. ``--fix-costs`` times, on one mid-run state (500 agents, step 100), the
symmetry-breaking draw (alone, and a policy's new velocity with ε = 0.01 vs 0 m/s) and TtcaDca's
ridge rule (vs the plain central difference); min of 40 interleaved calls.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from machine import cpu_model  # benchmarks/machine.py

from crowdkit.sim import load_scenario, load_scenario_spec  # sets OMP_WAIT_POLICY (PASSIVE

# unless set), which the UMANS runs inherit
from pipelines.docsection import replace_section

ROOT = Path(__file__).resolve().parents[1]
POLICY_DIR = ROOT / "crowdkit" / "sim" / "scenarios" / "policies"
DOCS = ROOT / "docs" / "simulator.md"
POLICIES = ("PowerLaw", "ORCA", "SocialForces", "Dutra", "Moussaid", "PLEdestrians", "Karamouzas",
            "RVO")
# UMANS C++, -t 1, 500 agents, 200 steps, quiet 2-core machine (reference notes), k agent-steps/s
RECORDED_UMANS_KSTEPS = {"PowerLaw": 719, "ORCA": 563, "SocialForces": 455, "Dutra": 412,
                         "Moussaid": 56, "PLEdestrians": 33, "Karamouzas": 22, "RVO": 21}
DENSITY = 500 / 1600.0  # agents per m²
DT = 0.1


def start_positions(n: int, side_m: float, seed: int = 0) -> np.ndarray:
    """n random points in a side_m square, centres > 0.7 m apart (rejection sampling on a grid)."""
    rng = np.random.default_rng(seed)
    cell = 0.7
    grid: dict[tuple[int, int], list[int]] = {}
    pts = np.empty((n, 2))
    m = 0
    while m < n:
        p = rng.uniform(-side_m / 2, side_m / 2, size=2)
        cx, cy = int(p[0] // cell), int(p[1] // cell)
        near = [q for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                for q in grid.get((cx + dx, cy + dy), ())]
        if near and np.min(np.linalg.norm(pts[near] - p, axis=1)) <= 0.7:
            continue
        grid.setdefault((cx, cy), []).append(m)
        pts[m] = p
        m += 1
    return pts


def write_scenario(folder: Path, policy: str, n: int, steps: int) -> Path:
    """A UMANS scenario file: n agents at the benchmark's density, ``policy``'s own policy file."""
    side = math.sqrt(n / DENSITY)
    rows = []
    for k, (x, y) in enumerate(start_positions(n, side).tolist()):
        gx, gy = (x + 1000.0, y) if k % 2 == 0 else (x, y + 1000.0)
        rows.append(f'<Agent rad="0.3" pref_speed="1.3" max_speed="1.6"><pos x="{x!r}" y="{y!r}"/>'
                    f'<goal x="{gx!r}" y="{gy!r}"/><Policy id="0"/></Agent>')
    (folder / f"agents{n}.xml").write_text("<Agents>\n" + "\n".join(rows) + "\n</Agents>\n")
    (folder / f"{policy}.xml").write_text((POLICY_DIR / f"{policy}.xml").read_text())
    path = folder / f"{policy}-{n}-{steps}.xml"
    path.write_text(f'<?xml version="1.0" encoding="utf-8"?>\n'
                    f'<Simulation delta_time="{DT}" end_time="{steps * DT:.10g}">\n'
                    f'  <World type="Infinite" />\n  <Policies file="{policy}.xml" />\n'
                    f'  <Agents file="agents{n}.xml" />\n</Simulation>\n')
    return path


def time_ours(xml: Path, threads: int, umans_bugs: bool) -> float:
    return load_scenario(xml, threads=threads, umans_bugs=umans_bugs).run().metrics["wall_time_s"]


def time_umans(binary: str, xml: Path, threads: int, steps: int) -> float:
    out = subprocess.run([binary, "-i", str(xml), "-t", str(threads)], capture_output=True,
                         text=True, check=True).stdout
    simulated = re.search(r"Time simulated: ([\d.eE+-]+) seconds", out)
    spent = re.search(r"Computation time used: ([\d.eE+-]+) seconds", out)
    if not (simulated and spent):
        raise RuntimeError(f"{binary}: no timing in its output:\n{out[-2000:]}")
    if abs(float(simulated.group(1)) - steps * DT) > DT / 2:
        raise RuntimeError(f"{binary} simulated {simulated.group(1)} s, expected {steps * DT} s")
    return float(spent.group(1))


@dataclass
class Case:
    """One policy at one size and thread count: the seconds of each repeat."""

    policy: str
    agents: int
    steps: int
    threads: int
    ours: list[float] = field(default_factory=list)
    bugs: list[float] = field(default_factory=list)
    umans: list[float] = field(default_factory=list)

    def rate(self, times: list[float]) -> float:  # k agent-steps/s of the median time
        return self.agents * self.steps / statistics.median(times) / 1e3 if times else math.nan

    def ratio(self, times: list[float]) -> float:
        """Median over repeats of ours/UMANS throughput measured back to back; against the
        recorded UMANS figure when UMANS did not run."""
        if not times:
            return math.nan
        if self.umans:
            return statistics.median(u / t for t, u in zip(times, self.umans))
        recorded = RECORDED_UMANS_KSTEPS.get(self.policy)
        single = self.threads == 1 and self.agents == 500 and self.steps == 200
        return self.rate(times) / recorded if recorded and single else math.nan

    def umans_rate(self) -> float:
        if self.umans:
            return self.rate(self.umans)
        single = self.threads == 1 and self.agents == 500 and self.steps == 200
        return float(RECORDED_UMANS_KSTEPS.get(self.policy, math.nan)) if single else math.nan


class LoadMeter:
    """CPU time used by other processes (in cores) between start and read, from /proc/stat."""

    def __init__(self):
        self.t0, self.busy0, self.own0 = time.perf_counter(), self._busy(), self._own()

    @staticmethod
    def _busy() -> float:
        try:
            f = [float(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
        except OSError:
            return math.nan
        return (sum(f[:8]) - f[3] - f[4]) / os.sysconf("SC_CLK_TCK")  # all but idle and iowait

    @staticmethod
    def _own() -> float:
        s, c = (resource.getrusage(resource.RUSAGE_SELF),
                resource.getrusage(resource.RUSAGE_CHILDREN))
        return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime

    def others_cores(self) -> float:
        wall = time.perf_counter() - self.t0
        return max(0.0, (self._busy() - self.busy0) - (self._own() - self.own0)) / wall


def measure(cases: list[Case], umans: str | None, repeats: int, folder: Path,
            bugs: bool, log) -> None:
    """Fill the cases' times: per repeat, per case ours, UMANS, ours with --umans-bugs."""
    files = {}
    for c in cases:
        files[c.policy, c.agents, c.steps] = write_scenario(folder, c.policy, c.agents, c.steps)
    for c in cases:  # warm-up: compile (or load) the kernels of each policy, mode and thread count
        small = write_scenario(folder, c.policy, 20, 3)
        time_ours(small, c.threads, False)
        if bugs:
            time_ours(small, c.threads, True)
    for r in range(repeats):
        for c in cases:
            xml = files[c.policy, c.agents, c.steps]
            c.ours.append(time_ours(xml, c.threads, False))
            if umans:
                c.umans.append(time_umans(umans, xml, c.threads, c.steps))
            if bugs:
                c.bugs.append(time_ours(xml, c.threads, True))
        log(f"  repeat {r + 1}/{repeats} done")


def fmt(x: float, spec: str) -> str:
    return "–" if not math.isfinite(x) else format(x, spec)


GOALS = {1: 1.5, "all": 1.2}  # ours/UMANS to reach at GOAL_AGENTS: one thread, all cores
GOAL_AGENTS = 500


def goal_table(cases: list[Case], umans: str | None) -> list[str]:
    src = ("UMANS C++ built from its sources, run in this benchmark" if umans else
           "UMANS C++ as recorded on a quiet machine (500 agents, 200 steps, 1 thread; not run "
           "here)")
    lines = ["| policy | threads | ours k agent-steps/s | `--umans-bugs` k/s | UMANS k/s | "
             "ours/UMANS | `--umans-bugs`/UMANS | goal |", "|---|---|---|---|---|---|---|---|"]
    top = max(c.threads for c in cases)
    for c in cases:
        want = GOALS[1] if c.threads == 1 else GOALS["all"] if c.threads == top else math.nan
        want = want if c.agents == GOAL_AGENTS else math.nan
        r = c.ratio(c.ours)
        mark = "–" if not (math.isfinite(want) and math.isfinite(r)) else \
            f"≥ {want}x {'met' if r >= want else 'MISSED'}"
        lines.append(f"| {c.policy} | {c.threads} | {fmt(c.rate(c.ours), '.1f')} | "
                     f"{fmt(c.rate(c.bugs), '.1f')} | {fmt(c.umans_rate(), '.1f')} | "
                     f"{fmt(r, '.2f')}x | {fmt(c.ratio(c.bugs), '.2f')}x | {mark} |")
    return lines + ["", f"UMANS: {src}."]


def growth(sizes: list[int], rates: list[float]) -> float:
    """Exponent α of time per step ∝ n^α (least squares over the sizes; 1 = linear)."""
    ok = [(n, r) for n, r in zip(sizes, rates) if math.isfinite(r) and r > 0]
    if len(ok) < 2:
        return math.nan
    x = np.log([n for n, _ in ok])
    y = np.log([n / r for n, r in ok])
    return float(np.polyfit(x, y, 1)[0])


def scaling_table(cases: list[Case], sizes: list[int], steps_of: dict[int, int],
                  threads: int) -> list[str]:
    head = " | ".join(f"{n:,} ({steps_of[n]} steps)" for n in sizes)
    lines = [f"| policy ({threads} thread{'s' if threads > 1 else ''}) | | {head} | growth α |",
             "|---|---|" + "---|" * len(sizes) + "---|"]
    for pol in dict.fromkeys(c.policy for c in cases):
        row = {c.agents: c for c in cases if c.policy == pol and c.threads == threads}
        if not row:
            continue
        ours = [row[n].rate(row[n].ours) if n in row else math.nan for n in sizes]
        um = [row[n].rate(row[n].umans) if n in row else math.nan for n in sizes]
        ratio = [row[n].ratio(row[n].ours) if n in row else math.nan for n in sizes]
        lines.append(f"| {pol} | ours k/s | " + " | ".join(fmt(x, ".1f") for x in ours)
                     + f" | {fmt(growth(sizes, ours), '.2f')} |")
        if any(math.isfinite(x) for x in um):
            lines.append("| | UMANS k/s | " + " | ".join(fmt(x, ".1f") for x in um)
                         + f" | {fmt(growth(sizes, um), '.2f')} |")
            lines.append("| | ours/UMANS | " + " | ".join(fmt(x, ".2f") + "x" for x in ratio)
                         + " | |")
    return lines


def time_jupedsim(model_name: str, n: int, steps: int) -> float:
    import jupedsim as jps

    side = math.sqrt(n / DENSITY)
    half = side / 2 + 1100
    area = [(-half, -half), (half, -half), (half, half), (-half, half)]
    sim = jps.Simulation(model=getattr(jps, model_name)(), geometry=area, dt=DT)
    params = getattr(jps, model_name + "AgentParameters")
    for k, x in enumerate(start_positions(n, side)):
        goal = (x[0] + 1000, x[1]) if k % 2 == 0 else (x[0], x[1] + 1000)
        stage = sim.add_waypoint_stage(goal, 0.5)
        journey = sim.add_journey(jps.JourneyDescription([stage]))
        kw = dict(journey_id=journey, stage_id=stage, position=tuple(x), desired_speed=1.3)
        if model_name != "GeneralizedCentrifugalForceModel":
            kw["radius"] = 0.3
        sim.add_agent(params(**kw))
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.iterate()
    return time.perf_counter() - t0


def fix_costs(agents: int) -> None:
    import dataclasses

    from crowdkit.sim import Simulation
    from crowdkit.sim.context import StepContext
    from crowdkit.sim.costs import REGISTRY, CostFunction
    from crowdkit.sim.simulation import _preferred_velocity

    with tempfile.TemporaryDirectory() as tmp:
        spec = load_scenario_spec(write_scenario(Path(tmp), "ORCA", agents, 100))
    sim = Simulation(spec)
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
    orca = spec.policies[0]
    power_law = load_scenario_spec(ROOT
                                   / "crowdkit/sim/scenarios/Circle10-PowerLaw.xml").policies[0]
    dutra = REGISTRY["TtcaDca"](coeff=20.0)
    calls = {"symmetry-breaking draw alone (eps 0.01 m/s)": lambda: orca.symmetry_kick(ctx, sel),
             "ORCA new velocity, eps 0.01 m/s (default)": lambda: orca.new_velocity(ctx, sel),
             "ORCA new velocity, eps 0": lambda: orca.new_velocity(off, sel),
             "PowerLaw new velocity, eps 0.01 m/s (default)":
                 lambda: power_law.new_velocity(ctx, sel),
             "PowerLaw new velocity, eps 0": lambda: power_law.new_velocity(off, sel),
             "TtcaDca gradient, ridge rule (default)": lambda: dutra.gradient(ctx, sel),
             "TtcaDca gradient, plain central difference":
                 lambda: CostFunction.gradient(dutra, ctx, sel)}
    best = {k: np.inf for k in calls}
    for f in calls.values():
        f()
    for _ in range(40):
        for k, f in calls.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], time.perf_counter() - t0)
    print(f"\nfix costs ({agents} agents, one call, min of 40):")
    for k, t in best.items():
        print(f"  {k:48s} {t * 1e3:8.3f} ms")


def write_docs(text: str) -> None:
    replace_section(DOCS, "bench_sim", text)
    print(f"wrote the tables into {DOCS.relative_to(ROOT)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--umans", help="UMANS console application (built from UMANS's sources)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", nargs="+", type=int, default=sorted({1, os.cpu_count() or 1}))
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    ap.add_argument("--agents", type=int, default=500)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--scaling", nargs="*", type=int, default=[100, 500, 2000, 5000])
    ap.add_argument("--scaling-steps", nargs="+", type=int, default=[20, 20, 10, 10],
                    help="steps of each scaling size, or one number for all")
    ap.add_argument("--no-jupedsim", action="store_true", help="skip JuPedSim's models (1 thread)")
    ap.add_argument("--fix-costs", action="store_true")
    ap.add_argument("--write-docs", action="store_true")
    a = ap.parse_args()
    if a.umans and not os.access(a.umans, os.X_OK):
        raise SystemExit(f"--umans {a.umans}: not an executable file")

    def log(msg: str) -> None:
        print(msg, flush=True)

    meter = LoadMeter()
    goal = [Case(p, a.agents, a.steps, t) for t in a.threads for p in a.policies]
    if len(a.scaling_steps) not in (1, len(a.scaling)):
        raise SystemExit("--scaling-steps: one number, or one per --scaling size")
    steps_of = dict(zip(a.scaling, a.scaling_steps * len(a.scaling) if len(a.scaling_steps) == 1
                        else a.scaling_steps))
    scale = [Case(p, n, steps_of[n], t) for t in a.threads for p in a.policies for n in a.scaling]
    with tempfile.TemporaryDirectory() as tmp:
        log(f"{a.agents} agents, {a.steps} steps, threads {a.threads}, {a.repeats} repeats")
        measure(goal, a.umans, a.repeats, Path(tmp), True, log)
        if scale:
            log(f"scaling: agents: steps {steps_of}")
            measure(scale, a.umans, a.repeats, Path(tmp), False, log)
    others = meter.others_cores()
    loaded = ""
    if others > 0.2:
        loaded = (" The absolute rates are those of a machine that busy, not quiet-machine "
                  "figures; "
                  + ("the ratios compare runs made back to back." if a.umans else
                     "against UMANS's quiet-machine figures the ratios understate ours."))
    waits = (f" OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')} for both simulators."
             if a.umans else "")
    out = [f"Machine: {platform.system()} {platform.machine()}, {cpu_model()}, {os.cpu_count()} "
           f"cores; other processes used {others:.2f} cores on average during the run "
           f"({datetime.date.today().isoformat()}).{loaded}{waits}", "",
           f"**{a.agents} agents, {a.steps} steps** (Δt {DT} s, density {DENSITY:.4f} /m²), "
           f"median of {a.repeats} interleaved repeats; ours = the default mode (symmetry-breaking "
           f"draw included):", ""]
    out += goal_table(goal, a.umans)
    if scale:
        out += ["", "**Scaling** at constant density (steps per size in the header); "
                "k agent-steps/s, growth α: time per step ∝ n^α over the sizes (1 = linear):", ""]
        for t in a.threads:
            out += scaling_table(scale, a.scaling, steps_of, t) + [""]
    text = "\n".join(out).rstrip()
    argv = [x for x in sys.argv[1:] if x != "--write-docs"]
    if a.umans:  # the binary's name only, not where it lies
        argv = [Path(x).name if x == a.umans else x for x in argv]
    command = "python benchmarks/bench_sim.py " + " ".join(argv)
    print("\n" + text)
    if not a.no_jupedsim:
        print(f"\nJuPedSim (1 thread, {a.agents} agents, {a.steps} steps):")
        for m in ("CollisionFreeSpeedModel", "CollisionFreeSpeedModelV2", "SocialForceModel",
                  "AnticipationVelocityModel", "GeneralizedCentrifugalForceModel"):
            try:
                s = time_jupedsim(m, a.agents, a.steps)
            except Exception as exc:  # report and go on: the peer is optional
                print(f"  {m:36s} failed: {type(exc).__name__}: {exc}")
                continue
            print(f"  {m:36s} {s:8.3f} s {a.agents * a.steps / s / 1e3:10.1f} k agent-steps/s")
    if a.fix_costs:
        fix_costs(a.agents)
    if a.write_docs:
        write_docs(f"Written by `{command}`" + (" (UMANS built from its sources)" if a.umans
                                                 else "") + ".\n\n" + text)


if __name__ == "__main__":
    main()
