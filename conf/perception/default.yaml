# What the robot perceives (D4.3 2.2.6.1): the `sensor` group's LiDAR and body model (default:
# legs at 40 cm; the same scan the occlusion and impute stages see), a geometric leg detector (a
# classical stand-in for DR-SPAAM), a Kalman tracker, scored by CLEAR-MOT three ways
# (visible, dontcare, in_range). range_noise_m ... tracker are the fields of
# crowdkit.perception.PerceptionParams (detector: DetectorParams, tracker: TrackerParams).
datasets: null            # restrict this stage to some of `datasets` (names); null: all
robots: test              # all | test (last test_fraction of agents) | n: a seeded sample
test_fraction: ${impute.test_fraction}   # the impute stage's robots
max_robots: ${impute.max_robots}
max_s_per_robot: null     # s; cut each robot's track after this long (null: whole track)
frame_stride: 1           # scan every k-th frame (HERMES 16 Hz ~ a TiM571's 15 Hz scan rate)
workers: ${impute.workers}   # processes over robots (0: every core, 1: serial); same results
noise_free_tracks: ${impute.ablation}   # also track on the noise-free scan (the ablation's)
range_noise_m: 0.02       # Gaussian range noise sigma, m (TiM571 statistical error: 20 mm)
dropout: 0.01             # probability that a return is lost (it reads as a miss)
match_m: 0.5              # m; a detection or track matches a person within this distance
detector:
  jump_m: 0.1             # m; consecutive returns farther apart start a new segment
  max_gap_rays: 1         # rays without a return that do not split a segment
  leg_radius_m: 0.06      # m; radius of the circle fitted to a leg segment
  max_leg_width_m: 0.25   # m; widest chord of a leg segment
  max_person_width_m: 0.6 # m; a wider segment is no person (walls, merged groups)
  max_leg_pair_m: 0.45    # m; two legs of one person are at most this far apart (sensor legs: <= 0.39)
  repair_pairs: true      # a pair of two persons' inner legs, each with an unpaired neighbour, becomes two pairs
  single_legs: true       # an unpaired leg is a person (its other leg hidden)
  single_leg_weight: 0.5  # confidence factor of an unpaired leg
  wide_segment_weight: 0.75
  min_confidence: 0.0     # in [0, 1]; weaker detections are dropped
tracker:
  motion_model: cv        # cv: constant velocity (white acceleration) | ca: D4.3's constant acceleration
  accel_psd_m2_s3: 0.1    # cv: white-acceleration process noise q, m^2/s^3
  jerk_psd_m2_s5: 0.2     # ca: white-jerk process noise q, m^2/s^5
  measurement_sigma_m: 0.15
  single_leg_sigma_m: null   # m; measurement sigma of a one-leg detection (null: measurement_sigma_m)
  init_speed_sigma_mps: 0.5  # m/s; velocity prior of a new track (few frames' velocity is noise)
  init_accel_sigma_mps2: 1.0 # ca only
  gate_chi2: 9.21         # Mahalanobis gate, chi-square 2 dof (99 %)
  association: learned    # learned: on a learned affinity (the main job) | joint: all tracks in one assignment on the Kalman likelihood | confirmed_first: SORT-style cascade
  affinity_path: models/affinity/hermes.npz   # learned: the classifier (python -m pipelines.fit_affinity --write); relative: to the project root
  affinity_min_p: 0.1     # learned: pairs below this probability of being the track's person are not assigned (chosen on the tuning run)
  birth_hits: 4           # n: a tentative track is confirmed after n hits (4: 0.25 s at 16 Hz; chosen on the tuning run, docs/perception.md)
  death_after_s: 1.0      # s; a confirmed track is kept (for re-association) until it coasted this long
  report_coast_s: 0.25    # s; ... and reported only while it coasted at most this long (<= death_after_s)
  report_sigma_m: null    # m; ... and, if set, while its position sigma is at most this
  birth_separation_m: 0.6 # m; no new track this close to a confirmed one (a second leg, a coasting track's person)
  merge_m: 0.15           # m; a coasting track closer than this to another confirmed one is deleted
distance_bin_m: 1.0       # m; detector table bins
density_edges_per_m2: [0.0, 0.25, 0.5, 0.75, 1.0, 4.0]   # 1/m^2, local density at the robot
