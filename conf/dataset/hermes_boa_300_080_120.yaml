# HERMES 2009 corridor bidirectional run boa-300-080-120, cm, 16 fps
name: hermes_boa_300_080_120
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_bidirectional/boa-300-080-120.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
