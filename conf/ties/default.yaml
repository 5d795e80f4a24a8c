# Social ties (D4.3 2.2.5.1, hyper-parameters 2.2.6.2); reference-code variants named in crowdkit.ties.
datasets: null            # restrict this stage to some of `datasets` (names); null: all
r_max_m: 5.0
t_c_s: 1.0
distance_tol_m: 0.5
orientation_tol_deg: 45.0
bearing_tol_deg: null   # reference code: 22.5
window: tc              # tc (D4.3) | fps_half (reference code)
train_fraction: 0.7     # histograms learned on the first 70 % of frames
