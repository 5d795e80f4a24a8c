# @package _global_
# The main job: a robot replaces each test pedestrian (last 30 % of agents) of a HERMES
# bi-directional run; ties learned on the first 70 % of frames; occluded pedestrians imputed
# (D4.3 Algorithm 1) and compared with PCF and Vanilla-MOT by occupancy-map MSE (Figures 23, 24),
# from what the robot perceives (leg detector + Kalman tracker, D4.3 2.2.6.1) and, side by side,
# from the ground truth of the agents its LiDAR hits (impute.perception, compare_perception).
# Any HERMES file: dataset.path=<file> dataset.format=hermes_txt; the low-occlusion case:
# dataset=eth_univ.
defaults:
  - override /dataset: hermes_bo_360_090_090

experiment_name: hermes_impute
pipeline: [ingest, perception, ties, impute]
