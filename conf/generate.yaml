# python -m cart.generate: labelled rollouts for CART (see README "Datasets").
defaults:
  - _self_
  - robot: anymal
  - terrain: rough
  - surfaces: default
  - controller: trot
  - optional controller_tuning: ${robot}  # per-robot gait overrides, e.g. spot
  - task: traverse
  - physics: default
  - tss: default
  - cost: default
  - data: default
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

difficulty: 0.3  # unused by generation (episodes draw from data.difficulty_range); kept for shared helpers
seed: 0

hydra:
  run:
    dir: outputs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
