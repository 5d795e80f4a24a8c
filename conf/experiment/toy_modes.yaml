# @package _global_
# Mode preservation on the multi-modal toy set (D4.3 2.1.4.4): seven GAN variants x three seeds
# as stages of one run; 1-NN and EMD curves in MLflow, Figures 9, 12 and 13 in reports/.
# In parallel instead, a Hydra multirun with the joblib launcher (one run per variant list):
#   python -m pipelines.run -m +experiment=toy_modes toy.variants=[vanilla_gan],[infogan] hydra/launcher=joblib
# Each job's summary covers its own variants; a (variant, seed) stage's cache key does not depend
# on the variant list, so a plain `python -m pipelines.run +experiment=toy_modes` afterwards finds
# the trained stages cached and only draws the joint figures and table.
experiment_name: toy_modes
pipeline: [toy]
