# @package _global_
# The paper's scale, for bigger machines or a GPU: ANYmal, 360 x 640 RGB-D, 100 trials per
# terrain and difficulty. python train.py experiment=paper trainer=gpu;
# python -m cart.experiments.success_vs_difficulty experiment=paper ckpt=PATH.
defaults:
  - override /robot: anymal

task:
  image_height: 360
  image_width: 640
data:
  num_samples: 20000
  workers: 16
  batch_size: 64
eval:
  trials: 100
  workers: 16
trainer:
  max_epochs: 100
tags: [paper]
