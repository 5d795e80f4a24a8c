# The UMANS-style simulator (crowdkit.sim). Scenario files follow UMANS's XML format.
scenario: ${paths.scenarios_dir}/Circle25-ORCA.xml   # a path (a relative one: to the working directory)
max_steps: null           # null: the scenario's end_time / delta_time, at most 100000 (crowdkit.sim.model.MAX_STEPS)
allow_outside_includes: false  # true: the scenario may include files outside its folder tree
write_csv: true           # also write UMANS's output_<id>.csv files
threads: 1
umans_bugs: false         # true: UMANS's known bugs and arithmetic (CLI --umans-bugs), in both stages
compare_base: Circle25    # Figure 27: <compare_base>-<Policy>.xml of paths.scenarios_dir (a name or a list)
compare_end_time_s: 100.0 # the comparison's run length: UMANS's end_time for its examples; null: each file's
compare_policies: []      # e.g. [Dutra, Karamouzas, Moussaid, ORCA, PLEdestrians, PowerLaw, RVO, SocialForces]
