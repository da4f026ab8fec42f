# python -m cart.generate: labelled rollouts for CART (see README "Datasets").
defaults:
  - _self_
  - labelling
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

hydra:
  run:
    dir: outputs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
