# @package _global_
# A robot replaces each pedestrian in turn and scans the crowd with a 2D LiDAR; occlusion of
# every other pedestrian, in D4.3's four categories per distance bin (Figure 21).
defaults:
  - /dataset@datasets.eth_univ: eth_univ
  - /dataset@datasets.zara01: zara01
  - /dataset@datasets.zara02: zara02
  - /dataset@datasets.hermes_uo_300_300_300: hermes_uo_300_300_300
  - /dataset@datasets.hermes_bo_360_090_090: hermes_bo_360_090_090

experiment_name: occlusion_severity
pipeline: [ingest, occlusion]
