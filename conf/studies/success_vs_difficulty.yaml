# @package _global_
# Paper Fig. 5: success rate per method over difficulty levels on the paper's four
# terrains. The paper runs 100 trials per terrain (experiment=paper); here 5 per level.
# python -m cart.experiments.success_vs_difficulty ckpt=outputs/train/<run>/model.pt
# The shared study settings are conf/study.yaml; experiment=paper adds the paper's scale.
defaults:
  - /study
  - _self_
  - /experiment: null  # experiment=paper on the command line: the paper's scale, over the study's settings
  - override /robot: anymal

study:
  name: success_vs_difficulty
eval:
  terrains: [boxes, rough, slope_up, slope_down]
  difficulties: [0.4, 0.7, 0.9]
  methods: [nominal, conservative, cart]  # add oracle for the best the library allows (slower)
  trials: 5
hydra:
  job:
    name: success_vs_difficulty
