# @package _global_
# Regenerates every D4.3 figure the data can reproduce into reports/figures/ and writes
# reports/index.html, from cached stage outputs (computing what is missing). This default runs in
# minutes on 2 CPU cores except the toy study (10,000 iterations per variant); the documented full budget is
#   impute.every_s=0.0625 impute.algorithm.n_hypotheses=20 prediction.pretrained=null prediction.epochs=100
#   prediction.device=cuda toy.seeds=[0,1,2] challenge.flows=[facing,same,crossing,random]
#   challenge.n_seeds=100
defaults:
  - /dataset@datasets.eth_univ: eth_univ
  - /dataset@datasets.eth_hotel: eth_hotel
  - /dataset@datasets.zara01: zara01
  - /dataset@datasets.zara02: zara02
  - /dataset@datasets.hermes_uo_300_300_300: hermes_uo_300_300_300
  - /dataset@datasets.hermes_bo_360_090_090: hermes_bo_360_090_090
  - /dataset@datasets.hermes_bo_360_160_160: hermes_bo_360_160_160
  - /dataset@datasets.hermes_uo_180_180_070: hermes_uo_180_180_070

experiment_name: paper_figures
pipeline: [ingest, occlusion, perception, ties, impute, prediction, simulate, toy, challenge]
occlusion:
  datasets: [eth_univ, zara01, zara02, hermes_uo_300_300_300, hermes_bo_360_090_090]
perception:
  datasets: [hermes_bo_360_090_090, eth_univ]
impute:
  datasets: [hermes_bo_360_090_090, eth_univ]
prediction:
  pretrained: ${paths.models_dir}/socialways/{benchmark}.pt   # the shipped weights; prediction.pretrained=null trains
sim:
  compare_policies: [Dutra, Karamouzas, Moussaid, ORCA, PLEdestrians, PowerLaw, RVO, SocialForces]
toy:                      # D4.3's toy study needs long runs (the reference trains up to 1e5 iterations)
  seeds: [0]              # one seed per variant; the full budget: toy.seeds=[0,1,2]
  iterations: 10000       # generator updates per variant (cold: tens of CPU-minutes, see benchmarks/bench_toy.py)
  eval_every: 200
report:
  index: true
  results_md: ${paths.root_dir}/docs/results.md
