# @package _global_
# Strong/absent social-tie histograms, tie counts and their entropies (D4.3 Figures 18, 19, 22)
# on ETH-Univ, ETH-Hotel, Zara01, Zara02 and HERMES uni-directional, bi-directional and bottleneck runs.
defaults:
  - /dataset@datasets.eth_univ: eth_univ
  - /dataset@datasets.eth_hotel: eth_hotel
  - /dataset@datasets.zara01: zara01
  - /dataset@datasets.zara02: zara02
  - /dataset@datasets.hermes_uo_300_300_300: hermes_uo_300_300_300
  - /dataset@datasets.hermes_bo_360_090_090: hermes_bo_360_090_090
  - /dataset@datasets.hermes_bo_360_160_160: hermes_bo_360_160_160
  - /dataset@datasets.hermes_uo_180_180_070: hermes_uo_180_180_070

experiment_name: tie_patterns
pipeline: [ingest, ties]
