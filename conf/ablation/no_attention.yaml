# @package _global_
# Ablation: concatenation instead of multi-head attention to fuse z_v and z_m.
defaults:
  - override /model/fusion: concat
