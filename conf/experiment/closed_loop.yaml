# @package _global_
# The closed-loop setup: ANYmal on the paper's four hard terrains (box, rough, slope up,
# slope down), trained on data that covers the evaluated difficulties (falls included),
# with the fall-probability and cost-advantage heads, fall-robust standardisation, and
# two rounds of on-policy aggregation, and the do-no-harm margin chosen on validation
# courses; evaluated on the test courses (benchmarks/closed_loop.py for the full table).
defaults:
  - override /robot: anymal
  - override /terrain: hard4

data:
  num_samples: 2048
  difficulty_range: [0.0, 0.8]
model:
  loss:
    standardise: robust
    fall_weight: 1.0
    gain_weight: 1.0
trainer:
  max_epochs: 40
aggregate:
  rounds: 2
  samples: 256
  explore: 0.2
  epochs: 10
  val_trials: 2
selection:
  margins: [0.0, 0.02, 0.05, 0.1]
  trials: 3
eval:
  terrains: [rough, boxes, slope_up, slope_down]
  difficulties: [0.7]
  trials: 4
  methods: [nominal, conservative, cart]
tags: [anymal, hard4, closed_loop]
