# @package _global_
# The paper's "Blind (p)" baseline: a CART model trained on proprioception only.
model:
  visual: null
  mesh: null
  ext_dropout: 0.0
