# Social-GAN 4-column file biwi_hotel (nominal 0.4 s steps)
name: sgan_biwi_hotel
format: sgan_txt
path: ${paths.data_dir}/eth_ucy_sgan/all_data/biwi_hotel.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
