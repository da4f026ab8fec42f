# Closed-loop evaluation (python -m cart.evaluate; the end of python train.py).
defaults:
  - schema
  - _self_

trials: 20  # per method and scenario
methods: [nominal, conservative, random, oracle, cart]
terrains: null  # scenarios, e.g. [rough, boxes, slope_up, slope_down]; null: the run's terrain
difficulties: null  # e.g. [0.7, 0.8, 0.9]; null: [difficulty]
checkpoints:  # per-method model.pt (ablation=blind / ablation=no_proprio runs); null: ckpt
  blind: null
  vision_only: null
split: test  # which course seeds: test (reported numbers) or validation (every choice is made there)
seed_offset: 1000000  # test courses: trial i is seed seed_offset + i, disjoint from the training shards' seeds
validation_seed_offset: 2000000  # validation courses (the training callback drives these too)
max_decisions: 100  # 40 s per trial: the goal is 13 m ahead, 36 s away at alpha 0.6
workers: 2
conservative_alpha: 0.6
distance_horizon: 10.0  # s, for "distance in a fixed time"
bootstrap: 1000  # resamples for the confidence intervals
margin: null  # CART keeps the nominal unless its predicted gain exceeds this (J); null: the checkpoint's own
noise:  # robust_oracle: plans from `copies` state copies with this sensor-level noise, x scale
  joint_vel: 0.05  # rad/s
  base_rate: 0.01  # rad/s
  base_vel: 0.005  # m/s
  height: 0.002  # m
  scale: 1.0
  copies: 3
