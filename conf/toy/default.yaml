# Multi-modal toy benchmark (D4.3 2.1.4.4, Figures 9, 12, 13): GAN variants trained on the toy
# set, 1-NN and EMD every `eval_every` iterations. crowdkit.prediction.toy documents each choice.
variants: [vanilla_gan, l2_gan, sgan_v20, unrolled_10, info_unrolled_5, unrolled_10_l2, infogan]
seeds: [0, 1, 2]
iterations: 800           # generator updates per (variant, seed); one batch = the whole toy set
eval_every: 40
n_real: 20                # |S_r| per condition
n_fake: 20                # |S_g| per condition
metric: euclidean         # ground metric: mean Euclidean distance over the predicted points
eval_seed: 12345          # fixed evaluation noise: curves compare like with like
real_set: train           # train: the first n_real of each condition (reference) | heldout: a fresh draw (seed + 1)
snapshots: 4              # iterations shown in Figure 12
spread: minmax            # Figure 13 band over seeds: minmax | std
scale: 4.0                # the network sees toy coordinates x 4 (metrics stay in toy units)
base: d43                 # d43 (BCE, z ~ N(0,1) + c ~ U(-1,1)) | reference (least squares, soft labels)
device: cpu
torch_threads: 1
model: {}                 # overrides of shared SocialWaysConfig fields (sizes, lr_g, lr_d, betas);
                          # the toy defaults: lr_g = lr_d = 1e-3, betas [0.5, 0.999] (TOY_TRAINING)
data:                     # crowdkit.prediction.toy.ToyParams (reference create_toy.py defaults)
  n_conditions: 6
  n_modes: 3
  n_per_mode: 12          # 6 x 3 x 12 = 216 samples
  n_obs: 2
  radii: [1.0, 0.75, 0.5, 0.25]
  turn_deg: 16.0
  noise: uniform          # uniform: e ~ U(-w, w) | normal: e ~ N(0, w) (the earlier toy set)
  noise_deg: [2.0, 3.0]
  start_angle_deg: 0.0
  dt_s: 1.0
  seed: 30
