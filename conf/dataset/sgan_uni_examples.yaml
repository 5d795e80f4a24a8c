# Social-GAN 4-column file uni_examples (nominal 0.4 s steps)
name: sgan_uni_examples
format: sgan_txt
path: ${paths.data_dir}/eth_ucy_sgan/all_data/uni_examples.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
