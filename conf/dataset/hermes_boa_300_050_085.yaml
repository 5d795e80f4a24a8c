# HERMES 2009 corridor bidirectional run boa-300-050-085, cm, 16 fps
name: hermes_boa_300_050_085
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_bidirectional/boa-300-050-085.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
