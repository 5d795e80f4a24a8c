# HERMES 2009 corridor bidirectional run bot-300-065-065, cm, 16 fps
name: hermes_bot_300_065_065
format: hermes_txt
path: ${paths.data_dir}/hermes/corridor_bidirectional/bot-300-065-065.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
