# HERMES 2009 corridor unidirectional run uo-300-300-300, cm, 16 fps
name: hermes_uo_300_300_300
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_unidirectional/uo-300-300-300.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
