# @package _global_
# Ablation: no exteroception dropout in training (the blind context is never trained).
model:
  ext_dropout: 0.0
