# Juelich bi-directional corridor (PeTrack headers, cm, 25 fps)
name: juelich_bi_corr_400_b_03
format: petrack_txt
path: ${paths.data_dir}/hermes/juelich_25fps/bi_corr_400_b_03.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
