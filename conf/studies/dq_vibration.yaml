# @package _global_
# python -m cart.experiments.dq_vibration (paper Fig. 3): lateral stance-foot offsets dq
# injected into the IK foot targets, swept against commanded forward speed; base
# roll/pitch/yaw angle and rate oscillation measured. The shared study settings are
# conf/study.yaml; experiment=paper on the command line adds the paper's scale.
defaults:
  - /study
  - _self_
  - /experiment: null  # experiment=paper on the command line: the paper's scale, over the study's settings
  - override /robot: anymal
  - override /terrain: flat

study:
  name: dq_vibration
  speeds: [0.2, 0.4, 0.6, 0.8]  # m/s, v_ref with alpha = 1, dh = 0
  offsets: [0.0, 0.01, 0.02, 0.03, 0.04]  # m, amplitude of the lateral stance-foot offset dq
  seeds: 3  # terrain seeds per (speed, dq)
  duration: 8.0  # s per walk
  workers: 2
hydra:
  job:
    name: dq_vibration
