"""A UMANS-style crowd simulator (D4.3 §3.3): navigation as cost minimisation in velocity space.

    sim = load_scenario("crowdkit/sim/scenarios/Circle25-ORCA.xml")
    res = sim.run()                  # SimulationResult(trajectories=DataFrame, metrics=dict)
    write_umans_csv(res.trajectories, out_dir="out")

Console: ``python -m crowdkit.sim -i scenario.xml -o outdir [--format csv|parquet]``.
"""

from crowdkit.sim.costs import REGISTRY as COST_FUNCTIONS
from crowdkit.sim.model import AgentSpec, Scenario, World
from crowdkit.sim.output import write_parquet, write_umans_csv
from crowdkit.sim.plot import behaviour_table, plot_policy_comparison
from crowdkit.sim.policy import Policy, SamplingParameters
from crowdkit.sim.scenario import load_scenario, load_scenario_spec, with_policy
from crowdkit.sim.simulation import Simulation, SimulationResult

__all__ = ["COST_FUNCTIONS", "AgentSpec", "behaviour_table", "Policy", "SamplingParameters",
           "Scenario", "Simulation",
           "SimulationResult", "World", "load_scenario", "load_scenario_spec",
           "plot_policy_comparison", "with_policy", "write_parquet", "write_umans_csv"]
