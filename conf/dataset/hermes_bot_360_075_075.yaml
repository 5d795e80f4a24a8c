# HERMES 2009 corridor bidirectional run bot-360-075-075, cm, 16 fps
name: hermes_bot_360_075_075
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_bidirectional/bot-360-075-075.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
