# Crowd imputation (D4.3 Algorithm 1) and its evaluation (2.2.6.4.3).
test_fraction: 0.3        # robots = the last 30 % of agents (by first appearance)
max_robots: null          # cap on robots (null: all test agents)
every_s: 1.0              # impute once per second of the robot's track (as the reference code)
max_frames_per_robot: null
window_half_m: 8.0        # grid window around the robot, clipped to the scene's box
cells_per_m: 8
hypotheses: 5             # H
alpha: 0.2
beta: 0.1
eps_s: 0.5
r_s_m: 2.0
r_nav_m: 8.0
kde_sigma_m: 0.5
pcf_region: blind         # blind (default) | bbox (reference code)
