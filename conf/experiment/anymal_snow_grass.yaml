# @package _global_
# ANYmal on the snow-over-grass course: the visual-texture paradox (paper Fig. 1).
defaults:
  - override /robot: anymal
  - override /terrain: snow_grass

data:
  num_samples: 512
tags: [anymal, snow_grass]
