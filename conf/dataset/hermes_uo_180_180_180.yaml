# HERMES 2009 bottleneck run uo-180-180-180, cm, 16 fps
name: hermes_uo_180_180_180
format: hermes_txt
path: ${paths.data_dir}/hermes/bottleneck/uo-180-180-180.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
