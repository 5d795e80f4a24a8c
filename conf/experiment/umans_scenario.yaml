# @package _global_
# One UMANS XML scenario (sim.scenario=<path>) simulated and logged, plus the Figure 27-like
# comparison of the eight shipped policies (whole trajectories and the behaviour table: agents at
# goal, last arrival, mean speed, minimum clearance, overlaps) on four of UMANS's scenario kinds.
experiment_name: umans_scenario
pipeline: [simulate]
sim:
  compare_base: [1to1-180Degrees, Circle10, Circle25, Circle50]
  compare_policies: [Dutra, Karamouzas, Moussaid, ORCA, PLEdestrians, PowerLaw, RVO, SocialForces]
