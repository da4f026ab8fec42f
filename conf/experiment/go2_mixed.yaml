# @package _global_
# Go2 over the mixed course (every surface; no stairs), at Go2's 0.4 m/s: the model the
# blind-phase study drives (python -m cart.experiments.blind_phase ckpt=<this run>/model.pt).
defaults:
  - override /robot: go2
  - override /terrain: mixed

terrain:
  kinds: [flat, rough, boxes, slope_up, slope_down]
task:
  speed: 0.4
data:
  num_samples: 1024
  difficulty_range: [0.0, 0.4]
tags: [go2, mixed]
eval:
  difficulties: [0.4]  # the end-of-training evaluation: at 0.8 every method falls on this course
