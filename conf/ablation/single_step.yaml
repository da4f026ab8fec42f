# @package _global_
# Ablation: no temporal sequences; every candidate is a single 0.4 s command.
tss:
  seq_len: 1
