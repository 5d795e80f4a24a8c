# Juelich bottleneck entrance (PeTrack headers, m, 25 fps)
name: juelich_040_c_56_h
format: petrack_txt
path: ${paths.data_dir}/hermes/juelich_25fps/040_c_56_h-.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
