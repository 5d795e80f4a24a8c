# Robot replaces a pedestrian and scans the crowd with a 2D LiDAR (D4.3 2.2.6, SICK TiM571-like).
datasets: null            # restrict this stage to some of `datasets` (names); null: all
robots: all          # all | test (last 30 % of agents) | a number n: a seeded sample of n agents
max_robots: null     # cap on the number of robots per dataset (null: no cap)
frame_stride: 1      # scan every k-th frame of the robot's track
body: circle         # circle (r = body_radius_m) | legs (two 6 cm circles at 40 cm height)
body_radius_m: 0.25
n_rays: 720
fov_deg: 360.0
range_min_m: 0.05
range_max_m: 8.0
min_hits: 1          # a pedestrian is detected when at least this many rays hit it
distance_bin_m: 1.0
