# Every path of a run derives from here. `paths.output_dir=/some/dir` moves the cache,
# Hydra's run folders and the default MLflow store together.
root_dir: ${project_root:}
data_dir: ${paths.root_dir}/datasets
scenarios_dir: ${paths.root_dir}/crowdkit/sim/scenarios   # the shipped UMANS scenarios
models_dir: ${paths.root_dir}/models    # the shipped Social-Ways weights
output_dir: ${paths.root_dir}/outputs
cache_dir: ${paths.output_dir}/cache
artifact_dir: ${paths.output_dir}/mlartifacts
# The committed, regenerated report folder (reports/): the one path outside output_dir.
reports_dir: ${paths.root_dir}/reports
