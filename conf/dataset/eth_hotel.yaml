# ETH-Hotel (BIWI seq_hotel), obsmat, 25 fps video annotated every 10 frames (0.4 s)
name: eth_hotel
format: eth_obsmat
path: ${paths.data_dir}/eth/seq_hotel/obsmat.txt
fps: null
unit: null
outliers: error  # error: an implausible row is an error naming its line | drop: drop such rows (logged)
