# The robot's 2D LiDAR and the pedestrians' bodies (D4.3 2.2.6, SICK TiM571-like), shared by the
# occlusion and impute stages; names are the fields of crowdkit.sensing.LidarSensor.
body: circle         # circle (r = body_radius_m) | legs (two 6 cm circles at 40 cm height)
body_radius_m: 0.25
n_rays: 720
fov_deg: 360.0
range_min_m: 0.05
range_max_m: 8.0
min_hits: 1          # a pedestrian is detected when at least this many rays hit it
