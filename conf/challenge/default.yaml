# Robot-navigation challenge (crowdkit.challenge). The default is the small grid (16 cells
# x 20 seeds x 6 controllers); the full 160-scenario grid (any n_seeds):
#   python -m pipelines.run -m +experiment=umans_challenge hydra/launcher=joblib \
#     challenge.flows=[facing],[same],[crossing],[random] challenge.n_seeds=5
# Outcomes as CrowdNav/SocNavBench count them: success / collision / obstacle_collision / timeout.
densities: [0.2, 0.5, 1.0, 1.5]   # persons / m^2
flows: [facing, crossing]         # facing | same | crossing | random (| opposite: circle layout)
layouts: [open, s_corridor]       # open (12 x 8 m torus) | pillars | s_corridor | circle (CrowdNav)
seeds: [0]                        # used when n_seeds is null
n_seeds: 20                       # seeds 0..n_seeds-1
policy: ORCA                      # crowd policy on the open plane (any shipped crowd policy)
wall_policy: ORCA                 # crowd policy in layouts with walls or pillars
obstacle_horizon_s: 2.0           # s; ORCA people avoid walls as RVO2 (timeHorizonObst); 0: UMANS's, blind
crowd_max_neighbors: 0            # ORCA people heed all within 5 m (UMANS's); k: only the k nearest (RVO2's maxNeighbors, CrowdNav 10)
crowd_reacts: true                # the crowd sees (and reacts to) the robot; false: invisible
controllers: [straight, dwa, rvo, orca, sf, sarl]  # names, package.module:Class, or
                                  # {controller: <name or path>, <parameter>: <value>, ...}
end_on_collision: true            # CrowdNav; false: run on and count contacts (1 s cooldown, SocNavBench)
time_limit_s: null                # null: time_limit_factor x ideal time (L_ref / v_max)
time_limit_factor: 3.0
time_convention: exact            # time to goal: exact (the goal crossing inside the step) | steps (CrowdNav's)
dt_s: 0.1
crowd_speed_mps: 1.3              # mean preferred speed of the people, N(mean, 0.15) clipped to +-0.4
n_people: 5                       # people of the circle layout
robot: {radius_m: 0.35, max_speed_mps: 1.0, max_accel_mps2: 1.0, goal_tolerance_m: 0.5}
workers: 0                        # processes for the episodes of this job; 0: one per CPU core
                                  # (an episode's result depends only on its seed, not on this)
lidar_every: 0                    # store a simulated LiDAR scan every n steps (0: none)
animate: 0                        # GIFs of each controller's best and worst episodes (n per controller)
