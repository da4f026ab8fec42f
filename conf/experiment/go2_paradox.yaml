# @package _global_
# The visual-texture paradox over the learned Go2 policy (controller=onnx_policy): the data and
# levers of experiment=anymal_paradox (snow, grass, ice and rubble with 30 % paradox tiles;
# fall and gain heads, robust standardisation, aggregation, a margin chosen on the three paradox
# courses), with the policy's robot, speed and velocity-only library (tss.dhs=[0.0]). Over the
# trot a constant slower command does not help on ice or hidden stones; over this policy slip
# per second grows with speed over hidden stones (README, the paradox section).
# The vision-only comparison model: the same command with ablation=no_proprio (same dataset).
defaults:
  - override /robot: go2_mjcf
  - override /controller: onnx_policy
  - override /terrain: paradox_train

difficulty: 0.3
tss:
  dhs: [0.0]
task:
  speed: 0.5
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
tags: [go2, onnx_policy, paradox]
