# @package _global_
# Ablation: CART without its mesh encoder.
model:
  mesh: null
