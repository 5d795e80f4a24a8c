# Social-GAN 4-column file crowds_zara02 (nominal 0.4 s steps)
name: sgan_crowds_zara02
format: sgan_txt
path: ${paths.data_dir}/eth_ucy_sgan/all_data/crowds_zara02.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
