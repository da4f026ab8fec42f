# @package _global_
# fast_dev_run: one train and one validation batch, to check that everything wires up.
defaults:
  - default

trainer:
  fast_dev_run: true
