# @package _global_
# experiment=go2_drift_long_episodes with data episodes driven by their best-labelled candidate on
# 90 % of decisions instead of 50 % (data.p_best). Half the decisions at a random candidate, most
# of them faster than a drift allows, leave the robot stumbling or falling on the drifts within a
# few seconds, and a label from a stumbling state says every command is risky; the oracle's
# choice (the labels' argmin every 0.4 s) crosses these courses without a fall, so its states are
# the ones a good selector meets. Every run that loads its model composes the same experiment (the
# library hash is checked). The vision-only comparison model: the same with ablation=no_proprio.
defaults:
  - go2_drift_long_episodes

data:
  p_best: 0.9
tags: [go2, onnx_policy, paradox, drift, long_horizon, brake, long_episodes, best_behaviour]
