# Social-GAN 4-column file biwi_eth (nominal 0.4 s steps)
name: sgan_biwi_eth
format: sgan_txt
path: ${paths.data_dir}/eth_ucy_sgan/all_data/biwi_eth.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
