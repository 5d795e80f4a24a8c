# HERMES 2009 ring corridor run ug-180-060, cm, 16 fps
name: hermes_ug_180_060
format: hermes_txt
path: ${paths.data_dir}/hermes/ring_corridor/ug-180-060.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
