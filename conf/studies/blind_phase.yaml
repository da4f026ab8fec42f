# @package _global_
# Paper Fig. 4: Go2 over five terrain sequences with alternating normal and blind
# intervals (exteroception masked). Baseline (nominal) against Baseline+CART.
# python -m cart.experiments.blind_phase ckpt=<python train.py experiment=go2_mixed>/model.pt
# The shared study settings are conf/study.yaml; experiment=paper adds the paper's scale.
defaults:
  - /study
  - _self_
  - /experiment: null  # experiment=paper on the command line: the paper's scale, over the study's settings
  - override /robot: go2
  - override /terrain: mixed

terrain:
  kinds: [flat, rough, boxes, slope_up, slope_down]
task:
  speed: 0.4
difficulty: 0.2
study:
  name: blind_phase
  sequences: 5  # terrain sequences (course seeds seed_offset + i)
  seed_offset: 3000000
  normal_decisions: 5  # 2 s with exteroception, then
  blind_decisions: 5  # 2 s with it masked, alternating
  max_decisions: 110  # 44 s: time to reach the goal 16 m ahead at 0.4 m/s
  perplexity: 20.0  # t-SNE
  workers: 2
hydra:
  job:
    name: blind_phase
