# @package _global_
# Shrinks any experiment to seconds: few robots, few frames, two hypotheses.
debug: smoke
paths:  # smoke-size figures never replace the committed reports/ (paths.reports_dir=... still wins)
  reports_dir: ${paths.output_dir}/reports
occlusion:
  max_robots: 2
  frame_stride: 16
perception:
  max_s_per_robot: 2.0
impute:
  max_robots: 1
  max_frames_per_robot: 2
  algorithm: {n_hypotheses: 2}
prediction:
  iterations: 3
  plot_samples: 8
  nll_samples: 20
  nll_agents: 20
sim:
  max_steps: 20
challenge:
  densities: [0.2]
  flows: [facing]
  layouts: [open]
  controllers: [straight, dwa]
  time_limit_s: 5.0
  n_seeds: null           # the seeds list ([0])
toy:
  iterations: 4
  eval_every: 2
  seeds: [0]
