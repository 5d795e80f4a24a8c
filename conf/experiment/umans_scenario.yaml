# @package _global_
# One UMANS XML scenario (sim.scenario=<path>) simulated and logged, plus the Figure 27-like
# comparison of the eight shipped policies on Circle25.
experiment_name: umans_scenario
pipeline: [simulate]
sim:
  compare_policies: [Dutra, Karamouzas, Moussaid, ORCA, PLEdestrians, PowerLaw, RVO, SocialForces]
