# Social-Ways on ETH/UCY (D4.3 2.1). Windows are in seconds: 8 observed + 12 predicted steps at 0.4 s.
benchmark: eth            # eth | hotel | univ | zara1 | zara2 (leave-one-out); a sequence name for temporal
split: leave_one_out      # leave_one_out (Social-GAN protocol) | temporal (reference code: within-scene split)
obs_s: 3.2
pred_s: 4.8
step_s: 0.4
time: matched             # matched: the published test files, training and validation at the test file's sampling interval
                          # (biwi_eth.txt: 0.667 s read as 0.4 s) | published: every file at 0.4 s, training too
                          # | physical: biwi_eth from seq_eth's obsmat, test included (docs/prediction.md)
min_agents: 1             # windows with at least this many fully tracked agents (Social-GAN's loader: 2)
model: d43                # d43 (D4.3 sizes and losses) | reference (the reference code's)
recipe: anchors           # the training recipe (below); prediction.recipe=gan is D4.3's pure-GAN objective
recipes:
  anchors:                # default: GAN + info terms + learned residuals on 40 anchors per speed bin
    model:                # (MultiPath-style), inputs in each agent's heading frame, augmented windows
      anchors: 40
      anchor_bins: 6
      anchor_weight: 1.0  # cross-entropy of the anchor closest to the truth (its regression: variety_weight)
      anchor_head: history   # anchor probabilities from the agent's observed positions (encoder: from [h, s])
      anchor_neighbours: 0  # with history: also its K_n nearest neighbours' relative state (by_benchmark)
      anchor_prefit_epochs: 8  # passes of that cross-entropy alone before the GAN's epoch
      anchor_select: cover   # the K samples: K distinct anchors covering the learned distribution
      anchor_mix: 0.0     # sampling: anchor probabilities mixed with anchor_mix_to (docs/prediction.md)
      anchor_mix_to: prior  # the anchors' training frequencies (uniform: 1 / K_a)
      slow_anchor_mix: null  # sampling: the same for agents of the slowest speed bin (null: anchor_mix)
      slow_residual: true  # sampling: false gives the slowest speed bin's agents their anchors alone
      anchors_alone: false  # sampling: true gives every agent its anchors alone (the residual's ablation)
      variety_k: 0
      info_weight: 0.5
      frame: heading
      residual: true
    augment: true         # each training window turned by U(0, 2 pi) and mirrored with probability 1/2
    by_benchmark:         # chosen on each benchmark's folds like its test at the matched time base
      # (docs/socialways_folds_matched.md); eth: docs/socialways_folds.md, anchor_mix by eth_time_base
      eth: {anchor_neighbours: 4, anchor_mix: 0.25, slow_residual: false}
      hotel: {anchor_neighbours: 4, anchor_mix: 0.5, slow_residual: false}
      univ: {anchor_neighbours: 4, anchor_mix: 0.0, slow_residual: false}
      zara1: {anchor_neighbours: 4, anchor_mix: 0.5, slow_residual: false}
      zara2: {anchor_neighbours: 4, anchor_mix: 0.25, slow_residual: false}
  variety:                # the previous default: GAN + info terms + variety loss (best of K = 8 per agent)
    model: {variety_k: 8, variety_weight: 1.0, info_weight: 0.5, frame: heading, residual: true}
    augment: true
  gan:                    # D4.3 2.1.3 as written: BCE + InfoGAN term only, world-aligned inputs, no augmentation
    model: {variety_k: 0, frame: world, residual: false}
    augment: false
model_overrides: {}       # any SocialWaysConfig field, after the recipe, e.g.
                          # ++prediction.model_overrides={l2_weight:0.5,unroll_steps:5}
epochs: 1                 # passes over the training windows (the shipped weights: 1); the best epoch on validation is kept
iterations: null          # a cap on generator updates (null: epochs decide)
device: auto              # cpu | cuda | auto (CUDA when present)
torch_threads: 1          # torch CPU threads per process (a multirun runs benchmarks in parallel processes)
protocols: [sgan, socialways]   # evaluation protocols (conf/protocol/), all on the same checkpoint
pretrained: null          # a state_dict file (e.g. models/socialways/{benchmark}.pt): evaluate it, no training
cv_sigma_deg: 25.0        # heading noise of the K-sample constant-velocity baseline (CV-K20)
nll_samples: 2000         # samples per agent for the KDE-NLL (Trajectron++'s count)
nll_agents: 500           # the KDE-NLL on the agents of random whole test windows up to this count (null: all)
anchor_bins: 6            # speed bins of the anchors_k<K> baseline (k-means on the training split)
plot_samples: 128
