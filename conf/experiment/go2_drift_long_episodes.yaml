# @package _global_
# experiment=go2_drift_brake with data episodes three times longer: 64 decisions (25.6 s) instead
# of 20. A 20-decision episode from the middle of the 2 m start pad walks 1.6-3.2 m at the
# commands the data drives, so 46 % of its samples are on the pad and the rest on the first tile:
# the states TSS meets on a course (a drift after grass, grass after a drift, at a steady walk)
# are hardly in the data. Shards of 128 hold two whole episodes. Every run that loads its model
# composes the same experiment (the library hash is checked). The vision-only comparison model:
# the same command with ablation=no_proprio.
defaults:
  - go2_drift_brake

data:
  max_decisions: 64
  shard_size: 128
tags: [go2, onnx_policy, paradox, drift, long_horizon, brake, long_episodes]
