# @package _global_
# The visual-texture paradox over the learned Go2 policy (controller=onnx_policy): the data and
# levers of experiment=anymal_paradox (snow, grass, ice and rubble with 30 % paradox tiles;
# fall and gain heads, robust standardisation, aggregation, a margin chosen on the three paradox
# courses), with the policy's robot, speed and velocity-only library (tss.dhs=[0.0]). Over the
# trot no constant slower command helps on ice or hidden stones; over this policy the cost's
# best command is slower on ice than on grass (docs/paradox_go2.md).
# The vision-only comparison model: the same command with ablation=no_proprio (same dataset).
defaults:
  - anymal_paradox
  - override /robot: go2_mjcf
  - override /controller: onnx_policy

tss:
  dhs: [0.0]
task:
  speed: 0.5
tags: [go2, onnx_policy, paradox]
