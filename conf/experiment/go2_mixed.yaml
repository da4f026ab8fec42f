# @package _global_
# Go2 over the mixed course (every tile kind and surface).
defaults:
  - override /robot: go2
  - override /terrain: mixed

data:
  num_samples: 1024
tags: [go2, mixed]
