# @package _global_
# Robot controllers (straight to goal, dynamic window, reciprocal velocity obstacle, ORCA, social
# force, SARL) crossing simulated crowds; per-episode Parquet datasets, outcome rates and the
# general/energetic profiles (D4.3 3.5, Figures 35, 36). The full grid: see
# conf/challenge/default.yaml; on a SLURM cluster add hydra/launcher=submitit_slurm with a shared
# mlflow.tracking_uri (README, "Sweeps"). Calibration of the protocol: +experiment=crowdnav_circle.
experiment_name: umans_challenge
pipeline: [challenge]
