# @package _global_
# The shipped Social-Ways weights (models/socialways/, trained by eth_socialways; see its README)
# evaluated without training, under the sgan and socialways protocols. All five (in parallel):
#   python -m pipelines.run -m +experiment=eth_socialways_pretrained prediction.benchmark=eth,hotel,univ,zara1,zara2
defaults:
  - override /hydra/launcher: joblib
experiment_name: eth_socialways_pretrained
pipeline: [prediction]
prediction:
  pretrained: ${paths.models_dir}/socialways/{benchmark}.pt
  # The checkpoints hold their sampling (the anchors recipe's); change it here, e.g. {anchor_mix: 0.5}.
  model_overrides: {}
hydra:
  launcher:
    n_jobs: -1
