# python -m cart.generate: labelled rollouts for CART (see README "Labelled rollouts").
defaults:
  - _self_
  - labelling
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
