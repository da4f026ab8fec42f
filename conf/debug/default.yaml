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
eval:  # the end-of-training evaluation, tiny: wiring, not numbers
  trials: 1
  max_decisions: 3
  difficulties: null
  methods: [nominal, oracle, cart]
callbacks:
  closed_loop:
    every_n_epochs: 1
    trials: 1
    max_decisions: 2
