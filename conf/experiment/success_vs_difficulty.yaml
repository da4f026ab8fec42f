# @package _global_
# Paper Fig. 5: success rate per method over difficulty levels on the paper's four
# terrains. The paper runs 100 trials per terrain (experiment=paper); here 5 per level.
# python -m cart.experiments.success_vs_difficulty ckpt=outputs/train/<run>/model.pt
defaults:
  - override /robot: anymal

study:
  name: success_vs_difficulty
eval:
  terrains: [boxes, rough, slope_up, slope_down]
  difficulties: [0.4, 0.7, 0.9]
  methods: [nominal, conservative, cart]  # add oracle for the best the library allows (slower)
  trials: 5
