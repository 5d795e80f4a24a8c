# The robot's 2D LiDAR and the pedestrians' bodies, the one place for both: D4.3's sensor
# (2.2.6, SICK TiM571-like, 0.5 deg over 360 deg, [0.05, 8] m) at 40 cm height, where a
# pedestrian is two legs. Read by the occlusion, perception, impute (both perception settings)
# and challenge stages; names are the fields of crowdkit.sensing.LidarSensor.
# sensor.body=circle reproduces the earlier default (0.25 m disks): the occlusion and the
# ground_truth imputation numbers exactly.
body: legs           # legs: two leg circles per person (the scan at 40 cm) | circle: one disk
body_radius_m: 0.25  # m; the disk of body=circle, and the body of the imputation's prior P0
leg_radius_m: 0.06   # m; body=legs: radius of a leg circle
leg_spacing_m: 0.25  # m; distance between the two legs, across the walking direction
stride_m: 1.4        # m walked per leg-swing period
swing_m: 0.15        # m; swing amplitude along the walking direction (legs in antiphase)
n_rays: 720          # over fov_deg: 0.5 deg steps
fov_deg: 360.0
range_min_m: 0.05
range_max_m: 8.0
min_hits: 1          # a pedestrian is detected when at least this many rays hit it
