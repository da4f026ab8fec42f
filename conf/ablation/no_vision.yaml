# @package _global_
# Ablation: CART without its visual encoder.
model:
  visual: null
