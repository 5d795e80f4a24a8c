# @package _global_
# Social-Ways trained and evaluated on one ETH/UCY leave-one-out benchmark (prediction.benchmark),
# with constant-velocity, CV-K20, anchors_k20 and linear baselines in the same table. All five,
# in parallel processes (joblib, one per CPU core, one torch thread each):
#   python -m pipelines.run -m +experiment=eth_socialways prediction.benchmark=eth,hotel,univ,zara1,zara2
# D4.3's pure-GAN objective instead of the default recipe: add prediction.recipe=gan.
defaults:
  - override /hydra/launcher: joblib
experiment_name: eth_socialways
pipeline: [prediction]
hydra:
  launcher:
    n_jobs: -1            # all CPU cores; hydra.launcher.n_jobs=1 runs the benchmarks one after another
