# wandb sweep over the TSS sequence length: the same grid as conf/sweep/seq_len.yaml.
#   wandb sweep sweeps/wandb_seq_len.yaml  ->  wandb agent <entity/project/id>
# Each run is `python train.py tss.seq_len=N logger.wandb.offline=false` (Hydra overrides,
# no leading dashes) and minimises val/regret, the value train.py returns and logs.
program: train.py
method: grid
metric:
  name: val/regret
  goal: minimize
parameters:
  tss.seq_len:
    values: [1, 2, 4]
command:
  - ${env}
  - python
  - ${program}
  - ${args_no_hyphens}
  - logger.wandb.offline=false
