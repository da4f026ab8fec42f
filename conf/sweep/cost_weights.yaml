# @package _global_
# python train.py -m +sweep=cost_weights : slip vs tracking vs effort weights.
hydra:
  sweeper:
    params:
      cost.w_dq: 0.5,1.0,2.0
      cost.w_effort: 0.1,0.2,0.4
