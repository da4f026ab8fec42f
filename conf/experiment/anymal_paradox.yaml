# @package _global_
# ANYmal for the visual-texture paradox studies (python -m cart.experiments.snow_grass, both
# directions): data on snow, grass, ice and rubble with 30 % paradox tiles (conf/terrain/paradox_train.yaml),
# the closed-loop levers of experiment=closed_loop (fall and gain heads, robust standardisation,
# on-policy aggregation, a do-no-harm margin chosen on validation courses of the three paradox courses).
# The vision-only comparison model: the same command with ablation=no_proprio (same dataset).
defaults:
  - override /robot: anymal
  - override /terrain: paradox_train

difficulty: 0.3
data:
  num_samples: 1024
model:
  loss:
    standardise: robust
    fall_weight: 1.0
    gain_weight: 1.0
aggregate:
  rounds: 2
  samples: 192
  explore: 0.2
  epochs: 10
  val_trials: 2
selection:
  margins: [0.0, 0.02, 0.05, 0.1]
  trials: 3
eval:
  terrains: [snow_grass, grass_ice, grass_rubble]
  difficulties: [0.3]
final_eval: false  # the studies evaluate it on the paradox courses
tags: [anymal, paradox]
