"""Outcomes of every shipped policy on UMANS's circles (Circle10/25/50) and the head-on
1to1-180Degrees, run to UMANS's end time of 100 s, in the default mode and with ``--umans-bugs``:
agents at the goal, the last arrival, the mean speed at the end, the largest overlap. The numbers
of docs/simulator.md's reproduction table come from this script.

    python benchmarks/umans_circles.py [--modes default umans] [--policies ORCA PowerLaw]
                                       [--scenarios Circle10 Circle25] [--seeds 0 1 2 3] [--eps 0.01]

Each policy is the shipped ``policies/<Policy>.xml`` on the shipped agent file; ``--eps`` sets the
symmetry-breaking ε (default: the engine's, 0.01 m/s, 0 with ``--umans-bugs``).
"""  # noqa: E501 (--help's description)

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from crowdkit.sim import Simulation, load_scenario_spec
from crowdkit.sim.scenario import with_policy

SCEN = Path(__file__).resolve().parents[1] / "crowdkit" / "sim" / "scenarios"
POLICIES = ("ORCA", "PowerLaw", "SocialForces", "FOEAvoidance", "Dutra", "Karamouzas", "Moussaid",
            "PLEdestrians", "RVO")
SCENARIOS = ("Circle10", "Circle25", "Circle50", "1to1-180Degrees")


def run(base: str, policy: str, umans: bool, seed: int, eps: float | None) -> dict[str, float]:
    spec = load_scenario_spec(SCEN / f"{base}-ORCA.xml", umans_bugs=umans,
                              symmetry_breaking_mps=eps)
    pol = load_scenario_spec(SCEN / f"Circle25-{policy}.xml", umans_bugs=umans).policies[0]
    spec = dataclasses.replace(with_policy(spec, pol), end_time_s=100.0)
    sim = Simulation(spec, seed=seed)
    m = sim.run().metrics
    speed = np.linalg.norm(sim.vel, axis=1)
    return {"home": m["reached_goal"], "n": m["agents"], "last": m["last_arrival_s"],
            "speed_end": float(speed.mean()), "moving_end": float(np.count_nonzero(speed > 0.05)),
            "max_overlap": m["max_overlap_m"], "wall": m["wall_time_s"],
            "x_end": float(np.abs(sim.pos[:, 0]).min())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--modes", nargs="+", default=["default", "umans"],
                    choices=["default", "umans"])
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--eps", type=float, default=None)
    ns = ap.parse_args()
    print("mode     scenario         policy        seed  home  last_s  speed_end  moving  max_ov_m "
          " min|x|_m")
    for mode in ns.modes:
        for base in ns.scenarios:
            for pol in ns.policies:
                for seed in ns.seeds:
                    t0 = time.perf_counter()
                    r = run(base, pol, mode == "umans", seed, ns.eps)
                    print(f"{mode:8s} {base:16s} {pol:13s} {seed:4d} "
                          f"{r['home']:3.0f}/{r['n']:<3.0f} {r['last']:6.1f}  "
                          f"{r['speed_end']:8.3f}  {r['moving_end']:5.0f}  {r['max_overlap']:8.3f} "
                          f" {r['x_end']:8.4f}   ({time.perf_counter() - t0:.1f} s)",
                          flush=True)


if __name__ == "__main__":
    main()
