# @package _global_
# Calibration of the challenge's protocol on CrowdNav's circle crossing (Chen et al. 2019, CRI,
# Table I: ORCA robot, invisible robot: success 0.43, collision 0.57, time to goal 10.86 s).
# CrowdNav's 500 test cases (seeds 0-499 are its np.random.seed(1000 + i)): 5 ORCA humans on a
# 4 m circle, robot (0, -4) -> (0, 4), radius 0.3 m, v_pref 1 m/s, holonomic without
# acceleration limit, dt 0.25 s. As CrowdNav's code: the ORCA robot and the humans slow down
# within 1 m of their goal, time to goal in whole steps, and episodes end at 24 s (its
# time_limit = 25 with the check global_time >= time_limit - 1); time_convention=exact and
# time_limit_s=25.0 are the grid's conventions. challenge.crowd_reacts=true for the
# visible-robot setting.
experiment_name: crowdnav_circle
pipeline: [challenge]
challenge:
  densities: [0.0]
  flows: [opposite]
  layouts: [circle]
  n_seeds: 500
  policy: ORCA
  crowd_reacts: false
  controllers: [{controller: orca, goal_slowdown_m: 1.0}, straight, dwa, rvo, sf, sarl]
  time_limit_s: 24.0
  time_convention: steps
  dt_s: 0.25
  robot: {radius_m: 0.3, max_speed_mps: 1.0, max_accel_mps2: .inf, goal_tolerance_m: 0.3}
