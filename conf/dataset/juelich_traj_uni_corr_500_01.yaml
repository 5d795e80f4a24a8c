# Juelich uni-directional corridor (PeTrack headers, 25 fps; unit not in header: metres)
name: juelich_traj_uni_corr_500_01
format: petrack_txt
path: ${paths.data_dir}/hermes/juelich_25fps/traj_UNI_CORR_500_01.txt
fps: null
unit: m
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
