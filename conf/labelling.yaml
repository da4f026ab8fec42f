# The world plus what labelled rollouts add: the TSS library, the cost, the dataset.
defaults:
  - world
  - tss: default
  - cost: default
  - data: default
  - _self_
