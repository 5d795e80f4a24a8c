# HERMES 2009 corridor unidirectional run uo-145-240-240, cm, 16 fps
name: hermes_uo_145_240_240
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_unidirectional/uo-145-240-240.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
