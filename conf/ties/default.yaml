# Social ties (D4.3 2.2.5.1, hyper-parameters 2.2.6.2): the fields of crowdkit.ties.TieParams
# (reference-code variants named there) and the training split of the histograms.
datasets: null            # restrict this stage to some of `datasets` (names); null: all
r_max_m: 5.0
t_c_s: 1.0
eps_l_m: 0.5              # distance tolerance epsilon_l
eps_theta_deg: 45.0       # orientation tolerance epsilon_theta
bearing_tol_deg: null     # reference code: 22.5
window: tc                # tc (D4.3) | fps_half (reference code)
train_fraction: 0.7       # histograms learned on the first 70 % of frames
