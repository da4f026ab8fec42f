# python -m cart.experiments.NAME: the paper's studies. Each entry point selects
# conf/experiment/NAME.yaml (its settings live under `study`); experiment=paper adds the
# paper's scale on top.
defaults:
  - _self_
  - labelling
  - model: cart
  - eval: default
  - experiment: null
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

ckpt: null  # a model.pt from train.py, for studies that drive CART
study:
  name: null  # set by conf/experiment/<study>.yaml
  workers: 2  # parallel processes

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/experiments/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
