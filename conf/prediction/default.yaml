# Social-Ways on ETH/UCY (D4.3 2.1). Windows are in seconds: 8 observed + 12 predicted steps at 0.4 s.
benchmark: eth            # eth | hotel | univ | zara1 | zara2 (leave-one-out); a sequence name for temporal
split: leave_one_out      # leave_one_out (Social-GAN protocol) | temporal (reference code: within-scene split)
obs_s: 3.2
pred_s: 4.8
step_s: 0.4
time: published           # published: biwi_eth at 0.4 s as the published tables | physical: 0.667 s
min_agents: 1             # windows with at least this many fully tracked agents (Social-GAN's loader: 2)
model: d43                # d43 (D4.3 sizes and losses) | reference (the reference code's)
model_overrides: {}       # any SocialWaysConfig field, e.g. {loss: l2, unrolled_steps: 5}
epochs: 3                 # CPU default; the published budget is >= 100 epochs (see README)
iterations: null          # a cap on generator updates (null: epochs decide)
device: auto              # cpu | cuda | auto (CUDA when present)
protocols: [sgan, socialways]   # evaluation protocols (conf/protocol/), all on the same checkpoint
pretrained: null          # a state_dict file (e.g. models/socialways/{benchmark}.pt): evaluate it, no training
cv_sigma_deg: 25.0        # heading noise of the K-sample constant-velocity baseline
plot_samples: 128
