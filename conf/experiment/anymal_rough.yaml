# @package _global_
# The default main job, spelled out: ANYmal on rough ground.
defaults:
  - override /robot: anymal
  - override /terrain: rough

data:
  num_samples: 512
trainer:
  max_epochs: 30
tags: [anymal, rough]
