# @package _global_
# Ablation: CART without its proprio encoder.
model:
  proprio: null
