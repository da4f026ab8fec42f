# wandb sweep over the rollout-cost weights: the same grid as conf/sweep/cost_weights.yaml.
#   wandb sweep sweeps/wandb_cost_weights.yaml  ->  wandb agent <entity/project/id>
program: train.py
method: grid
metric:
  name: val/regret
  goal: minimize
parameters:
  cost.w_dq:
    values: [0.5, 1.0, 2.0]
  cost.w_effort:
    values: [0.1, 0.2, 0.4]
command:
  - ${env}
  - python
  - ${program}
  - ${args_no_hyphens}
  - logger.wandb.offline=false
