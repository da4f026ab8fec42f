# python -m cart.evaluate ckpt=PATH robot=anymal terrain=rough difficulty=0.8 eval.trials=20 eval.methods=[...]
defaults:
  - _self_
  - labelling
  - model: cart
  - eval: default
  - experiment: null  # experiment=NAME: that experiment's world and eval settings
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

ckpt: null  # a model.pt from train.py; needed only by the model-based methods

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/evaluate/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
