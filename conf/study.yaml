# What the paper's studies share (python -m cart.experiments.NAME). Each study's own
# config is conf/studies/NAME.yaml, which extends this one; its settings live under `study`.
defaults:
  - _self_
  - labelling
  - model: cart
  - eval: default
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

ckpt: null  # a model.pt from train.py, for studies that drive CART
study:
  name: null  # set by conf/studies/<study>.yaml
  workers: 2  # parallel processes

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/experiments/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
