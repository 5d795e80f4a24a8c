# UCY uni_examples, vsp splines sampled at 2.5 Hz, Social-GAN metres
name: uni_examples
format: ucy_vsp
path: ${paths.data_dir}/ucy/uni_examples/annotation.vsp
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
