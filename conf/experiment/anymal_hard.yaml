# @package _global_
# The hard-terrain comparison: ANYmal trained on the paper's four terrains at difficulty <= 0.4,
# evaluated on each of them at difficulty >= 0.7 (eval.terrains, eval.difficulties).
defaults:
  - override /robot: anymal
  - override /terrain: hard4

data:
  num_samples: 2048
  difficulty_range: [0.0, 0.4]
trainer:
  max_epochs: 40
tags: [anymal, hard4]
