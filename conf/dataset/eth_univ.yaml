# ETH-Univ (BIWI seq_eth), obsmat, 15 fps video annotated every 6 frames (0.4 s)
name: eth_univ
format: eth_obsmat
path: ${paths.data_dir}/eth/seq_eth/obsmat.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
