# @package _global_
# A few real epochs on a small dataset, CSV logging, no progress bar bells.
defaults:
  - override /logger: csv

data:
  num_samples: 64
  shard_size: 16
trainer:
  max_epochs: 2
  detect_anomaly: true
