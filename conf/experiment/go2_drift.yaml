# @package _global_
# experiment=go2_powder_long on snowdrifts: the same recipe (grass and a snow feel with 40 % paradox
# tiles, 4-decision labels, the learned Go2 policy) on a snow where the faster commands fall within
# one label (docs/paradox_go2.md, "Snowdrifts: a paradox that changes the best command within one label"), with
# a library reaching down to 0.4, the one constant that does not fall on a drift. Every run that loads its
# model composes the same experiment (the library hash is checked). The vision-only comparison
# model: the same command with ablation=no_proprio.
defaults:
  - go2_powder_long
  - override /terrain: paradox_train_grass_drift

tss:
  alphas: [0.4, 0.6, 0.8, 1.0]
eval:
  terrains: [grass_drift]
  # 80 s a course, sized for 1.0 on grass and 0.4 on the drifts (about 52 s); too short for 0.4
  # throughout, which is what both seed-0 models drive (docs/paradox_go2.md)
  max_decisions: 200
tags: [go2, onnx_policy, paradox, drift, long_horizon]
