# Primary config. It names no experiment: choose one with +experiment=<name> (conf/experiment/).
defaults:
  - paths: default
  - mlflow: default
  - dataset: hermes_bo_360_090_090
  - sensor: default
  - occlusion: default
  - perception: default
  - ties: default
  - impute: default
  - prediction: default
  - sim: default
  - challenge: default
  - toy: default
  - protocol@protocols.sgan: sgan
  - protocol@protocols.socialways: socialways
  - _self_

experiment_name: adhoc   # MLflow experiment; every preset sets its own
pipeline: [ingest]       # stage kinds to run, in pipelines/stages/
datasets: null           # {id: dataset config} for multi-dataset experiments; else `dataset`
seed: 0
debug: null             # +debug=smoke shrinks any experiment to seconds
force: false             # rerun every stage even when its cache entry is valid
dag:
  dry_run: false         # print the plan (stages, keys, cached or not) and exit
report:
  index: false           # write reports/index.html (paper_figures does)
  results_md: null       # a results.md to rewrite: its sections whose runs are cached (paper_figures: docs/results.md)
  ui_url: http://127.0.0.1:5000   # where `mlflow ui` serves the runs the report links to

sweep:
  fail_fast: false       # multirun: stop at the first failing job (else list failures and go on)

hydra:
  callbacks:
    mlflow_sweep:
      _target_: pipelines.sweep.MlflowSweep
  run:
    dir: ${paths.output_dir}/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${paths.output_dir}/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
