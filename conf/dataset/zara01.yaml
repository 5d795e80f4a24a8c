# UCY zara01, vsp splines sampled at 2.5 Hz, Social-GAN metres
name: zara01
format: ucy_vsp
path: ${paths.data_dir}/ucy/zara01/annotation.vsp
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
