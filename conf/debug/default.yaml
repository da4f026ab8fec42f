# @package _global_
# Two real epochs on a 64-sample dataset, CSV logging, anomaly detection on.
defaults:
  - override /logger: csv

data:
  num_samples: 64
  shard_size: 16
trainer:
  max_epochs: 2
  detect_anomaly: true
