# @package _global_
# Ingest every shipped recording into canonical Parquet; per-dataset statistics and a
# trajectory plot of each scene.
defaults:
  - /dataset@datasets.eth_univ: eth_univ
  - /dataset@datasets.eth_hotel: eth_hotel
  - /dataset@datasets.zara01: zara01
  - /dataset@datasets.zara02: zara02
  - /dataset@datasets.zara03: zara03
  - /dataset@datasets.students01: students01
  - /dataset@datasets.students03: students03
  - /dataset@datasets.uni_examples: uni_examples
  - /dataset@datasets.sgan_biwi_eth: sgan_biwi_eth
  - /dataset@datasets.sgan_biwi_hotel: sgan_biwi_hotel
  - /dataset@datasets.sgan_crowds_zara01: sgan_crowds_zara01
  - /dataset@datasets.sgan_crowds_zara02: sgan_crowds_zara02
  - /dataset@datasets.sgan_crowds_zara03: sgan_crowds_zara03
  - /dataset@datasets.sgan_students001: sgan_students001
  - /dataset@datasets.sgan_students003: sgan_students003
  - /dataset@datasets.sgan_uni_examples: sgan_uni_examples
  - /dataset@datasets.hermes_uo_050_180_180: hermes_uo_050_180_180
  - /dataset@datasets.hermes_uo_065_240_240: hermes_uo_065_240_240
  - /dataset@datasets.hermes_uo_100_180_180: hermes_uo_100_180_180
  - /dataset@datasets.hermes_uo_100_300_300: hermes_uo_100_300_300
  - /dataset@datasets.hermes_uo_145_180_180: hermes_uo_145_180_180
  - /dataset@datasets.hermes_uo_145_240_240: hermes_uo_145_240_240
  - /dataset@datasets.hermes_uo_180_300_300: hermes_uo_180_300_300
  - /dataset@datasets.hermes_uo_240_240_240: hermes_uo_240_240_240
  - /dataset@datasets.hermes_uo_300_300_300: hermes_uo_300_300_300
  - /dataset@datasets.hermes_uo_180_180_070: hermes_uo_180_180_070
  - /dataset@datasets.hermes_uo_180_180_095: hermes_uo_180_180_095
  - /dataset@datasets.hermes_uo_180_180_120: hermes_uo_180_180_120
  - /dataset@datasets.hermes_uo_180_180_180: hermes_uo_180_180_180
  - /dataset@datasets.hermes_bo_360_050_050: hermes_bo_360_050_050
  - /dataset@datasets.hermes_bo_360_090_090: hermes_bo_360_090_090
  - /dataset@datasets.hermes_bo_360_160_160: hermes_bo_360_160_160
  - /dataset@datasets.hermes_boa_300_050_085: hermes_boa_300_050_085
  - /dataset@datasets.hermes_boa_300_080_120: hermes_boa_300_080_120
  - /dataset@datasets.hermes_bot_300_065_065: hermes_bot_300_065_065
  - /dataset@datasets.hermes_bot_360_075_075: hermes_bot_360_075_075
  - /dataset@datasets.hermes_bot_360_160_160: hermes_bot_360_160_160
  - /dataset@datasets.hermes_bot_360_250_250: hermes_bot_360_250_250
  - /dataset@datasets.hermes_ug_180_015: hermes_ug_180_015
  - /dataset@datasets.hermes_ug_180_030: hermes_ug_180_030
  - /dataset@datasets.hermes_ug_180_060: hermes_ug_180_060
  - /dataset@datasets.juelich_040_c_56_h: juelich_040_c_56_h
  - /dataset@datasets.juelich_bi_corr_400_b_03: juelich_bi_corr_400_b_03
  - /dataset@datasets.juelich_traj_uni_corr_500_01: juelich_traj_uni_corr_500_01

experiment_name: ingest_all
pipeline: [ingest]
