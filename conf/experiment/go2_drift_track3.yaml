# @package _global_
# experiment=go2_drift_long_episodes with velocity tracking weighted three times (cost.w_track=3).
# At the default weights the labels price 0.6 on true grass only 0.02 J below 0.4, less than the
# fall head's risk estimate adds back, so both models learn 0.4 on every surface; re-priced from
# the stored cost terms (benchmarks/label_weights.py) w_track=3 makes 0.8 cheapest on true grass
# by 0.15 J and keeps 0.4 cheapest on drift under a drift look (docs/paradox_go2.md, "The rule chosen by falls
# above the constant line"). The weights steer which candidate a data episode drives
# (data.p_best), so this is a dataset of its own, not a re-pricing. Every run that loads its
# model composes the same experiment (the library hash is checked). The vision-only comparison
# model: the same command with ablation=no_proprio.
defaults:
  - go2_drift_long_episodes

cost:
  w_track: 3.0
tags: [go2, onnx_policy, paradox, drift, long_horizon, brake, long_episodes, track3]
