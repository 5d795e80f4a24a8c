# Crowd imputation (D4.3 Algorithm 1) and its evaluation (2.2.6.4.3). The top-level names are the
# fields of crowdkit.imputation.protocol.ProtocolParams, `algorithm` those of
# crowdkit.imputation.ImputationParams (Algorithm 1), `pcf` those of PCFParams; the LiDAR is the
# `sensor` group, the tie rules the `ties` group.
datasets: null            # restrict this stage to some of `datasets` (names); null: all
test_fraction: 0.3        # robots = the last 30 % of agents (by first appearance)
max_robots: null          # cap on robots (null: all test agents)
every_s: 1.0              # impute once per second of the robot's track (as the reference code)
max_frames_per_robot: null
window_half_m: 8.5        # grid window around the robot (LiDAR range + a body), clipped to the scene box
cells_per_m: 8
kde_sigma_m: 0.5
walkable_margin_m: 0.5    # floor = cells within this distance of a training-split position
prior_occupancy: kernel   # P0 from the training split's density: kernel (1 - exp(-rho pi r_k^2)) |
                          # density (rho pi r_b^2) | none: P0 = 1 (bare product)
min_separation_m: density # density: RSA jamming spacing at the crowd's density | a distance in m
# Options that reproduce the reference code (crowdkit.imputation documents each):
pdf_style: d43            # d43: mean-1 densities | reference: its smoothing, tanh, 4th root, clip 1.05
stop_rule: eps_s          # eps_s (D4.3) | n_tries (reference: a fixed number of draws) | expected_count
perception: tracked       # what the robot knows (crowdkit.imputation.knowledge): tracked (D4.3): the
                          # perception stage's tracks on the perceived scan | ground_truth: agents hit by
                          # the sensor's rays, true states and histories | oracle | tracked_noise_free
compare_perception: true  # also score ground_truth on the same robot-frames (results side by side)
ablation: false           # score all four settings (ground_truth, oracle, tracked_noise_free, tracked)
unknown_ties: territory   # a known agent whose tie window is incomplete joins the community of the
                          # territory it stands in | own_community (no tie: a community of its own)
workers: 0                # processes over robots (0: every core, 1: serial); the same results
n_bootstrap: 2000         # bootstrap draws (over robots) of the 95 % intervals
algorithm:
  n_hypotheses: 5         # H
  eps_s: 0.5
  r_s_m: 2.0
  r_nav_m: 8.0
  n_tries: 12
  rejection: none         # none (D4.3) | distance (reference: nearest agent < 0.7 m or > 5 m)
  draw_region: r_nav      # r_nav | grid (reference)
  territory:
    alpha: 0.2
    beta: 0.1
    rule: knn             # knn (D4.3) | kernel (reference: argmax of summed Gaussian kernels)
pcf:
  region: blind           # blind (default) | bbox (reference code)
