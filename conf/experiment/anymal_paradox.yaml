# @package _global_
# ANYmal for the visual-texture paradox studies (python -m cart.experiments.snow_grass, both
# directions): data on snow, grass and ice with 30 % paradox tiles (conf/terrain/paradox_train.yaml).
# The vision-only comparison model: the same command with ablation=no_proprio (same dataset).
defaults:
  - override /robot: anymal
  - override /terrain: paradox_train

data:
  num_samples: 768
final_eval: false  # the studies evaluate it on the paradox courses
tags: [anymal, paradox]
