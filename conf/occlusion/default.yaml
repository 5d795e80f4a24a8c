# Robot replaces a pedestrian and scans the crowd (D4.3 2.2.6); the LiDAR is the `sensor` group.
datasets: null            # restrict this stage to some of `datasets` (names); null: all
robots: all          # all | test (last 30 % of agents) | a number n: a seeded sample of n agents
max_robots: null     # cap on the number of robots per dataset (null: no cap)
frame_stride: 1      # scan every k-th frame of the robot's track
distance_bin_m: 1.0
