# HERMES 2009 corridor bidirectional run bo-360-160-160, cm, 16 fps
name: hermes_bo_360_160_160
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_bidirectional/bo-360-160-160.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
