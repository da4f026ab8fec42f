# Labelled-rollout datasets (python -m cart.generate) and their loading.
defaults:
  - schema
  - _self_

root: data
num_samples: 512
shard_size: 32
workers: 2
seed: 0
difficulty_range: [0.0, 0.6]
max_decisions: 20  # 8 s episodes: more courses per dataset
p_best: 0.5
