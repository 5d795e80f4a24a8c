# @package _global_
# Social-Ways trained and evaluated on one ETH/UCY leave-one-out benchmark (prediction.benchmark),
# with constant-velocity and linear baselines in the same table. All five:
#   python -m pipelines.run -m +experiment=eth_socialways prediction.benchmark=eth,hotel,univ,zara1,zara2
experiment_name: eth_socialways
pipeline: [prediction]
