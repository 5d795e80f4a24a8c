# @package _global_
# Mode preservation on the multi-modal toy set (D4.3 2.1.4.4): seven GAN variants x three seeds
# as stages of one run; 1-NN and EMD curves in MLflow, Figures 9, 12 and 13 in reports/.
# Sweep in parallel instead (one run per variant list, joblib launcher):
#   python -m pipelines.run -m +experiment=toy_modes toy.variants=[vanilla_gan],[infogan] hydra/launcher=joblib
experiment_name: toy_modes
pipeline: [toy]
